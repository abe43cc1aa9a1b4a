cmake_minimum_required(VERSION 3.25)
project(curesim VERSION 0.1.0 LANGUAGES C CXX)

option(CURESIM_BUILD_TESTS "Build the GoogleTest suite" ON)
option(CURESIM_BUILD_BENCH "Build the benchmarks in bench/" ON)
option(CURESIM_SANITIZE "Build with address and undefined-behaviour sanitizers" OFF)
option(CURESIM_BUILD_FUZZ "Build the libFuzzer targets of tests/fuzz (clang only)" OFF)
# Sanitized and fuzz builds link the shared libraries: the sanitizers' runtimes expect the shared
# C++ runtime, and scripts/test.sh tests the shared link mode with its sanitized build.
include(CMakeDependentOption)
cmake_dependent_option(CURESIM_STATIC_DEPS
  "Link HDF5, yaml-cpp, zlib, szip and the C++ runtime statically (cmake/StaticDeps.cmake)" ON
  "NOT CURESIM_SANITIZE;NOT CURESIM_BUILD_FUZZ" OFF)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

add_compile_options(-Wall -Wextra)
if(CURESIM_SANITIZE)
  # No recovery: the first report fails the test. -O1 keeps the suite's runs fast enough for CI
  # (the Debug build's assertions stay on).
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer
                      -O1)
  add_link_options(-fsanitize=address,undefined -fno-sanitize-recover=all)
endif()
if(CURESIM_BUILD_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "CURESIM_BUILD_FUZZ needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++")
  endif()
  add_compile_options(-fsanitize=address,undefined,fuzzer-no-link -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(NLopt REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C HL)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)
set(CURESIM_YAML_CPP yaml-cpp)
if(CURESIM_STATIC_DEPS)
  include(cmake/StaticDeps.cmake)
  message(STATUS "curesim: HDF5, yaml-cpp, zlib, szip and the C++ runtime linked statically")
else()
  message(STATUS "curesim: dependencies linked as shared libraries")
endif()

add_subdirectory(lib)
add_subdirectory(app)
if(CURESIM_BUILD_BENCH)
  add_subdirectory(bench)
endif()

if(CURESIM_BUILD_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
if(CURESIM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
