# SEM (symmetry encoder), OCAM (object-CAD alignment) and CAD retrieval networks, on LibTorch.
# Only the *_net.cc / torch_ops.cc files include torch/torch.h (~30 s each to compile); the
# public headers are torch-free (pimpl).
caoa_add_library(caoa_align
  SOURCES
    embedding_cache.cc
    export_weights.cc
    point_prep.cc
    pose_eval.cc
    torch_ops.cc
    sem_net.cc
    ocam_net.cc
    retrieval_net.cc
  DEPS caoa_nn caoa_sparse caoa_dataset caoa_eval)
caoa_add_test(caoa_align_test SOURCES align_test.cc align_light_test.cc pool_weights_test.cc
              ocam_sparse_test.cc
              DEPS caoa_align caoa_sim)
caoa_add_test(caoa_sem_ptv3_test SOURCES sem_ptv3_test.cc DEPS caoa_align caoa_sim)
