# CAPCM: the context-aware point cloud completion network (LibTorch), its Chamfer losses,
# training, inference and evaluation. Only the .cc files that need it include torch/torch.h.
caoa_add_library(caoa_capcm
  SOURCES capcm_options.cc point_ops.cc network.cc model.cc train.cc evaluate.cc
  DEPS caoa_nn caoa_dataset)
# `#pragma omp simd` in the nearest-neighbour kernels (no OpenMP runtime needed).
target_compile_options(caoa_capcm PRIVATE -fopenmp-simd)
caoa_add_test(caoa_capcm_test SOURCES capcm_test.cc DEPS caoa_capcm TIMEOUT 300)
