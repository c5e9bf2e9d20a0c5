# The offline voice: PocketSphinx (Debian 12's 0.8+5prealpha API) for the wake phrase and the
# command grammar, espeak-ng for the replies, ALSA or a file/FIFO for audio.
# Debian's pocketsphinx.pc names /usr/include/sphinxbase, which libsphinxbase-dev does not
# ship (its headers are under the multiarch folder): keep only the folders that exist.
pkg_check_modules(POCKETSPHINX REQUIRED pocketsphinx)
set(pocketsphinx_dirs "")
foreach(dir IN LISTS POCKETSPHINX_INCLUDE_DIRS)
  if(EXISTS ${dir})
    list(APPEND pocketsphinx_dirs ${dir})
  endif()
endforeach()
add_library(roboclean_pocketsphinx INTERFACE)
target_include_directories(roboclean_pocketsphinx SYSTEM INTERFACE ${pocketsphinx_dirs})
target_link_libraries(roboclean_pocketsphinx INTERFACE ${POCKETSPHINX_LINK_LIBRARIES})
pkg_check_modules(ESPEAKNG REQUIRED IMPORTED_TARGET espeak-ng)
pkg_check_modules(ALSA REQUIRED IMPORTED_TARGET alsa)
roboclean_component(speech_voice DIR speech/voice
  USES agents base speech_language
  SOURCES audio_input.cpp endpointer.cpp mllr_file.cpp recognizer.cpp speech_output.cpp voice_front_end.cpp
  LINKS roboclean_pocketsphinx PkgConfig::ESPEAKNG PkgConfig::ALSA fmt::fmt spdlog::spdlog
    Threads::Threads)
