# The sparse convolution engine (its own library: caoa_nn's users need not link it): coordinate
# management (torch-free, Abseil's flat_hash_map) and the LibTorch arithmetic and modules.
find_package(absl REQUIRED)
caoa_add_library(caoa_sparse
  SOURCES coordinate_map.cc sparse_tensor.cc sparse_conv.cc
  DEPS caoa_util caoa_geometry ${TORCH_LIBRARIES})
target_link_libraries(caoa_sparse PRIVATE absl::flat_hash_map)
caoa_add_test(caoa_sparse_test SOURCES coordinate_map_test.cc sparse_conv_test.cc
              DEPS caoa_sparse)
