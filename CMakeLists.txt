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

# libFuzzer targets for the file readers (clang only): builds just util, geometry, io and fuzz/,
# without LibTorch, PCL or Open3D. Run them with scripts/fuzz.sh (docs/reliability.md).
option(CAOA_BUILD_FUZZERS "Build only the libFuzzer reader targets in fuzz/ (clang)" OFF)
if(CAOA_BUILD_FUZZERS)
  include(fuzz/FuzzBuild.cmake)
  return()
endif()

find_package(Eigen3 REQUIRED NO_MODULE)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
find_package(glog REQUIRED)
find_package(OpenMP REQUIRED)
find_package(Torch REQUIRED)
# PCL, for the SHOT baseline (src/caoa/baseline). Only non-visual components are used. PCL's
# config would also look for VTK (an optional dependency of pcl_2d, which pcl_features pulls in)
# and append VTK and Qt to PCL_LIBRARIES; VTK is kept out so that nothing links it. QUIET hides
# the config's per-component messages and its "features related to vtk will be disabled" notes.
set(CMAKE_DISABLE_FIND_PACKAGE_VTK TRUE)
find_package(PCL 1.13 REQUIRED QUIET COMPONENTS common kdtree search features)
unset(CMAKE_DISABLE_FIND_PACKAGE_VTK)
# VTK itself, for one filter: the isosurface of the CAD pool's distance fields
# (src/caoa/geometry/isosurface.h; only caoa_isosurface links it).
find_package(VTK 9 REQUIRED COMPONENTS FiltersCore CommonDataModel CommonCore)
message(STATUS "Found PCL ${PCL_VERSION}: ${PCL_LIBRARIES}")

include(cmake/CaoaHelpers.cmake)

# The Python module `caoa` (src/caoa/pybind, docs/python.md): on by default when Debian's
# pybind11-dev and the Python 3 headers are found, always for Debian's /usr/bin/python3 (with
# python3-numpy) unless Python3_EXECUTABLE names another interpreter.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module QUIET)
if(Python3_FOUND)
  find_package(pybind11 CONFIG QUIET)
endif()
set(CAOA_PYTHON_FOUND OFF)
if(Python3_FOUND AND pybind11_FOUND)
  set(CAOA_PYTHON_FOUND ON)
endif()
option(CAOA_BUILD_PYTHON "Build the caoa Python module (pybind11)" ${CAOA_PYTHON_FOUND})
if(CAOA_BUILD_PYTHON AND NOT CAOA_PYTHON_FOUND)
  message(FATAL_ERROR "CAOA_BUILD_PYTHON needs pybind11-dev and python3-dev")
endif()
set(CAOA_PYTHON_INSTALL_DIR "lib/python3/dist-packages" CACHE STRING
    "Where cmake --install puts the caoa Python module, relative to the prefix")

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
# Install rules, caoaConfig.cmake and the install test (docs/install.md).
include(cmake/CaoaInstall.cmake)
