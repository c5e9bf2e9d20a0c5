# ROBOCLEAN_FUZZ: every library built with clang for libFuzzer (coverage hooks, ASan, UBSan), and
# the targets in tests/fuzz/ (tools/fuzz.sh builds and runs them in build-fuzz). Only this build
# needs clang; the normal build stays on GCC.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "ROBOCLEAN_FUZZ needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++-19")
endif()
# libstdc++ 12 declares std::expected only when __cpp_concepts >= 202002L. Clang 19 says so;
# clang 16 to 18 implement what <expected> needs (P0848, conditionally trivial special members)
# but still report 201907L; clang 14 and 15 cannot compile it at all.
if(CMAKE_CXX_COMPILER_VERSION VERSION_LESS 16)
  message(FATAL_ERROR "ROBOCLEAN_FUZZ: clang ${CMAKE_CXX_COMPILER_VERSION} cannot compile "
                      "libstdc++'s std::expected; use clang 19 (apt-get install clang-19 "
                      "libclang-rt-19-dev), or 16 to 18")
elseif(CMAKE_CXX_COMPILER_VERSION VERSION_LESS 19)
  add_compile_options(-D__cpp_concepts=202002L -Wno-macro-redefined)
endif()
if(ROBOCLEAN_SANITIZE OR ROBOCLEAN_TSAN)
  message(FATAL_ERROR "ROBOCLEAN_FUZZ brings its own sanitizers; leave ROBOCLEAN_SANITIZE and "
                      "ROBOCLEAN_TSAN off")
endif()
add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                    -fno-sanitize-recover=undefined)
add_link_options(-fsanitize=address,undefined)
