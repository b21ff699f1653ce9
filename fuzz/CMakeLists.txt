# libFuzzer targets (clang): cmake -S . -B build-fuzz -DCMAKE_CXX_COMPILER=clang++ -DHEXO_FUZZ=ON
# then e.g. ./build-fuzz/fuzz/fuzz_urdf fuzz/corpus/urdf -max_total_time=30
foreach(target fuzz_urdf fuzz_tables)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE hexo)
  target_compile_options(${target} PRIVATE -fsanitize=fuzzer)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()
# the command line (needs the apps' option parsing)
add_executable(fuzz_options fuzz_options.cpp)
target_link_libraries(fuzz_options PRIVATE hexo_cli_options)
target_compile_options(fuzz_options PRIVATE -fsanitize=fuzzer)
target_link_options(fuzz_options PRIVATE -fsanitize=fuzzer)
