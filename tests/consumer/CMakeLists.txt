# A downstream project: finds an installed hexo and links hexo::hexo, nothing else.
cmake_minimum_required(VERSION 3.25)
project(hexo_consumer LANGUAGES CXX)
find_package(hexo REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE hexo::hexo)
