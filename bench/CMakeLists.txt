# Benchmarks (Google Benchmark); not run by ctest. Run: build/bench/<name>.
find_package(benchmark REQUIRED)

function(roboclean_bench name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_compile_options(${name} PRIVATE ${ROBOCLEAN_WARNINGS})
  target_compile_definitions(${name} PRIVATE ROBOCLEAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_include_directories(${name} PRIVATE ${ROBOCLEAN_TEST_INCLUDE_ROOT})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} benchmark::benchmark)
endfunction()

roboclean_bench(core_bench SOURCES core_bench.cpp DEPS roboclean_simulator)
roboclean_bench(nir_hit_bench SOURCES nir_hit_bench.cpp DEPS roboclean_nir_link roboclean_nir_spectral)
roboclean_bench(nir_spectral_bench SOURCES nir_spectral_bench.cpp
  DEPS roboclean_nir_spectral benchmark::benchmark_main)
roboclean_bench(neato_poll_bench SOURCES neato_poll_bench.cpp DEPS roboclean_neato roboclean_service)
target_compile_definitions(neato_poll_bench PRIVATE ROBOCLEAN_BINARY_DIR="${PROJECT_BINARY_DIR}")
add_dependencies(neato_poll_bench roboclean)

roboclean_bench(allergen_pipeline_bench SOURCES allergen_pipeline_bench.cpp DEPS roboclean_service)

# Load generator for the control API (bench/daemon_bench.sh); not a ctest test.
add_executable(api_load api_load.cpp)
target_compile_options(api_load PRIVATE ${ROBOCLEAN_WARNINGS})
target_link_libraries(api_load PRIVATE PkgConfig::HTTPLIB Threads::Threads)

# The speech benchmark over a corpus from tools/speech/make_corpus.sh (docs: speech/README.md).
roboclean_bench(speech_bench SOURCES speech_bench.cpp DEPS roboclean_speech_voice roboclean_config)
