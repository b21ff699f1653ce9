cmake_minimum_required(VERSION 3.25)
project(hexo VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Planar human-exoskeleton gait dynamics: inverse dynamics and forward verification")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(HEXO_BUILD_TESTS "Build the test suite" ON)
option(HEXO_BUILD_APPS "Build the hexo command-line tool" ON)
option(HEXO_BUILD_BENCH "Build the benchmarks (Google Benchmark)" ON)
option(HEXO_BUILD_PYTHON "Build the Python extension (pip install . turns it on through scikit-build-core)" OFF)
option(HEXO_SHARED "Build libhexo as a shared library (the Python package links it statically)" ON)
option(HEXO_WARNINGS_AS_ERRORS "Treat compiler warnings as errors" OFF)
option(HEXO_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(HEXO_FUZZ "Build the libFuzzer targets (clang; implies the sanitizers)" OFF)
if(HEXO_FUZZ)
  set(HEXO_SANITIZE ON)
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()
if(HEXO_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(urdfdom REQUIRED)   # no version: urdfdom ships no config-version file
find_package(SUNDIALS 6.4 REQUIRED COMPONENTS ida sunlinsolklu sunmatrixsparse)

set(HEXO_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)
if(HEXO_WARNINGS_AS_ERRORS)
  list(APPEND HEXO_WARNINGS -Werror)
endif()

if(HEXO_SHARED)
  set(HEXO_LIBRARY_TYPE SHARED)
else()
  set(HEXO_LIBRARY_TYPE STATIC)
endif()
add_library(hexo ${HEXO_LIBRARY_TYPE}
  src/model.cpp
  src/urdf_loader.cpp
  src/signal.cpp
  src/gait.cpp
  src/motion_fit.cpp
  src/side_worker.cpp
  src/kept_allocator.cpp
  src/inverse_dynamics.cpp
  src/rnea.cpp
  src/rnea_batch.cpp
  src/rnea_batch4.cpp
  src/sincos_packs.cpp
  src/energetics.cpp
  src/assist_profile.cpp
  src/io.cpp
  src/tables.cpp
  src/opensim_io.cpp
  src/bounds.cpp
  src/dae.cpp
  src/ida_ops.cpp
  src/verify.cpp
  src/replay.cpp
  src/subject_model.cpp
)
add_library(hexo::hexo ALIAS hexo)
target_include_directories(hexo PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# the public headers are C++20 (std::numbers in planar.hpp): a consumer gets the standard with the target
target_compile_features(hexo PUBLIC cxx_std_20)
target_link_libraries(hexo PUBLIC Eigen3::Eigen PRIVATE urdfdom::urdfdom_model SUNDIALS::ida SUNDIALS::sunlinsolklu SUNDIALS::sunmatrixsparse)
target_compile_options(hexo PRIVATE ${HEXO_WARNINGS})
target_compile_definitions(hexo PRIVATE HEXO_SOURCE_MODEL_DIR="${CMAKE_CURRENT_SOURCE_DIR}/models")
set_target_properties(hexo PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME hexo)
# the side thread (src/side_worker.cpp) lives as long as the process, so the shared library stays
# mapped when a host that loaded it with dlopen unloads it
if(HEXO_SHARED AND CMAKE_SYSTEM_NAME STREQUAL "Linux")
  target_link_options(hexo PRIVATE "LINKER:-z,nodelete")
endif()
# the recursion's double passes without the straight-line vectorizer (src/rnea.cpp: 14 % of a call)
set_source_files_properties(src/rnea.cpp PROPERTIES COMPILE_OPTIONS
  "$<$<CXX_COMPILER_ID:GNU>:-fno-tree-slp-vectorize>;$<$<CXX_COMPILER_ID:Clang>:-fno-slp-vectorize>")
# the batch's four-lane pass with 32-byte piecewise copies (src/rnea_batch4.cpp says why)
set_source_files_properties(src/rnea_batch4.cpp src/motion_fit.cpp PROPERTIES COMPILE_OPTIONS
  "$<$<CXX_COMPILER_ID:GNU>:-mmove-max=256;-mstore-max=256>")

# Where the shipped model is found at run time: the install prefix, then the source tree.
target_compile_definitions(hexo PRIVATE
  HEXO_INSTALL_MODEL_DIR="${CMAKE_INSTALL_FULL_DATADIR}/hexo/models")

# Pictures (docs/pictures.md): plots with cairo, offscreen renders with OSMesa (link only
# PkgConfig::OSMESA for GL, never libGL), animations with giflib. A static library of its own, so that
# the hexo library and its installed package need none of them.
if(HEXO_BUILD_APPS OR HEXO_BUILD_TESTS OR HEXO_BUILD_BENCH)
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
  pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
  find_package(GIF REQUIRED)
  find_package(PNG REQUIRED)
  add_library(hexo_pictures STATIC src/plot.cpp src/render.cpp src/png_writer.cpp)
  target_link_libraries(hexo_pictures PUBLIC hexo PRIVATE PkgConfig::CAIRO PkgConfig::OSMESA GIF::GIF PNG::PNG)
  target_compile_options(hexo_pictures PRIVATE ${HEXO_WARNINGS})
  set_target_properties(hexo_pictures PROPERTIES POSITION_INDEPENDENT_CODE ON)
endif()

if(HEXO_BUILD_APPS OR HEXO_BUILD_PYTHON)
  find_package(CLI11 REQUIRED)
  find_package(nlohmann_json REQUIRED)
  # the option parsing, input checks and summary, apart so that the fuzzer and the Python package link them
  add_library(hexo_cli_options STATIC apps/cli.cpp apps/report.cpp apps/sweep.cpp apps/model_cmd.cpp apps/exo_options.cpp)
  target_link_libraries(hexo_cli_options PUBLIC hexo nlohmann_json::nlohmann_json PRIVATE CLI11::CLI11)
  set_target_properties(hexo_cli_options PROPERTIES POSITION_INDEPENDENT_CODE ON)
  target_include_directories(hexo_cli_options PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/apps)
  target_compile_options(hexo_cli_options PRIVATE ${HEXO_WARNINGS})
endif()
if(HEXO_BUILD_APPS)
  # the pictures of hexo id and hexo verify, apart so that the benchmarks can time them
  add_library(hexo_figures STATIC apps/figures.cpp)
  target_link_libraries(hexo_figures PUBLIC hexo hexo_pictures nlohmann_json::nlohmann_json)
  target_include_directories(hexo_figures PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/apps)
  target_compile_options(hexo_figures PRIVATE ${HEXO_WARNINGS})
  add_executable(hexo_cli apps/hexo.cpp apps/sweep_plot.cpp)
  set_target_properties(hexo_cli PROPERTIES OUTPUT_NAME hexo)
  target_link_libraries(hexo_cli PRIVATE hexo_cli_options hexo hexo_figures nlohmann_json::nlohmann_json CLI11::CLI11)
  target_compile_options(hexo_cli PRIVATE ${HEXO_WARNINGS})
  install(TARGETS hexo_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()

# ---- install / package ----
install(TARGETS hexo EXPORT hexoTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/hexo DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
        PATTERN "plot.hpp" EXCLUDE PATTERN "render.hpp" EXCLUDE)  # hexo_pictures is not installed
install(DIRECTORY models/ DESTINATION ${CMAKE_INSTALL_DATADIR}/hexo/models FILES_MATCHING PATTERN "*.urdf")
install(EXPORT hexoTargets NAMESPACE hexo:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/hexo)
configure_package_config_file(cmake/hexoConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/hexoConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/hexo)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/hexoConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/hexoConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/hexoConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/hexo)

# ---- Python package (pyproject.toml: scikit-build-core installs only the component "python") ----
if(HEXO_BUILD_PYTHON)
  find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
  find_package(pybind11 CONFIG REQUIRED)
  pybind11_add_module(_core python/_core.cpp)
  target_link_libraries(_core PRIVATE hexo_cli_options hexo)
  target_compile_options(_core PRIVATE ${HEXO_WARNINGS})
  install(TARGETS _core LIBRARY DESTINATION hexo COMPONENT python)
  install(DIRECTORY models/ DESTINATION hexo/models COMPONENT python FILES_MATCHING PATTERN "*.urdf")
endif()

if(HEXO_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(HEXO_FUZZ)
  add_subdirectory(fuzz)
endif()

if(HEXO_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
