// CAD retrieval: a PointNet descriptor network embeds completed scan objects and CAD point
// clouds into one unit-norm space (InfoNCE on (object, CAD) pairs of a batch), and an index of
// cached library embeddings returns the nearest CAD models of a pool (the whole library, one
// category, or a scan's candidate models).
//
// Inputs are normalised to their unit box (centre, diagonal); orientation is kept, and training
// turns each side about its own up axis (scan +Z, CAD +Y) at random so that the descriptor does
// not depend on the heading.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "caoa/align/embedding_cache.h"
#include "caoa/geometry/types.h"
#include "caoa/nn/training_log.h"
#include "caoa/sim/cad_library.h"

namespace caoa {

struct RetrievalOptions {
  int num_points = 512;      // Points per input (resampled).
  int embedding_dim = 128;
  std::vector<int> widths = {64, 128, 256};  // Shared per-point MLP before the max pool.
  float temperature = 0.07f;  // InfoNCE temperature.
  void Check() const;         // Throws caoa::Error.
};

class DescriptorNet {
 public:
  explicit DescriptorNet(const RetrievalOptions& options = RetrievalOptions(), uint64_t seed = 1);
  ~DescriptorNet();
  DescriptorNet(const DescriptorNet&);  // Shares the weights.
  DescriptorNet& operator=(const DescriptorNet&);

  static DescriptorNet Load(const std::string& path);  // Throws InputError.
  void Save(const std::string& path) const;

  // Unit-norm descriptor (embedding_dim floats); deterministic. Evaluation mode, no gradients.
  std::vector<float> Embed(const Points& points) const;
  std::vector<std::vector<float>> EmbedBatch(const std::vector<Points>& sets) const;

  const RetrievalOptions& options() const;
  std::string Fingerprint() const;

  struct Impl;
  Impl& impl() const { return *impl_; }

 private:
  std::shared_ptr<Impl> impl_;
};

struct RetrievalHit {
  std::string key;
  std::string category;
  float similarity = 0.0f;  // Cosine similarity.
};

// Which library models a query may return.
struct RetrievalPool {
  enum class Kind { kWholeLibrary, kCategory, kCandidates };
  Kind kind = Kind::kWholeLibrary;
  std::string category;                 // kCategory.
  std::vector<std::string> candidates;  // kCandidates: model keys (e.g. the scan's models).
};

class RetrievalIndex {
 public:
  explicit RetrievalIndex(int dimension);
  // Throws caoa::Error on a size mismatch or a duplicate key.
  void Add(const std::string& key, const std::string& category, const std::vector<float>& embedding);
  size_t size() const { return keys_.size(); }
  int dimension() const { return dimension_; }
  // The `k` most similar models of the pool, most similar first.
  std::vector<RetrievalHit> Query(const std::vector<float>& embedding, int k,
                                  const RetrievalPool& pool = RetrievalPool()) const;

 private:
  int dimension_;
  std::vector<std::string> keys_, categories_;
  std::vector<float> matrix_;  // size() x dimension, row-major.
};

struct RetrievalLibraryItem {
  std::string key;       // CadModel::Key().
  std::string category;  // CadModel::category.
  Points points;         // CAD frame.
};
// `num_points` surface samples of each model (deterministic in seed and key).
std::vector<RetrievalLibraryItem> MakeRetrievalLibrary(const std::vector<CadModel>& models,
                                                       int num_points, uint64_t seed);

// Embeds the library (reusing `cache_path` when it was written by the same weights; missing
// models are embedded and the file rewritten; "" = no file) and returns the index.
RetrievalIndex BuildRetrievalIndex(const DescriptorNet& net,
                                   const std::vector<RetrievalLibraryItem>& library,
                                   const std::string& cache_path);

struct RetrievalExample {
  Points object;        // Completed object, scan frame.
  std::string cad_key;  // The annotated model.
  std::string category;
};

struct RetrievalMetrics {
  int count = 0;
  double top1_exact = 0.0, top5_exact = 0.0;        // The annotated model is among the top k.
  double top1_category = 0.0, top5_category = 0.0;  // A model of its category is.
};
// Each query's pool: `pool_kind` kCategory uses the example's category; kCandidates is not
// meaningful here (use RetrievalIndex::Query directly) and is treated as the whole library.
RetrievalMetrics EvaluateRetrieval(const DescriptorNet& net, const RetrievalIndex& index,
                                   const std::vector<RetrievalExample>& queries,
                                   RetrievalPool::Kind pool_kind);

struct RetrievalTrainOptions {
  RetrievalOptions model;
  TrainLoopOptions loop = DefaultLoop();
  bool augment_rotation = true;  // Independent random turns of both sides about their up axes.
  void Check() const;
  static TrainLoopOptions DefaultLoop() {
    TrainLoopOptions loop;
    loop.learning_rate = 1e-3;  // Not in the paper: usual AdamW settings for PointNet.
    loop.weight_decay = 1e-4;
    loop.batch_size = 32;       // In-batch negatives: larger batches are harder.
    loop.epochs = 100;
    return loop;
  }
};

struct RetrievalTrainResult {
  DescriptorNet net;
  std::vector<EpochRecord> history;
  RetrievalMetrics validation;  // Whole-library retrieval of the validation queries.
};
// `library` must hold every example's cad_key. Checkpoint, CSV and PNG under loop.output_dir
// with the name "retrieval".
RetrievalTrainResult TrainRetrieval(const std::vector<RetrievalExample>& train,
                                    const std::vector<RetrievalExample>& validation,
                                    const std::vector<RetrievalLibraryItem>& library,
                                    const RetrievalTrainOptions& options);

}  // namespace caoa
