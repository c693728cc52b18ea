// The jobs behind `caoa train sem`, `caoa train ocam`, `caoa train retrieval` and `caoa eval-pose`:
// training and evaluation of the alignment networks on a CAD library (ShapeNet layout,
// io/cad_library.h) and a completion dataset (dataset/storage.h) whose samples carry
// scan_from_cad. Each job checks its options, loads the library and data, trains (writing the
// checkpoint, CSV log and PNG curve under loop.output_dir) and returns what the command prints.
#pragma once

#include <string>
#include <vector>

#include "caoa/align/ocam.h"
#include "caoa/align/retrieval.h"
#include "caoa/align/sem.h"
#include "caoa/io/cad_labels.h"

namespace caoa {

struct AlignDataOptions {
  std::string library;      // CAD library root (ListCadLibrary).
  // Scan2CAD annotations and ScanNet scene lists that label the library's models and set their
  // splits (io/cad_labels.h); labels.annotations "" = the library as listed.
  CadLabelOptions labels;
  std::string dataset_dir;  // Completion dataset folder and name (DatasetReader::Open).
  std::string dataset_name;
  std::string sem_checkpoint;  // SEM weights for the symmetry vectors ("" = OCAM without SEM).
  bool use_partial = false;    // Objects from the partial scan points instead of the completion.
  // CAPCM weights: objects are the CAPCM completions of the partial points (with the sample's
  // context when the model uses context), i.e. exactly what `caoa align` feeds OCAM and retrieval.
  // "" = the ground-truth completion (or the partial points with use_partial).
  std::string capcm_weights;
  int cad_points = 2048;  // CAD surface samples per model.
  int max_samples = 0;    // 0 = all.
  void Check() const;     // Throws InputError.
};

// SEM trains on the library's symmetry labels only (data.dataset_* are not read): the labelled
// models of the "train" split train, the labelled models of the "val" and "test" splits (held
// out) validate; unlabelled models (io/cad_labels.h) are neither. The loop's on_epoch_end is set
// to the PNG curve writer.
struct SemTrainJobOptions {
  AlignDataOptions data;
  SemTrainOptions train;
};
struct SemTrainJobResult {
  ClassificationMetrics validation;  // count 0: no labelled held-out library model.
  std::string embedding_cache;       // <out>/sem_embeddings.bin of every library model.
  int train_models = 0, heldout_models = 0, unlabelled_models = 0;
  std::string labels;  // CadLabelReport::Summary() with data.labels, else "".
};
SemTrainJobResult RunSemTrainJob(SemTrainJobOptions options);

// OCAM on the dataset's train split, validated on its test split; with data.sem_checkpoint the
// SEM vectors come from that encoder (cached next to it) and the model uses them.
struct OcamTrainJobOptions {
  AlignDataOptions data;
  OcamTrainOptions train;
};
struct OcamTrainJobResult {
  PoseErrorSummary validation;  // Of the final weights on the test split (may be empty).
  std::string labels;           // CadLabelReport::Summary() with data.labels, else "".
};
OcamTrainJobResult RunOcamTrainJob(OcamTrainJobOptions options);

// The retrieval descriptor on the dataset's train split; the index of the library is written to
// <out>/retrieval_embeddings.bin, and the test split is retrieved from two pools.
struct RetrievalTrainJobOptions {
  AlignDataOptions data;
  RetrievalTrainOptions train;
};
struct RetrievalPoolResult {
  std::string pool;  // "whole library", "same category".
  RetrievalMetrics metrics;
};
struct RetrievalTrainJobResult {
  std::vector<RetrievalPoolResult> pools;  // Empty: no test samples, not evaluated.
  std::string labels;                      // CadLabelReport::Summary() with data.labels, else "".
};
RetrievalTrainJobResult RunRetrievalTrainJob(RetrievalTrainJobOptions options);

// Pose errors of a trained OCAM checkpoint on the dataset's test split. Throws InputError when
// the split has no sample whose CAD model is in the library, or the OCAM needs SEM and
// data.sem_checkpoint is empty.
struct PoseEvalJobOptions {
  AlignDataOptions data;
  std::string checkpoint;  // OCAM checkpoint or weights.
};
PoseErrorSummary RunPoseEvalJob(const PoseEvalJobOptions& options);

}  // namespace caoa
