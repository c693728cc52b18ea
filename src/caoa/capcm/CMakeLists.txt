# CAPCM: the context-aware point cloud completion network (LibTorch), training (on nn/'s loop
# and Chamfer kernel), inference and evaluation. Only the .cc files that need it include torch/torch.h.
caoa_add_library(caoa_capcm
  SOURCES capcm_options.cc network.cc odgnet.cc model.cc train.cc evaluate.cc
  DEPS caoa_nn caoa_dataset)
caoa_add_test(caoa_capcm_test SOURCES capcm_test.cc DEPS caoa_capcm TIMEOUT 300)
