# The end-to-end pipeline behind `caoa align`: masks -> object + context -> CAPCM -> retrieval ->
# SEM -> OCAM (or a classical baseline) -> poses, CSV / JSON / PLY / PNG outputs, many scans.
# Torch-free sources: the networks are reached through the pimpl headers of capcm and align.
caoa_add_library(caoa_pipeline
  SOURCES scan_objects.cc cad_pool.cc aligner.cc outputs.cc align_job.cc benchmark.cc
          pose_refinement.cc box_eval.cc learning_curves.cc model_assignment.cc object_size.cc
          align_train_jobs.cc
          segment_job.cc shipped_models.cc segmenter_masks.cc demo.cc box_check_job.cc
          scan_benchmark.cc scan_statistics.cc cad_pool_index.cc completion_pictures.cc
          dataset_pictures.cc
          vox_pool.cc
  DEPS caoa_align caoa_capcm caoa_baseline caoa_render caoa_dataset caoa_segment caoa_eval caoa_io
       caoa_nn caoa_vox_mesh)
# The shipped models (shipped_models.h): after $CAOA_MODELS and an installed share/caoa/models,
# the models/ of this source tree.
set_property(SOURCE shipped_models.cc APPEND PROPERTY COMPILE_DEFINITIONS
  CAOA_SOURCE_MODELS_DIR="${PROJECT_SOURCE_DIR}/models")
target_link_libraries(caoa_pipeline PRIVATE ${CMAKE_DL_LIBS})
# The tests build their worlds with the simulator (testing/tiny_world.h).
caoa_add_test(caoa_pipeline_test SOURCES pipeline_test.cc DEPS caoa_pipeline caoa_tiny_models
              caoa_tiny_world caoa_sim TIMEOUT 600)
# SEM / OCAM / retrieval training and pose evaluation jobs, and the export of their checkpoints.
caoa_add_test(caoa_align_train_jobs_test SOURCES align_train_jobs_test.cc DEPS caoa_pipeline
              caoa_tiny_world caoa_sim TIMEOUT 600)
caoa_add_test(caoa_model_assignment_test SOURCES model_assignment_test.cc DEPS caoa_pipeline)
# The pictures of completions and of dataset samples (capcm/ and dataset/ do not draw).
caoa_add_test(caoa_pictures_test SOURCES pictures_test.cc DEPS caoa_pipeline)
caoa_add_test(caoa_box_eval_test SOURCES box_eval_test.cc DEPS caoa_pipeline)
# `caoa benchmark-scan` on the real scene0000_00 (skipped without ../shared/data/real).
caoa_add_test(caoa_scan_benchmark_test SOURCES scan_benchmark_test.cc DEPS caoa_pipeline
              TIMEOUT 300)
# Malformed weight files and checkpoints for every network loader (docs/reliability.md).
caoa_add_test(caoa_malformed_weights_test SOURCES malformed_weights_test.cc
  DEPS caoa_align caoa_capcm caoa_segment TIMEOUT 300)
# `caoa library import-vox` / `mesh-error` (real pool files from shared/data/real when present).
caoa_add_test(caoa_vox_pool_test SOURCES vox_pool_test.cc DEPS caoa_pipeline)
# `caoa scan-stats`: a scan beside its posed CAD models (tiny world; real scene0000_00 if present).
caoa_add_test(caoa_scan_statistics_test SOURCES scan_statistics_test.cc DEPS caoa_pipeline
              caoa_tiny_world caoa_sim TIMEOUT 300)
# `caoa library index`: the CAD pool index (a five-model library, the shipped weights).
caoa_add_test(caoa_cad_pool_index_test SOURCES cad_pool_index_test.cc DEPS caoa_pipeline
              TIMEOUT 300)
# Where the shipped models are found: $CAOA_MODELS, installed, source tree (shipped_models.h).
caoa_add_test(caoa_shipped_models_test SOURCES shipped_models_test.cc DEPS caoa_pipeline)
