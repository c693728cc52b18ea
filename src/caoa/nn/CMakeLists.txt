# Everything that touches LibTorch lives here (torch/torch.h costs ~30 s per translation unit):
# the runtime set-up, tensor helpers, the point kernels (one Chamfer kernel), the one checkpoint
# convention (with the legacy readers) and the one training loop of every network.
caoa_add_library(caoa_nn
  SOURCES runtime.cc tensor_util.cc point_ops.cc checkpoint.cc legacy_checkpoint.cc
          training_log.cc train_loop.cc
  DEPS caoa_util caoa_geometry ${TORCH_LIBRARIES})
# `#pragma omp simd` in the nearest-neighbour kernels (no OpenMP runtime needed).
target_compile_options(caoa_nn PRIVATE -fopenmp-simd)
caoa_add_test(caoa_nn_test SOURCES runtime_test.cc checkpoint_test.cc train_loop_test.cc
              DEPS caoa_nn)
