# The `caoa` Python module: <build>/python/caoa.<abi>.so, installed into
# <prefix>/${CAOA_PYTHON_INSTALL_DIR}. NO_EXTRAS: no LTO of the static caoa libraries (minutes of
# linking on this 2-core machine for nothing measurable in bindings that call whole jobs).
pybind11_add_module(caoa_python MODULE NO_EXTRAS
  module.cc geometry.cc io.cc eval.cc dataset.cc pipeline.cc sim.cc)
set_target_properties(caoa_python PROPERTIES
  OUTPUT_NAME caoa
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python)
target_include_directories(caoa_python PRIVATE ${PROJECT_SOURCE_DIR}/src ${CMAKE_BINARY_DIR}/generated)
target_link_libraries(caoa_python PRIVATE caoa_pipeline caoa_simulate caoa_sim caoa_eval
                      caoa_dataset caoa_io caoa_geometry caoa_util)
install(TARGETS caoa_python LIBRARY DESTINATION ${CAOA_PYTHON_INSTALL_DIR})

# The Python tests (tests/python, Debian's python3-pytest) against the module of this build.
if(CAOA_BUILD_TESTS)
  add_test(NAME caoa_python_test
           COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider
                   ${PROJECT_SOURCE_DIR}/tests/python
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(caoa_python_test PROPERTIES
    ENVIRONMENT
      "PYTHONPATH=${CMAKE_BINARY_DIR}/python;CAOA_BINARY=$<TARGET_FILE:caoa>;PYTHONDONTWRITEBYTECODE=1"
    TIMEOUT 900)
endif()
