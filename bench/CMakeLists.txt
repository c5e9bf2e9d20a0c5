# Benchmarks (Google Benchmark); not run by ctest. Run: build/bench/<name>.
find_package(benchmark REQUIRED)

function(roboclean_bench name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_compile_options(${name} PRIVATE ${ROBOCLEAN_WARNINGS})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} benchmark::benchmark)
endfunction()

roboclean_bench(core_bench SOURCES core_bench.cpp DEPS roboclean_simulator)
roboclean_bench(nir_hit_bench SOURCES nir_hit_bench.cpp DEPS roboclean_nir)

# A one-minute soak, not a ctest: ninja -C build neato_poll_bench && build/bench/neato_poll_bench
add_executable(neato_poll_bench neato_poll_bench.cpp)
target_compile_options(neato_poll_bench PRIVATE ${ROBOCLEAN_WARNINGS})
target_compile_definitions(neato_poll_bench PRIVATE ROBOCLEAN_BINARY_DIR="${PROJECT_BINARY_DIR}")
target_link_libraries(neato_poll_bench PRIVATE roboclean_neato roboclean_daemon)
add_dependencies(neato_poll_bench roboclean)
