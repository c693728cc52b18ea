#include <torch/torch.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <unordered_set>

#include "caoa/align/point_prep.h"
#include "caoa/align/retrieval.h"
#include "caoa/align/torch_ops.h"
#include "caoa/nn/checkpoint.h"
#include "caoa/nn/train_loop.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"
#include "caoa/util/random.h"
#include "caoa/util/string.h"

namespace caoa {

namespace {

constexpr char kRetrievalKind[] = "retrieval";

// The options stored in weights and checkpoints (nn/checkpoint.h); the layer widths as
// "64,128,256".
NetworkOptionValues RetrievalOptionValues(const RetrievalOptions& o) {
  NetworkOptionValues values;
  values.ints = {{"num_points", o.num_points}, {"embedding_dim", o.embedding_dim}};
  values.doubles = {{"temperature", static_cast<double>(o.temperature)}};
  std::string widths;
  for (int w : o.widths) widths += (widths.empty() ? "" : ",") + std::to_string(w);
  values.strings = {{"widths", widths}};
  return values;
}

RetrievalOptions RetrievalOptionsFromValues(const NetworkOptionValues& v, const std::string& path) {
  RetrievalOptions o;
  o.num_points = static_cast<int>(v.Int("num_points", path));
  o.embedding_dim = static_cast<int>(v.Int("embedding_dim", path));
  o.temperature = static_cast<float>(v.Double("temperature", path));
  o.widths.clear();
  for (const std::string& width : Split(v.String("widths", path), ',')) {
    CAOA_CHECK_INPUT(!width.empty() && width.find_first_not_of("0123456789") == std::string::npos,
                     path, "bad retrieval layer widths '" << v.String("widths", path) << "'");
    o.widths.push_back(std::stoi(width));
  }
  o.Check();
  return o;
}

}  // namespace

struct PointNetImpl : torch::nn::Module {
  explicit PointNetImpl(const RetrievalOptions& options) : options(options) {
    int in = 3;
    for (int width : options.widths) {
      point_mlp->push_back(torch::nn::Linear(in, width));
      point_mlp->push_back(torch::nn::ReLU());
      in = width;
    }
    register_module("point_mlp", point_mlp);
    head = register_module("head",
                           torch::nn::Sequential(torch::nn::Linear(in, in), torch::nn::ReLU(),
                                                 torch::nn::Linear(in, options.embedding_dim)));
  }

  // [B, N, 3] -> unit-norm [B, E].
  torch::Tensor forward(const torch::Tensor& points) {
    CheckTensor(points, {-1, -1, 3}, "PointNet input");
    const torch::Tensor pooled = std::get<0>(point_mlp->forward(points).max(1));
    return torch::nn::functional::normalize(head->forward(pooled),
                                            torch::nn::functional::NormalizeFuncOptions().dim(1));
  }

  RetrievalOptions options;
  torch::nn::Sequential point_mlp, head{nullptr};
};
TORCH_MODULE(PointNet);

struct DescriptorNet::Impl {
  explicit Impl(const RetrievalOptions& options) : net(options) {}
  PointNet net;

