// SEM, the symmetry encoder module: a small point transformer over kNN patches of CAD points
// (canonical CAD frame), trained to classify symmetric / not symmetric (or none / 2 / 4 / inf
// fold), whose pooled 128-d embedding is the symmetry vector fed to OCAM.
//
// Architecture (the CPU-sized stand-in for PointTransformerV3): the input is normalised to its
// unit box (orientation kept), grouped into `num_patches` farthest-point-sampled patches of
// `patch_size` neighbours; a shared MLP + max pool embeds each patch, an MLP of the patch centre
// adds its position, `num_layers` self-attention blocks mix the tokens, max + mean pooling and a
// linear layer with LayerNorm give the embedding, and an MLP head the class logits.
//
// Architecture kPtv3: the Point Transformer V3 encoder (nn/sparse/point_transformer_v3.h) on the
// same normalised points (x, y, z as features, grid-quantised at ptv3.grid_size), its last stage's
// voxels max + mean pooled, then the same projection, LayerNorm and head. Two configurations of
// the same code: SemOptions::Ptv3Compact() and SemOptions::Ptv3Paper().
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "caoa/align/embedding_cache.h"
#include "caoa/geometry/types.h"
#include "caoa/io/cad_library.h"
#include "caoa/io/scan2cad.h"
#include "caoa/nn/sparse/ptv3_options.h"
#include "caoa/nn/training_log.h"

namespace caoa {

enum class SemTask {
  kBinary,     // Symmetric (any rotational symmetry) or not: BCE on one logit (the paper's SEM).
  kFourClass,  // None / 2-fold / 4-fold / infinite: cross-entropy (the paper's variant).
};

enum class SemArchitecture {
  kTransformer,  // "transformer": the stand-in above (every SEM trained before PTv3).
  kPtv3,         // "ptv3": Point Transformer V3.
};
const char* SemArchitectureName(SemArchitecture architecture);
// Throws caoa::Error on an unknown name.
SemArchitecture SemArchitectureFromName(const std::string& name);

struct SemOptions {
  SemTask task = SemTask::kBinary;
  SemArchitecture architecture = SemArchitecture::kTransformer;
  int num_points = 1024;    // CAD points per input (resampled to this size).
  int num_patches = 64;     // Tokens.
  int patch_size = 16;      // Points per patch.
  int embedding_dim = 128;  // Token width and the symmetry vector's size (paper: 128).
  int num_layers = 3;       // Self-attention blocks.
  int num_heads = 4;
  int feedforward_dim = 256;
  // The encoder of kPtv3 (in_channels 3; num_patches .. feedforward_dim are then unused).
  sparse::PointTransformerV3Options ptv3 = sparse::PointTransformerV3Options::Compact();
  void Check() const;  // Throws caoa::Error.
  int NumClasses() const { return task == SemTask::kBinary ? 1 : 4; }
  // A network that trains in seconds on one core (tests and smoke runs).
  static SemOptions Tiny() {
    SemOptions options;
    options.num_points = 256;
    options.num_patches = 32;
    options.patch_size = 8;
    options.embedding_dim = 32;
    options.num_layers = 1;
    options.num_heads = 2;
    options.feedforward_dim = 64;
    return options;
  }
  // PTv3 SEM: the compact encoder (trains on 2 CPU cores) or the published one (paper), with the
  // 128-d embedding.
  static SemOptions Ptv3Compact();
  static SemOptions Ptv3Paper();
};

// Class index of a label: binary 0 = none, 1 = symmetric; four-class 0..3 in enum order.
int SemClassOf(Symmetry symmetry, SemTask task);

struct SymmetryPrediction {
  int label = 0;                     // Class index as SemClassOf.
  std::vector<float> probabilities;  // Binary: {P(symmetric)}; four-class: softmax.
};

class SymmetryEncoder {
 public:
  explicit SymmetryEncoder(const SemOptions& options = SemOptions(), uint64_t seed = 1);
  ~SymmetryEncoder();
  // Copies share the weights.
  SymmetryEncoder(const SymmetryEncoder&);
  SymmetryEncoder& operator=(const SymmetryEncoder&);

  // From a checkpoint written by TrainSem or Save (options restored). Throws InputError.
  static SymmetryEncoder Load(const std::string& path);
  void Save(const std::string& path) const;

  // The symmetry vector (embedding_dim floats) of CAD points in the canonical CAD frame (at
  // least patch_size points; resampled to num_points). Evaluation mode, no gradients.
  std::vector<float> Embed(const Points& cad_points) const;
  std::vector<std::vector<float>> EmbedBatch(const std::vector<Points>& cad_points) const;
  SymmetryPrediction Classify(const Points& cad_points) const;

  const SemOptions& options() const;
  std::string Fingerprint() const;  // Digest of the weights (embedding cache tag).
  int64_t ParameterCount() const;
  // Multiply-adds per object of embedding `cad_points` in one batch (encoder, pooling and the
  // projection; the head is not counted): PTv3's counted in its forward over these inputs (the
  // voxels vary with the shape), the stand-in's from its fixed token sizes.
  double MultiplyAddsPerObject(const std::vector<Points>& cad_points) const;

  struct Impl;
  Impl& impl() const { return *impl_; }

 private:
  std::shared_ptr<Impl> impl_;
};

struct SemExample {
  std::string key;    // CadModel::Key().
  Points cad_points;  // Canonical CAD frame; any size >= SemOptions::patch_size.
  Symmetry symmetry = Symmetry::kNone;
};
// `num_points` surface samples of each model (deterministic in seed and the model key).
std::vector<SemExample> MakeSemExamples(const std::vector<CadModel>& models, int num_points,
                                        uint64_t seed);

struct ClassificationMetrics {
  int count = 0;
  double accuracy = 0.0;
  // Binary: precision / recall / F1 of the "symmetric" class; four-class: macro averages.
  double precision = 0.0, recall = 0.0, f1 = 0.0;
};
ClassificationMetrics EvaluateSem(const SymmetryEncoder& encoder,
                                  const std::vector<SemExample>& examples);

struct SemTrainOptions {
  SemOptions model;
  TrainLoopOptions loop = DefaultLoop();
  // Per epoch: a fresh random subset of each example's points and 2 mm Gaussian jitter.
  bool augment = true;
  void Check() const;
  static TrainLoopOptions DefaultLoop() {
    TrainLoopOptions loop;
    loop.learning_rate = 1e-4;  // Paper: AdamW 1e-4, weight decay 1e-3, cosine to 1e-6.
    loop.weight_decay = 1e-3;
    return loop;
  }
};

struct SemTrainResult {
  SymmetryEncoder encoder;
  std::vector<EpochRecord> history;
  ClassificationMetrics validation;  // Of the final weights (empty set: zeros).
};
// Checkpoint, CSV and PNG under loop.output_dir with the name "sem".
SemTrainResult TrainSem(const std::vector<SemExample>& train,
                        const std::vector<SemExample>& validation, const SemTrainOptions& options);

// Embeddings of library models keyed by CadModel::Key(). When `path` is not empty and holds a
// cache written by the same weights, it is reused; models missing from it are embedded (points
// from MakeSemExamples with `seed`) and the file is rewritten.
EmbeddingCache BuildSemEmbeddingCache(const SymmetryEncoder& encoder,
                                      const std::vector<CadModel>& models, const std::string& path,
                                      uint64_t seed = 7);

}  // namespace caoa
