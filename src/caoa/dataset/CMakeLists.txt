# The completion datasets: S2C-Completion builder and storage (the synthetic generators,
# SN-Indoor, PCN, ShapeNet-55/34, are procedural and live in sim/; pictures of samples are drawn
# in pipeline/dataset_pictures).
# Globs, so that every module file (and every *_test.cc) joins the library / test binary.
file(GLOB CAOA_DATASET_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
list(FILTER CAOA_DATASET_SOURCES EXCLUDE REGEX "_test\\.cc$")
file(GLOB CAOA_DATASET_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)

caoa_add_library(caoa_dataset SOURCES ${CAOA_DATASET_SOURCES} DEPS caoa_io)
# The tests build their scans and libraries with the simulator.
caoa_add_test(caoa_dataset_test SOURCES ${CAOA_DATASET_TESTS} DEPS caoa_dataset caoa_sim)
