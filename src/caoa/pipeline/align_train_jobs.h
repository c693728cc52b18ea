// The jobs behind `caoa train sem`, `caoa train ocam`, `caoa train retrieval` and `caoa eval-pose`:
// training and evaluation of the alignment networks on a CAD library (ShapeNet layout,
// io/cad_library.h) and a completion dataset (dataset/storage.h) whose samples carry
// scan_from_cad. Each job checks its options, loads the library and data, trains (writing the
// checkpoint, CSV log and PNG curve under loop.output_dir) and returns what the command prints.
//
// Splits: a sample of split "train" trains, "val" and "test" are held out (never trained on).
// For an object-only dataset (SN-Indoor, PCN, ShapeNet-55/34: views of one CAD model in its own
// frame) a sample's split is its model's split in the library given now, not the one stored at
// build time, so that a library whose splits change (a real library labelled later) needs no new
// dataset; for S2C-Completion it is the stored split of the sample (its scan's).
#pragma once

#include <string>
#include <vector>

#include "caoa/align/ocam.h"
#include "caoa/align/retrieval.h"
#include "caoa/align/sem.h"
#include "caoa/io/cad_labels.h"

namespace caoa {

struct AlignDataOptions {
  std::string library;  // CAD library root (ListCadLibrary).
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
  // With capcm_weights: a file caching the completions by sample id (align/embedding_cache.h
  // layout, tagged with the CAPCM weights' fingerprint and the dataset name), read where it
  // matches and rewritten when a completion had to be computed, so that runs on the same data
  // complete each sample once. "" = no cache.
  std::string completion_cache;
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

// SEM weights of either architecture scored on the library's labelled held-out models (val and
// test), with the examples TrainSem validates on (data.cad_points surface samples, seed 1): the
// numbers of `caoa train sem` for any weights, so that SEMs trained elsewhere compare on the
// same labels. Throws InputError when the library has no labelled held-out model.
struct SemEvalJobOptions {
  AlignDataOptions data;
  std::string weights;  // SEM weights or checkpoint.
  void Check() const;   // Throws InputError.
};
struct SemEvalJobResult {
  ClassificationMetrics metrics;
  std::string architecture;  // SemArchitectureName of the weights.
  std::string labels;        // CadLabelReport::Summary() with data.labels, else "".
};
SemEvalJobResult RunSemEvalJob(const SemEvalJobOptions& options);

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
// <out>/retrieval_embeddings.bin, and the held-out samples (val and test) validate and are
// retrieved from two pools. Retrieval objects are in the scan convention (+Z up): the samples of
// an object-only dataset, in the CAD frame (+Y up), are turned upright into it (+Y -> +Z, a
// quarter turn about +X), so that the descriptor serves `caoa align` whatever data trained it.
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

// `caoa eval-retrieval`: retrieval of held-out dataset objects by trained weights, with the
// whole library as candidates and with the library models of the query's category (the query's
// own model is among them, and is the right answer). Queries are the objects of the chosen split
// (as in training: partial points, CAPCM completions or ground-truth completions), in the scan
// convention, each turned about its up axis by a seeded random angle unless canonical_heading
// (an object in a scan has any heading; the library models keep theirs).
struct RetrievalEvalJobOptions {
  AlignDataOptions data;
  std::string weights;             // Retrieval weights (models/) or training checkpoint.
  std::string split = "held-out";  // "held-out" (val and test), "val", "test" or "train".
  bool canonical_heading = false;  // Keep each query's heading (the CAD's, in object-only data).
  uint64_t seed = 1;               // Of the query headings.
  std::string output_json;         // Results as JSON ("" = none); written atomically.
  void Check() const;              // Throws InputError.
};
struct RetrievalCategoryResult {
  std::string category;
  int library_models = 0;  // Candidates of the same-category pool.
  // Expected accuracy of a random ranking: mean over the queries of min(1, k / candidates).
  double chance_top1 = 0.0, chance_top5 = 0.0;
  RetrievalMetrics metrics;  // Same-category pool.
};
struct RetrievalEvalJobResult {
  std::vector<RetrievalPoolResult> pools;           // "whole library", "same category".
  double chance_top1 = 0.0, chance_top5 = 0.0;      // Of the same-category pool, over all queries.
  std::vector<RetrievalCategoryResult> categories;  // By name.
  int library_models = 0, query_models = 0;         // Distinct models queried.
  std::string labels;  // The label report's summary, with --annotations.
};
// Throws InputError when the split has no sample whose model is in the library.
RetrievalEvalJobResult RunRetrievalEvalJob(const RetrievalEvalJobOptions& options);

// Pose errors of a trained OCAM checkpoint on the dataset's test split. Throws InputError when
// the split has no sample whose CAD model is in the library, or the OCAM needs SEM and
// data.sem_checkpoint is empty.
struct PoseEvalJobOptions {
  AlignDataOptions data;
  std::string checkpoint;  // OCAM checkpoint or weights.
};
PoseErrorSummary RunPoseEvalJob(const PoseEvalJobOptions& options);

}  // namespace caoa
