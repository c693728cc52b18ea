# Layered libraries, lowest first: util <- geometry <- io <- eval / render / nn <- dataset
# <- capcm / align / baseline / segment <- pipeline <- exe. sim (the simulated worlds and the
# synthetic datasets) builds on dataset and is used only by exe and the tests.
# Each module folder has its own CMakeLists.txt defining caoa_<module> and its test binary.
if(CAOA_BUILD_TESTS)
  caoa_add_library(caoa_testing TEST_ONLY SOURCES testing/testing.cc DEPS caoa_util GTest::gtest)
  target_compile_definitions(caoa_testing PUBLIC CAOA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  # The layer rules of docs/architecture.md, checked on the include lines of the tree.
  caoa_add_test(caoa_layering_test SOURCES testing/layering_test.cc DEPS caoa_util)
endif()

foreach(module util geometry io eval render nn dataset sim capcm align baseline segment segnet pipeline exe)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()

# The Python module (caoa_python -> <build>/python/caoa*.so), above every library like exe/.
if(CAOA_BUILD_PYTHON)
  add_subdirectory(pybind)
endif()

# Test-only: tiny trained networks and a tiny simulated world with its dataset, for the tests
# that train or align (above the libraries they use).
if(CAOA_BUILD_TESTS)
  caoa_add_library(caoa_tiny_models TEST_ONLY SOURCES testing/tiny_models.cc
                   DEPS caoa_align caoa_capcm caoa_dataset)
  caoa_add_library(caoa_tiny_world TEST_ONLY SOURCES testing/tiny_world.cc DEPS caoa_sim caoa_dataset)
endif()
