# The completion datasets: S2C-Completion builder, the synthetic generators and storage.
# Globs, so that every module file (and every *_test.cc) joins the library / test binary.
file(GLOB CAOA_DATASET_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
list(FILTER CAOA_DATASET_SOURCES EXCLUDE REGEX "_test\\.cc$")
file(GLOB CAOA_DATASET_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)

caoa_add_library(caoa_dataset SOURCES ${CAOA_DATASET_SOURCES} DEPS caoa_sim caoa_eval)
caoa_add_test(caoa_dataset_test SOURCES ${CAOA_DATASET_TESTS} DEPS caoa_dataset)
