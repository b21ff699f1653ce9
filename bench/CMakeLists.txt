find_package(benchmark REQUIRED)
add_executable(hexo_bench bench_hexo.cpp)
target_link_libraries(hexo_bench PRIVATE hexo benchmark::benchmark)
target_compile_options(hexo_bench PRIVATE ${HEXO_WARNINGS})
