cmake_minimum_required(VERSION 3.20)
project(caoa VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(CAOA_BUILD_TESTS "Build the GoogleTest suite" ON)
option(CAOA_BUILD_BENCHMARKS "Build the Google Benchmark targets" ON)
option(CAOA_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)

if(CAOA_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
add_compile_options(-Wall -Wextra -Wno-unused-parameter -Wno-sign-compare -Wno-deprecated-declarations)

find_package(Eigen3 REQUIRED NO_MODULE)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
find_package(glog REQUIRED)
find_package(OpenMP REQUIRED)
find_package(Torch REQUIRED)

include(cmake/CaoaHelpers.cmake)

if(CAOA_BUILD_TESTS)
  find_package(GTest REQUIRED)
  enable_testing()
  include(GoogleTest)
endif()
if(CAOA_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()

configure_file(src/caoa/util/version.h.in ${CMAKE_BINARY_DIR}/generated/caoa/util/version.h @ONLY)

add_subdirectory(src/caoa)
if(CAOA_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