  torch::Tensor Prepare(const std::vector<Points>& sets, const std::vector<uint64_t>& seeds) const {
    std::vector<Points> normalised;
    for (size_t i = 0; i < sets.size(); ++i) {
      normalised.push_back(
          NormalizeToUnitBox(ResamplePoints(sets[i], net->options.num_points, seeds[i])));
    }
    return StackPoints(normalised);
  }
};

void RetrievalOptions::Check() const {
  CAOA_CHECK(num_points >= 1 && embedding_dim >= 1 && !widths.empty() && temperature > 0)
      << "retrieval options";
  for (int w : widths) CAOA_CHECK_GE(w, 1);
}

DescriptorNet::DescriptorNet(const RetrievalOptions& options, uint64_t seed) {
  options.Check();
  torch::manual_seed(seed);
  impl_ = std::make_shared<Impl>(options);
  impl_->net->eval();
}
DescriptorNet::~DescriptorNet() = default;
DescriptorNet::DescriptorNet(const DescriptorNet&) = default;
DescriptorNet& DescriptorNet::operator=(const DescriptorNet&) = default;

DescriptorNet DescriptorNet::Load(const std::string& path) {
  DescriptorNet net(
      RetrievalOptionsFromValues(ReadCheckpointHeader(path, kRetrievalKind).options, path));
  LoadCheckpoint(path, kRetrievalKind, *net.impl_->net, nullptr);
  net.impl_->net->eval();
  return net;
}

void DescriptorNet::Save(const std::string& path) const {
  CheckpointHeader header;
  header.kind = kRetrievalKind;
  header.options = RetrievalOptionValues(options());
  SaveCheckpoint(path, header, *impl_->net, nullptr);
}

const RetrievalOptions& DescriptorNet::options() const { return impl_->net->options; }
std::string DescriptorNet::Fingerprint() const { return ModuleFingerprint(*impl_->net); }

std::vector<std::vector<float>> DescriptorNet::EmbedBatch(const std::vector<Points>& sets) const {
  if (sets.empty()) return {};
  torch::NoGradGuard no_grad;
  impl_->net->eval();
  const torch::Tensor e =
      impl_->net->forward(impl_->Prepare(sets, std::vector<uint64_t>(sets.size(), 1))).contiguous();
  std::vector<std::vector<float>> out;
  for (int64_t i = 0; i < e.size(0); ++i) {
    const float* row = e.data_ptr<float>() + i * e.size(1);
    out.emplace_back(row, row + e.size(1));
  }
  return out;
}

std::vector<float> DescriptorNet::Embed(const Points& points) const {
  return EmbedBatch({points}).front();
}

RetrievalIndex::RetrievalIndex(int dimension) : dimension_(dimension) {
  CAOA_CHECK_GT(dimension, 0);
}

void RetrievalIndex::Add(const std::string& key, const std::string& category,
                         const std::vector<float>& embedding) {
  CAOA_CHECK_EQ(embedding.size(), static_cast<size_t>(dimension_));
  CAOA_CHECK(std::find(keys_.begin(), keys_.end(), key) == keys_.end())
      << "duplicate model " << key;
  keys_.push_back(key);
  categories_.push_back(category);
  matrix_.insert(matrix_.end(), embedding.begin(), embedding.end());
}

std::vector<RetrievalHit> RetrievalIndex::Query(const std::vector<float>& embedding, int k,
                                                const RetrievalPool& pool) const {
  CAOA_CHECK_EQ(embedding.size(), static_cast<size_t>(dimension_));
  std::unordered_set<std::string> candidates(pool.candidates.begin(), pool.candidates.end());
  std::vector<std::pair<float, size_t>> scored;
  scored.reserve(keys_.size());
  for (size_t i = 0; i < keys_.size(); ++i) {
    if (pool.kind == RetrievalPool::Kind::kCategory && categories_[i] != pool.category) continue;
    if (pool.kind == RetrievalPool::Kind::kCandidates && !candidates.count(keys_[i])) continue;
    const float* row = matrix_.data() + i * dimension_;
    float dot = 0.0f;
    for (int d = 0; d < dimension_; ++d) dot += row[d] * embedding[d];
    scored.emplace_back(dot, i);
  }
  const size_t count = std::min(scored.size(), static_cast<size_t>(std::max(k, 0)));
  std::partial_sort(scored.begin(), scored.begin() + count, scored.end(),
                    [](const auto& a, const auto& b) { return a.first > b.first; });
  std::vector<RetrievalHit> hits;
  for (size_t i = 0; i < count; ++i) {
    hits.push_back({keys_[scored[i].second], categories_[scored[i].second], scored[i].first});
  }
  return hits;
}

std::vector<RetrievalLibraryItem> MakeRetrievalLibrary(const std::vector<CadModel>& models,
                                                       int num_points, uint64_t seed) {
  std::vector<RetrievalLibraryItem> library;
  for (const CadModel& model : models) {
    library.push_back({model.Key(), model.category,
                       SampleMeshPoints(model.mesh, num_points, DeriveSeed(seed, model.Key()))});
  }
  return library;
}

RetrievalIndex BuildRetrievalIndex(const DescriptorNet& net,
                                   const std::vector<RetrievalLibraryItem>& library,
                                   const std::string& cache_path) {
  const std::string tag = "retrieval:" + net.Fingerprint();
  EmbeddingCache cache =
      EmbeddingCache::LoadIfMatching(cache_path, net.options().embedding_dim, tag);
  std::vector<size_t> missing;
  for (size_t i = 0; i < library.size(); ++i) {
    if (!cache.Contains(library[i].key)) missing.push_back(i);
  }
  constexpr size_t kBatch = 64;
  for (size_t start = 0; start < missing.size(); start += kBatch) {
    std::vector<Points> sets;
    const size_t end = std::min(missing.size(), start + kBatch);
    for (size_t i = start; i < end; ++i) sets.push_back(library[missing[i]].points);
    const auto embeddings = net.EmbedBatch(sets);
    for (size_t i = start; i < end; ++i) cache.Put(library[missing[i]].key, embeddings[i - start]);
  }
  if (!cache_path.empty() && !missing.empty()) cache.Save(cache_path);
  RetrievalIndex index(cache.dimension());
  for (const RetrievalLibraryItem& item : library) {
    index.Add(item.key, item.category, *cache.Find(item.key));
  }
  return index;
}

RetrievalMetrics EvaluateRetrieval(const DescriptorNet& net, const RetrievalIndex& index,
                                   const std::vector<RetrievalExample>& queries,
                                   RetrievalPool::Kind pool_kind) {
  RetrievalMetrics m;
  m.count = static_cast<int>(queries.size());
  if (queries.empty()) return m;
  std::vector<Points> sets;
  for (const RetrievalExample& q : queries) sets.push_back(q.object);
  const auto embeddings = net.EmbedBatch(sets);
  for (size_t i = 0; i < queries.size(); ++i) {
    RetrievalPool pool;
    if (pool_kind == RetrievalPool::Kind::kCategory) {
      pool.kind = RetrievalPool::Kind::kCategory;
      pool.category = queries[i].category;
    }
    const std::vector<RetrievalHit> hits = index.Query(embeddings[i], 5, pool);
    for (size_t rank = 0; rank < hits.size(); ++rank) {
      if (hits[rank].key == queries[i].cad_key) {
        m.top5_exact += 1;
        if (rank == 0) m.top1_exact += 1;
        break;
      }
    }
    for (size_t rank = 0; rank < hits.size(); ++rank) {
      if (hits[rank].category == queries[i].category) {
        m.top5_category += 1;
        if (rank == 0) m.top1_category += 1;
        break;
      }
    }
  }
  for (double* v : {&m.top1_exact, &m.top5_exact, &m.top1_category, &m.top5_category}) {
    *v /= m.count;
  }
  return m;
}

void RetrievalTrainOptions::Check() const {
  model.Check();
  loop.Check();
}

namespace {

// Symmetric InfoNCE over a batch of (object, CAD) pairs; other pairs with the same CAD model are
// masked out of the negatives.
torch::Tensor InfoNceLoss(const torch::Tensor& objects, const torch::Tensor& cads,
                          const std::vector<std::string>& keys, float temperature) {
  const int64_t b = objects.size(0);
  torch::Tensor logits = torch::mm(objects, cads.t()) / temperature;
  torch::Tensor same = torch::zeros({b, b}, torch::kBool);
  auto same_access = same.accessor<bool, 2>();
  for (int64_t i = 0; i < b; ++i) {
    for (int64_t j = 0; j < b; ++j) same_access[i][j] = i != j && keys[i] == keys[j];
  }
  logits = logits.masked_fill(same, -1e9);
  const torch::Tensor labels = torch::arange(b, torch::kInt64);
  return 0.5 * (torch::nn::functional::cross_entropy(logits, labels) +
                torch::nn::functional::cross_entropy(logits.t(), labels));
}

}  // namespace

RetrievalTrainResult TrainRetrieval(const std::vector<RetrievalExample>& train,
                                    const std::vector<RetrievalExample>& validation,
                                    const std::vector<RetrievalLibraryItem>& library,
                                    const RetrievalTrainOptions& options) {
  options.Check();
  CAOA_CHECK_GE(train.size(), 2u) << "retrieval training needs at least two pairs";
  std::map<std::string, const RetrievalLibraryItem*> by_key;
  for (const RetrievalLibraryItem& item : library) by_key[item.key] = &item;
  for (const auto* set : {&train, &validation}) {
    for (const RetrievalExample& e : *set) {
      CAOA_CHECK(by_key.count(e.cad_key)) << "model " << e.cad_key << " not in the library";
      CAOA_CHECK(!e.object.empty()) << "retrieval example without points";
    }
  }
  RetrievalTrainResult result{DescriptorNet(options.model, options.loop.seed), {}, {}};
  DescriptorNet::Impl& impl = result.net.impl();
  torch::optim::AdamW optimizer(impl.net->parameters(),
                                torch::optim::AdamWOptions(options.loop.learning_rate)
                                    .weight_decay(options.loop.weight_decay));
  const size_t batch_size = std::max(2, options.loop.batch_size);
  TrainingHooks hooks;
  hooks.steps_per_epoch = (train.size() + batch_size - 1) / batch_size;
  hooks.train_epoch = [&](int epoch, DataParallel& parallel, Progress* progress) {
    Rng rng(DeriveSeed(options.loop.seed, "retrieval_epoch", epoch));
    std::vector<size_t> order(train.size());
    std::iota(order.begin(), order.end(), 0);
    for (size_t i = order.size(); i > 1; --i)
      std::swap(order[i - 1], order[rng.UniformInt(0, i - 1)]);
    double loss_sum = 0.0;
    size_t counted = 0;
    for (const BatchShard& shard : parallel.Batches(order.size(), batch_size)) {
      if (shard.global_size() < 2) continue;  // A lone pair has no negatives.
      // Every rank draws the whole global batch's numbers (the same stream as one process) and
      // keeps its part's. InfoNCE's negatives are the pairs of the rank's part (as under DDP).
      std::vector<Points> objects, cads;
      std::vector<std::string> keys;
      std::vector<uint64_t> seeds;
      for (size_t i = shard.begin; i < shard.end; ++i) {
        const RetrievalExample& e = train[order[i]];
        const double a = options.augment_rotation ? rng.Uniform(0, 2 * M_PI) : 0.0;
        const double c = options.augment_rotation ? rng.Uniform(0, 2 * M_PI) : 0.0;
        const uint64_t seed = rng.NextU64();
        if (i < shard.local_begin || i >= shard.local_end) continue;
        const Points& cad = by_key[e.cad_key]->points;
        // Each side about its own frame's up axis: scans are +Z up, CAD models +Y up.
        objects.push_back(a != 0.0 ? RotatedAboutAxis(e.object, ScanUpAxis(), a, Centroid(e.object))
                                   : e.object);
        cads.push_back(c != 0.0 ? RotatedAboutAxis(cad, CadUpAxis(), c, Vector3f::Zero()) : cad);
        keys.push_back(e.cad_key);
        seeds.push_back(seed);
      }
      optimizer.zero_grad();
      const bool has_negatives = keys.size() >= 2;
      if (has_negatives) {
        const torch::Tensor loss = InfoNceLoss(impl.net->forward(impl.Prepare(objects, seeds)),
                                               impl.net->forward(impl.Prepare(cads, seeds)), keys,
                                               options.model.temperature);
        loss.backward();
        loss_sum += loss.item<double>() * keys.size();
        counted += keys.size();
        progress->Advance(1, StrCat("loss ", loss.item<double>()));
      } else {
        progress->Advance(1);
      }
      // A part of one pair has no negatives: it contributes no gradient.
      parallel.AverageGradients(*impl.net, has_negatives ? keys.size() : 0, shard.global_size());
      optimizer.step();
    }
    const std::vector<double> sums = parallel.Sum({loss_sum, static_cast<double>(counted)});
    return sums[1] > 0 ? sums[0] / sums[1] : 0.0;
  };
  if (!validation.empty()) {
    hooks.validate = [&](EpochRecord* record) {
      std::vector<Points> objects, cads;
      std::vector<std::string> keys;
      for (const RetrievalExample& e : validation) {
        objects.push_back(e.object);
        cads.push_back(by_key[e.cad_key]->points);
        keys.push_back(e.cad_key);
      }
      const std::vector<uint64_t> seeds(keys.size(), 1);
      record->validation_loss = keys.size() >= 2
                                    ? InfoNceLoss(impl.net->forward(impl.Prepare(objects, seeds)),
                                                  impl.net->forward(impl.Prepare(cads, seeds)),
                                                  keys, options.model.temperature)
                                          .item<double>()
                                    : std::numeric_limits<double>::quiet_NaN();
      const RetrievalMetrics m =
          EvaluateRetrieval(result.net, BuildRetrievalIndex(result.net, library, ""), validation,
                            RetrievalPool::Kind::kWholeLibrary);
      record->metrics = {{"top1_exact", m.top1_exact},
                         {"top5_exact", m.top5_exact},
                         {"top1_category", m.top1_category}};
    };
  }
  const TrainingRun run = NamedTrainingRun(options.loop.output_dir, "retrieval", kRetrievalKind,
                                           RetrievalOptionValues(options.model));
  result.history = RunTrainingLoop(options.loop, run, *impl.net, optimizer, hooks).history;
  // Rank 0 alone evaluates (the other ranks' result has only the weights).
  if (!validation.empty() && options.loop.distributed.is_main()) {
    result.validation = EvaluateRetrieval(result.net, BuildRetrievalIndex(result.net, library, ""),
                                          validation, RetrievalPool::Kind::kWholeLibrary);
  }
  return result;
}

}  // namespace caoa
