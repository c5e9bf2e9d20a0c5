# Google Benchmark targets: `ninja -C build nir_spectral_bench && build/bench/nir_spectral_bench`.
find_package(benchmark REQUIRED)

add_executable(nir_spectral_bench nir_spectral_bench.cpp)
target_compile_options(nir_spectral_bench PRIVATE ${ROBOCLEAN_WARNINGS})
target_compile_definitions(nir_spectral_bench PRIVATE ROBOCLEAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(nir_spectral_bench PRIVATE roboclean_nir benchmark::benchmark_main)
