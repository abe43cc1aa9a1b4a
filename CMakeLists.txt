cmake_minimum_required(VERSION 3.25)
project(curesim VERSION 0.1.0 LANGUAGES C CXX)

option(CURESIM_BUILD_TESTS "Build the GoogleTest suite" ON)
option(CURESIM_BUILD_BENCH "Build the benchmarks in bench/" ON)
option(CURESIM_SANITIZE "Build with address and undefined-behaviour sanitizers" OFF)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

add_compile_options(-Wall -Wextra)
if(CURESIM_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(NLopt REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C HL)
find_package(Threads REQUIRED)

# The git commit is provenance written into every output file.
execute_process(
  COMMAND git rev-parse --short=12 HEAD
  WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
  OUTPUT_VARIABLE CURESIM_GIT_COMMIT
  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT CURESIM_GIT_COMMIT)
  set(CURESIM_GIT_COMMIT "unknown")
endif()

add_subdirectory(lib)
add_subdirectory(app)
if(CURESIM_BUILD_BENCH)
  add_subdirectory(bench)
endif()

if(CURESIM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
