# The sparse convolution engine (its own library: caoa_nn's users need not link it): coordinate
# management (torch-free, Abseil's flat_hash_map) and the LibTorch arithmetic and modules.
find_package(absl REQUIRED)
caoa_add_library(caoa_sparse
  SOURCES coordinate_map.cc sparse_tensor.cc sparse_conv.cc minkowski_fcnn.cc
          serialization.cc ptv3_options.cc point_transformer_v3.cc
  DEPS caoa_util caoa_geometry ${TORCH_LIBRARIES})
target_link_libraries(caoa_sparse PRIVATE absl::flat_hash_map)
# The dense coordinate index counts bits (POPCNT: every x86-64 CPU since 2008; without the flag
# GCC calls a slow library routine).
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  set_source_files_properties(coordinate_map.cc PROPERTIES COMPILE_OPTIONS -mpopcnt)
endif()
caoa_add_test(caoa_sparse_test SOURCES coordinate_map_test.cc sparse_conv_test.cc minkowski_fcnn_test.cc
              DEPS caoa_sparse)
# Point Transformer V3 (serialisation, patch attention, the encoder).
caoa_add_test(caoa_ptv3_test SOURCES serialization_test.cc point_transformer_v3_test.cc
              DEPS caoa_sparse)
