# Everything that touches LibTorch lives here (torch/torch.h costs ~30 s per translation unit):
# the runtime set-up, tensor helpers, the point kernels (one Chamfer kernel), the one checkpoint
# convention (with the legacy readers) and the one training loop of every network.
# c10d's ProcessGroupGloo (nn/distributed.cc): its header needs USE_C10D_GLOO and Gloo's headers
# (libgloo-dev); LibTorch itself links libgloo.so.0.
find_library(CAOA_GLOO_LIBRARY gloo REQUIRED)
find_path(CAOA_GLOO_INCLUDE gloo/rendezvous/store.h REQUIRED)
caoa_add_library(caoa_nn
  SOURCES runtime.cc tensor_util.cc point_ops.cc checkpoint.cc legacy_checkpoint.cc
          training_log.cc train_loop.cc distributed.cc
  DEPS caoa_util caoa_geometry ${TORCH_LIBRARIES} ${CAOA_GLOO_LIBRARY})
set_source_files_properties(distributed.cc PROPERTIES COMPILE_DEFINITIONS USE_C10D_GLOO)
target_include_directories(caoa_nn PRIVATE ${CAOA_GLOO_INCLUDE})
# `#pragma omp simd` in the nearest-neighbour kernels (no OpenMP runtime needed).
target_compile_options(caoa_nn PRIVATE -fopenmp-simd)
caoa_add_test(caoa_nn_test SOURCES runtime_test.cc checkpoint_test.cc train_loop_test.cc
              distributed_test.cc
              DEPS caoa_nn)
add_subdirectory(sparse)
