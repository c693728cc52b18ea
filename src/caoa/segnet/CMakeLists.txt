# The learned instance segmenter (issue #22): learned merging of over-segments with a small
# point network (LibTorch), its training and evaluation; torch-free public headers.
caoa_add_library(caoa_segnet
  SOURCES segment_graph.cc learned_segmenter.cc learned_train.cc
  DEPS caoa_segment caoa_nn)
caoa_add_test(caoa_segnet_test SOURCES learned_segmenter_test.cc
              DEPS caoa_segnet caoa_sim caoa_testing TIMEOUT 300)
