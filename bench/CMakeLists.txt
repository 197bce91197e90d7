find_package(benchmark REQUIRED)
add_executable(smc_bench bench_main.cpp)
target_link_libraries(smc_bench PRIVATE smc_cases benchmark::benchmark benchmark::benchmark_main)
target_compile_options(smc_bench PRIVATE ${SMC_WARNINGS})
