# The built-in 3D instance segmenter: structure removal, clustering and a random-forest cluster
# classifier (no LibTorch), its training and evaluation (`caoa train segmenter`, exe/).
caoa_add_library(caoa_segment
  SOURCES structure.cc features.cc forest.cc split.cc segment.cc train.cc train_job.cc
  DEPS caoa_io OpenMP::OpenMP_CXX)
caoa_add_test(caoa_segment_test SOURCES segment_test.cc DEPS caoa_segment caoa_sim TIMEOUT 300)

