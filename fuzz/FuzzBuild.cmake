# Included by the top-level CMakeLists.txt when CAOA_BUILD_FUZZERS is ON (scripts/fuzz.sh sets it
# with CC=clang-14 CXX=clang++-14 in build-fuzz/). Builds the reader libraries (util, geometry,
# io) instrumented for libFuzzer + AddressSanitizer + UndefinedBehaviorSanitizer, and one fuzzer
# executable per reader. Nothing here links LibTorch, PCL or Open3D.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "CAOA_BUILD_FUZZERS needs clang (libFuzzer): configure with "
                      "CXX=clang++-14, e.g. through scripts/fuzz.sh")
endif()
option(CAOA_FUZZ_BUILD_TESTS "Also build caoa_io_test / caoa_util_test with the fuzz sanitizers" OFF)
set(CAOA_BUILD_TESTS ${CAOA_FUZZ_BUILD_TESTS})
set(CAOA_BUILD_BENCHMARKS OFF)

# Every object (libraries included) gets the coverage instrumentation and the sanitizers; only
# the fuzzer executables link libFuzzer's main.
add_compile_options(-g -O1 -fno-omit-frame-pointer
                    -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined)
add_link_options(-fsanitize=address,undefined)

find_package(Eigen3 REQUIRED NO_MODULE)
find_package(nlohmann_json REQUIRED)
find_package(glog REQUIRED)
find_package(OpenMP REQUIRED)
include(cmake/CaoaHelpers.cmake)
if(CAOA_BUILD_TESTS)
  find_package(GTest REQUIRED)
  enable_testing()
  include(GoogleTest)
  caoa_add_library(caoa_testing TEST_ONLY SOURCES src/caoa/testing/testing.cc DEPS caoa_util GTest::gtest)
  target_compile_definitions(caoa_testing PUBLIC CAOA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
configure_file(src/caoa/util/version.h.in ${CMAKE_BINARY_DIR}/generated/caoa/util/version.h @ONLY)

add_subdirectory(src/caoa/util)
add_subdirectory(src/caoa/geometry)
add_subdirectory(src/caoa/io)
add_subdirectory(fuzz)
