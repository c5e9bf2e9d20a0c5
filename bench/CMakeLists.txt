
# Benchmarks (Google Benchmark); run them by hand, they are not part of ctest.
find_package(benchmark REQUIRED)
add_executable(nir_hit_bench nir_hit_bench.cpp)
target_compile_options(nir_hit_bench PRIVATE ${ROBOCLEAN_WARNINGS})
target_link_libraries(nir_hit_bench PRIVATE roboclean_nir benchmark::benchmark)
