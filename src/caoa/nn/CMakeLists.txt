# Everything that touches LibTorch lives here (torch/torch.h costs ~30 s per translation unit).
caoa_add_library(caoa_nn SOURCES runtime.cc DEPS caoa_util ${TORCH_LIBRARIES})
caoa_add_test(caoa_nn_test SOURCES runtime_test.cc DEPS caoa_nn)
