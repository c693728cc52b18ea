#include <torch/torch.h>

#include <algorithm>
#include <cmath>

#include "caoa/align/point_prep.h"
#include "caoa/align/sem.h"
#include "caoa/align/torch_ops.h"
#include "caoa/nn/checkpoint.h"
#include "caoa/nn/sparse/point_transformer_v3.h"
#include "caoa/nn/train_loop.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"
#include "caoa/util/random.h"

namespace caoa {

namespace {

constexpr char kSemKind[] = "sem";

// The options stored in weights and checkpoints (nn/checkpoint.h).
NetworkOptionValues SemOptionValues(const SemOptions& o) {
  NetworkOptionValues values;
  values.ints = {{"task", static_cast<int64_t>(o.task)},
                 {"num_points", o.num_points},
                 {"num_patches", o.num_patches},
                 {"patch_size", o.patch_size},
                 {"embedding_dim", o.embedding_dim},
                 {"num_layers", o.num_layers},
                 {"num_heads", o.num_heads},
                 {"feedforward_dim", o.feedforward_dim}};
  // The stand-in's files keep exactly their former options (so that its checkpoints resume and
  // its weights load unchanged); a missing "architecture" reads as the stand-in.
  if (o.architecture == SemArchitecture::kPtv3) {
    const sparse::PointTransformerV3Options& p = o.ptv3;
    values.strings = {{"architecture", SemArchitectureName(o.architecture)},
                      {"ptv3_channels", sparse::JoinInts(p.channels)},
                      {"ptv3_depths", sparse::JoinInts(p.depths)},
                      {"ptv3_num_heads", sparse::JoinInts(p.num_heads)},
                      {"ptv3_patch_sizes", sparse::JoinInts(p.patch_sizes)},
                      {"ptv3_orders", sparse::JoinOrders(p.orders)},
                      {"ptv3_pool_reduce", p.pool_reduce}};
    values.ints["ptv3_stem_kernel"] = p.stem_kernel;
    values.ints["ptv3_cpe_kernel"] = p.cpe_kernel;
    values.ints["ptv3_shuffle_orders"] = p.shuffle_orders ? 1 : 0;
    values.doubles = {{"ptv3_grid_size", p.grid_size},
                      {"ptv3_mlp_ratio", p.mlp_ratio},
                      {"ptv3_drop_path", p.drop_path}};
  }
  return values;
}

SemOptions SemOptionsFromValues(const NetworkOptionValues& v, const std::string& path) {
  SemOptions o;
  o.task = static_cast<SemTask>(v.Int("task", path));
  o.num_points = static_cast<int>(v.Int("num_points", path));
  o.num_patches = static_cast<int>(v.Int("num_patches", path));
  o.patch_size = static_cast<int>(v.Int("patch_size", path));
  o.embedding_dim = static_cast<int>(v.Int("embedding_dim", path));
  o.num_layers = static_cast<int>(v.Int("num_layers", path));
  o.num_heads = static_cast<int>(v.Int("num_heads", path));
  o.feedforward_dim = static_cast<int>(v.Int("feedforward_dim", path));
  if (v.strings.count("architecture") > 0) {
    try {
      o.architecture = SemArchitectureFromName(v.String("architecture", path));
    } catch (const Error& e) {
      throw InputError(path, e.what());
    }
  }
  if (o.architecture == SemArchitecture::kPtv3) {
    sparse::PointTransformerV3Options& p = o.ptv3;
    try {
      p.channels = sparse::ParseInts(v.String("ptv3_channels", path));
      p.depths = sparse::ParseInts(v.String("ptv3_depths", path));
      p.num_heads = sparse::ParseInts(v.String("ptv3_num_heads", path));
      p.patch_sizes = sparse::ParseInts(v.String("ptv3_patch_sizes", path));
      p.orders = sparse::ParseOrders(v.String("ptv3_orders", path));
      p.pool_reduce = v.String("ptv3_pool_reduce", path);
      p.stem_kernel = static_cast<int>(v.Int("ptv3_stem_kernel", path));
      p.cpe_kernel = static_cast<int>(v.Int("ptv3_cpe_kernel", path));
      p.shuffle_orders = v.Int("ptv3_shuffle_orders", path) != 0;
      p.grid_size = v.Double("ptv3_grid_size", path);
      p.mlp_ratio = v.Double("ptv3_mlp_ratio", path);
      p.drop_path = v.Double("ptv3_drop_path", path);
      o.Check();
    } catch (const InputError&) {
      throw;
    } catch (const Error& e) {
      throw InputError(path, std::string("SEM PTv3 options: ") + e.what());
    }
    return o;
  }
  o.Check();
  return o;
}

torch::nn::Sequential Mlp(int in, int hidden, int out) {
  return torch::nn::Sequential(torch::nn::Linear(in, hidden), torch::nn::GELU(),
                               torch::nn::Linear(hidden, out));
}

}  // namespace

struct SemNetImpl : torch::nn::Module {
  explicit SemNetImpl(const SemOptions& options) : options(options) {
    const int width = options.embedding_dim;
    if (options.architecture == SemArchitecture::kPtv3) {
      sparse::PointTransformerV3Options encoder_options = options.ptv3;
      encoder_options.in_channels = 3;
      backbone = register_module("backbone", sparse::PointTransformerV3(encoder_options));
      projection = register_module("projection",
                                   torch::nn::Linear(2 * encoder_options.channels.back(), width));
      norm = register_module("norm", torch::nn::LayerNorm(torch::nn::LayerNormOptions({width})));
      head = register_module("head", Mlp(width, 64, options.NumClasses()));
      return;
    }
    patch_mlp = register_module("patch_mlp", Mlp(3, 64, width));
    position_mlp = register_module("position_mlp", Mlp(3, 64, width));
    auto layer = torch::nn::TransformerEncoderLayer(
        torch::nn::TransformerEncoderLayerOptions(width, options.num_heads)
            .dim_feedforward(options.feedforward_dim)
            .dropout(0.0));
    encoder = register_module("encoder",
                              torch::nn::TransformerEncoder(
                                  torch::nn::TransformerEncoderOptions(layer, options.num_layers)));
    projection = register_module("projection", torch::nn::Linear(2 * width, width));
    norm = register_module("norm", torch::nn::LayerNorm(torch::nn::LayerNormOptions({width})));
    head = register_module("head", Mlp(width, 64, options.NumClasses()));
  }

  // centers [B, G, 3], local [B, G, K, 3] -> embedding [B, E].
  torch::Tensor Embed(const torch::Tensor& centers, const torch::Tensor& local) {
    const torch::Tensor patch = std::get<0>(patch_mlp->forward(local).max(2));  // [B, G, E]
    const torch::Tensor tokens = patch + position_mlp->forward(centers);
    // LibTorch 1.13's transformer takes [sequence, batch, feature].
    const torch::Tensor mixed = encoder->forward(tokens.transpose(0, 1)).transpose(0, 1);
    const torch::Tensor pooled = torch::cat({std::get<0>(mixed.max(1)), mixed.mean(1)}, /*dim=*/1);
    return norm->forward(projection->forward(pooled));
  }

  // PTv3: points [P, 3] of every input (normalised frame), batch [P] -> embedding [B, E].
  torch::Tensor EmbedPoints(const torch::Tensor& points, const torch::Tensor& batch,
                            uint64_t order_seed) {
    const sparse::SparseTensor x = backbone->forward(points, batch, 2.0 * points, order_seed);
    const torch::Tensor pooled =
        torch::cat({sparse::GlobalMaxPool(x), sparse::GlobalAvgPool(x)}, /*dim=*/1);
    return norm->forward(projection->forward(pooled));
  }

  torch::Tensor Logits(const torch::Tensor& embedding) { return head->forward(embedding); }

  SemOptions options;
  torch::nn::Sequential patch_mlp{nullptr}, position_mlp{nullptr}, head{nullptr};
  torch::nn::TransformerEncoder encoder{nullptr};
  torch::nn::Linear projection{nullptr};
  torch::nn::LayerNorm norm{nullptr};
  sparse::PointTransformerV3 backbone{nullptr};
};
TORCH_MODULE(SemNet);

struct SymmetryEncoder::Impl {
  explicit Impl(const SemOptions& options) : net(options) {}
  SemNet net;

  // Patch tensors of a batch of point sets (each resampled to num_points with `seeds[b]`).
  std::pair<torch::Tensor, torch::Tensor> Prepare(const std::vector<Points>& sets,
                                                  const std::vector<uint64_t>& seeds,
                                                  double jitter) const {
    const SemOptions& o = net->options;
    const int64_t b = static_cast<int64_t>(sets.size());
    torch::Tensor centers = torch::empty({b, o.num_patches, 3});
    torch::Tensor local = torch::empty({b, o.num_patches, o.patch_size, 3});
    const PatchOptions patches{o.num_patches, o.patch_size};
    for (int64_t i = 0; i < b; ++i) {
      CAOA_CHECK_GE(sets[i].size(), static_cast<size_t>(o.patch_size))
          << "SEM input with too few points";
      Points points = NormalizeToUnitBox(ResamplePoints(sets[i], o.num_points, seeds[i]));
      if (jitter > 0.0) {
        Rng rng(MixBits(seeds[i]));
        for (Vector3f& p : points) {
          p += Vector3f(rng.Normal(0, jitter), rng.Normal(0, jitter), rng.Normal(0, jitter));
        }
      }
      GroupPatches(points, patches, centers[i].data_ptr<float>(), local[i].data_ptr<float>());
    }
    // Neighbour offsets are a few hundredths of the unit box: divide by each input's mean patch
    // radius so that the patch MLP sees values of order one (relative patch sizes are kept), and
    // spread the centres over [-1, 1].
    const torch::Tensor radius = std::get<0>(local.norm(2, -1).max(-1)).mean(-1).clamp_min(1e-6);
    return {2.0 * centers, local / radius.view({b, 1, 1, 1})};
  }

  // The embeddings [B, E] of a batch of point sets, either architecture; `order_seed` picks
  // PTv3's shuffled serialisation orders (0 at inference: deterministic embeddings).
  torch::Tensor EmbedSets(const std::vector<Points>& sets, const std::vector<uint64_t>& seeds,
                          double jitter, uint64_t order_seed) {
    const SemOptions& o = net->options;
    if (o.architecture == SemArchitecture::kTransformer) {
      const auto [centers, local] = Prepare(sets, seeds, jitter);
      return net->Embed(centers, local);
    }
    const int64_t b = static_cast<int64_t>(sets.size());
    torch::Tensor points = torch::empty({b * o.num_points, 3});
    float* out = points.data_ptr<float>();
    for (int64_t i = 0; i < b; ++i) {
      CAOA_CHECK(!sets[i].empty()) << "SEM input without points";
      Points p = NormalizeToUnitBox(ResamplePoints(sets[i], o.num_points, seeds[i]));
      Rng rng(MixBits(seeds[i]));
      for (const Vector3f& v : p) {
        for (int d = 0; d < 3; ++d) {
          *out++ = v[d] + (jitter > 0.0 ? static_cast<float>(rng.Normal(0, jitter)) : 0.0f);
        }
      }
    }
    const torch::Tensor batch =
        torch::arange(b, torch::kInt64).repeat_interleave(static_cast<int64_t>(o.num_points));
    return net->EmbedPoints(points, batch, order_seed);
  }
};

void SemOptions::Check() const {
  CAOA_CHECK(num_points >= patch_size && patch_size >= 2) << "SEM points " << num_points;
  CAOA_CHECK(num_patches >= 1 && num_patches <= num_points) << "SEM patches " << num_patches;
  CAOA_CHECK(embedding_dim >= 8 && num_heads >= 1 && embedding_dim % num_heads == 0)
      << "SEM embedding " << embedding_dim << " with " << num_heads << " heads";
  CAOA_CHECK(num_layers >= 1 && feedforward_dim >= 1) << "SEM layers";
  if (architecture == SemArchitecture::kPtv3) ptv3.Check();
}

const char* SemArchitectureName(SemArchitecture architecture) {
  return architecture == SemArchitecture::kPtv3 ? "ptv3" : "transformer";
}

SemArchitecture SemArchitectureFromName(const std::string& name) {
  if (name == "ptv3") return SemArchitecture::kPtv3;
  CAOA_CHECK(name == "transformer")
      << "unknown SEM architecture '" << name << "' (transformer or ptv3)";
  return SemArchitecture::kTransformer;
}

SemOptions SemOptions::Ptv3Compact() {
  SemOptions o;
  o.architecture = SemArchitecture::kPtv3;
  o.ptv3 = sparse::PointTransformerV3Options::Compact();
  return o;
}

SemOptions SemOptions::Ptv3Paper() {
  SemOptions o;
  o.architecture = SemArchitecture::kPtv3;
  o.ptv3 = sparse::PointTransformerV3Options::Paper();
  return o;
}

int SemClassOf(Symmetry symmetry, SemTask task) {
  if (task == SemTask::kBinary) return symmetry == Symmetry::kNone ? 0 : 1;
  return static_cast<int>(symmetry);
}

SymmetryEncoder::SymmetryEncoder(const SemOptions& options, uint64_t seed) {
  options.Check();
  torch::manual_seed(seed);
  impl_ = std::make_shared<Impl>(options);
  impl_->net->eval();
}
SymmetryEncoder::~SymmetryEncoder() = default;
SymmetryEncoder::SymmetryEncoder(const SymmetryEncoder&) = default;
SymmetryEncoder& SymmetryEncoder::operator=(const SymmetryEncoder&) = default;

SymmetryEncoder SymmetryEncoder::Load(const std::string& path) {
  SymmetryEncoder encoder(SemOptionsFromValues(ReadCheckpointHeader(path, kSemKind).options, path));
  LoadCheckpoint(path, kSemKind, *encoder.impl_->net, nullptr);
  encoder.impl_->net->eval();
  return encoder;
}

void SymmetryEncoder::Save(const std::string& path) const {
  CheckpointHeader header;
  header.kind = kSemKind;
  header.options = SemOptionValues(options());
  SaveCheckpoint(path, header, *impl_->net, nullptr);
}

const SemOptions& SymmetryEncoder::options() const { return impl_->net->options; }

std::string SymmetryEncoder::Fingerprint() const { return ModuleFingerprint(*impl_->net); }

int64_t SymmetryEncoder::ParameterCount() const {
  int64_t count = 0;
  for (const torch::Tensor& p : impl_->net->parameters()) count += p.numel();
  return count;
}

double SymmetryEncoder::MultiplyAddsPerObject(const std::vector<Points>& cad_points) const {
  const SemOptions& o = options();
  const double e = o.embedding_dim;
  if (o.architecture == SemArchitecture::kTransformer) {
    const double g = o.num_patches, k = o.patch_size, f = o.feedforward_dim;
    const double mlps = g * k * (3 * 64 + 64 * e) + g * (3 * 64 + 64 * e);
    // Per layer: q, k, v and output projections, scores and weighted sums, feed-forward.
    const double layer = 4 * g * e * e + 2 * g * g * e + 2 * g * e * f;
    return mlps + o.num_layers * layer + 2 * e * e;
  }
  if (cad_points.empty()) return 0.0;
  torch::NoGradGuard no_grad;
  impl_->net->eval();
  impl_->EmbedSets(cad_points, std::vector<uint64_t>(cad_points.size(), 1), 0.0, 0);
  const double backbone = static_cast<double>(impl_->net->backbone->last_multiply_adds());
  return backbone / cad_points.size() + 2.0 * o.ptv3.channels.back() * e;
}

std::vector<std::vector<float>> SymmetryEncoder::EmbedBatch(
    const std::vector<Points>& cad_points) const {
  if (cad_points.empty()) return {};
  torch::NoGradGuard no_grad;
  impl_->net->eval();
  const std::vector<uint64_t> seeds(cad_points.size(), 1);  // Deterministic inference.
  const torch::Tensor embedding = impl_->EmbedSets(cad_points, seeds, 0.0, 0).contiguous();
  std::vector<std::vector<float>> out;
  const int64_t width = embedding.size(1);
  for (int64_t i = 0; i < embedding.size(0); ++i) {
    const float* row = embedding.data_ptr<float>() + i * width;
    out.emplace_back(row, row + width);
  }
  return out;
}

std::vector<float> SymmetryEncoder::Embed(const Points& cad_points) const {
  return EmbedBatch({cad_points}).front();
}

SymmetryPrediction SymmetryEncoder::Classify(const Points& cad_points) const {
  torch::NoGradGuard no_grad;
  impl_->net->eval();
  const torch::Tensor logits = impl_->net->Logits(impl_->EmbedSets({cad_points}, {1}, 0.0, 0))[0];
  SymmetryPrediction prediction;
  if (options().task == SemTask::kBinary) {
    const float p = torch::sigmoid(logits)[0].item<float>();
    prediction.probabilities = {p};
    prediction.label = p >= 0.5f ? 1 : 0;
  } else {
    const torch::Tensor p = torch::softmax(logits, 0).contiguous();
    prediction.probabilities.assign(p.data_ptr<float>(), p.data_ptr<float>() + p.numel());
    prediction.label = static_cast<int>(p.argmax().item<int64_t>());
  }
  return prediction;
}

std::vector<SemExample> MakeSemExamples(const std::vector<CadModel>& models, int num_points,
                                        uint64_t seed) {
  std::vector<SemExample> examples;
  for (const CadModel& model : models) {
    SemExample example;
    example.key = model.Key();
    example.symmetry = model.symmetry;
    example.cad_points = SampleMeshPoints(model.mesh, num_points, DeriveSeed(seed, model.Key()));
    examples.push_back(std::move(example));
  }
  return examples;
}

namespace {

ClassificationMetrics MetricsFromConfusion(const std::vector<std::vector<int>>& confusion,
                                           bool binary) {
  ClassificationMetrics m;
  const int classes = static_cast<int>(confusion.size());
  int correct = 0;
  for (int t = 0; t < classes; ++t) {
    for (int p = 0; p < classes; ++p) {
      m.count += confusion[t][p];
      if (t == p) correct += confusion[t][p];
    }
  }
  if (m.count == 0) return m;
  m.accuracy = static_cast<double>(correct) / m.count;
  const auto class_scores = [&](int c, double* precision, double* recall) {
    int predicted = 0, actual = 0;
    for (int k = 0; k < classes; ++k) {
      predicted += confusion[k][c];
      actual += confusion[c][k];
    }
    *precision = predicted > 0 ? static_cast<double>(confusion[c][c]) / predicted : 0.0;
    *recall = actual > 0 ? static_cast<double>(confusion[c][c]) / actual : 0.0;
  };
  const auto f1 = [](double p, double r) { return p + r > 0 ? 2 * p * r / (p + r) : 0.0; };
  if (binary) {
    class_scores(1, &m.precision, &m.recall);
    m.f1 = f1(m.precision, m.recall);
    return m;
  }
  for (int c = 0; c < classes; ++c) {
    double p = 0, r = 0;
    class_scores(c, &p, &r);
    m.precision += p / classes;
    m.recall += r / classes;
    m.f1 += f1(p, r) / classes;
  }
  return m;
}

torch::Tensor SemTargets(const std::vector<const SemExample*>& batch, SemTask task) {
  std::vector<int64_t> labels;
  for (const SemExample* e : batch) labels.push_back(SemClassOf(e->symmetry, task));
  torch::Tensor t = torch::tensor(labels, torch::kInt64);
  return task == SemTask::kBinary ? t.to(torch::kFloat32).unsqueeze(1) : t;
}

torch::Tensor SemLoss(const torch::Tensor& logits, const torch::Tensor& targets, SemTask task) {
  return task == SemTask::kBinary ? torch::binary_cross_entropy_with_logits(logits, targets)
                                  : torch::nn::functional::cross_entropy(logits, targets);
}

// Loss and confusion matrix of `examples` in evaluation mode.
double EvaluateInto(SymmetryEncoder::Impl& impl, const std::vector<SemExample>& examples,
                    int batch_size, std::vector<std::vector<int>>* confusion) {
  const SemTask task = impl.net->options.task;
  const int classes = task == SemTask::kBinary ? 2 : 4;
  confusion->assign(classes, std::vector<int>(classes, 0));
  if (examples.empty()) return std::numeric_limits<double>::quiet_NaN();
  torch::NoGradGuard no_grad;
  impl.net->eval();
  double loss_sum = 0.0;
  for (size_t start = 0; start < examples.size(); start += batch_size) {
    std::vector<const SemExample*> batch;
    std::vector<Points> sets;
    for (size_t i = start; i < std::min(examples.size(), start + batch_size); ++i) {
      batch.push_back(&examples[i]);
      sets.push_back(examples[i].cad_points);
    }
    const torch::Tensor logits =
        impl.net->Logits(impl.EmbedSets(sets, std::vector<uint64_t>(sets.size(), 1), 0.0, 0));
    const torch::Tensor targets = SemTargets(batch, task);
    loss_sum += SemLoss(logits, targets, task).item<double>() * batch.size();
    const torch::Tensor predicted =
        task == SemTask::kBinary ? (logits.squeeze(1) >= 0).to(torch::kInt64) : logits.argmax(1);
    for (size_t i = 0; i < batch.size(); ++i) {
      ++(*confusion)[SemClassOf(batch[i]->symmetry, task)][predicted[i].item<int64_t>()];
    }
  }
  return loss_sum / examples.size();
}

}  // namespace

ClassificationMetrics EvaluateSem(const SymmetryEncoder& encoder,
                                  const std::vector<SemExample>& examples) {
  std::vector<std::vector<int>> confusion;
  EvaluateInto(encoder.impl(), examples, 32, &confusion);
  return MetricsFromConfusion(confusion, encoder.options().task == SemTask::kBinary);
}

void SemTrainOptions::Check() const {
  model.Check();
  loop.Check();
}

SemTrainResult TrainSem(const std::vector<SemExample>& train,
                        const std::vector<SemExample>& validation, const SemTrainOptions& options) {
  options.Check();
  CAOA_CHECK(!train.empty()) << "SEM training without examples";
  SemTrainResult result{SymmetryEncoder(options.model, options.loop.seed), {}, {}};
  SymmetryEncoder::Impl& impl = result.encoder.impl();
  torch::optim::AdamW optimizer(impl.net->parameters(),
                                torch::optim::AdamWOptions(options.loop.learning_rate)
                                    .weight_decay(options.loop.weight_decay));
  const size_t batch_size = options.loop.batch_size;
  const SemTask task = options.model.task;
  TrainingHooks hooks;
  hooks.steps_per_epoch = (train.size() + batch_size - 1) / batch_size;
  hooks.train_epoch = [&](int epoch, DataParallel& parallel, Progress* progress) {
    std::vector<size_t> order(train.size());
    for (size_t i = 0; i < order.size(); ++i) order[i] = i;
    Rng rng(DeriveSeed(options.loop.seed, "sem_order", epoch));
    for (size_t i = order.size(); i > 1; --i)
      std::swap(order[i - 1], order[rng.UniformInt(0, i - 1)]);
    double loss_sum = 0.0;
    for (const BatchShard& shard : parallel.Batches(order.size(), batch_size)) {
      std::vector<const SemExample*> batch;
      std::vector<Points> sets;
      std::vector<uint64_t> seeds;
      for (size_t i = shard.local_begin; i < shard.local_end; ++i) {
        batch.push_back(&train[order[i]]);
        sets.push_back(train[order[i]].cad_points);
        seeds.push_back(options.augment ? DeriveSeed(options.loop.seed, "sem_aug",
                                                     epoch * 1000003ull + order[i])
                                        : 1);
      }
      optimizer.zero_grad();
      if (!batch.empty()) {
        // PTv3's serialisation orders are shuffled afresh every step (seeded).
        const uint64_t order_seed =
            DeriveSeed(options.loop.seed, "sem_orders", epoch * 1000003ull + shard.local_begin);
        const torch::Tensor embedding =
            impl.EmbedSets(sets, seeds, options.augment ? 0.002 : 0.0, order_seed);
        const torch::Tensor loss =
            SemLoss(impl.net->Logits(embedding), SemTargets(batch, task), task);
        loss.backward();
        loss_sum += loss.item<double>() * batch.size();
        progress->Advance(1, StrCat("loss ", loss.item<double>()));
      } else {
        progress->Advance(1);
      }
      parallel.AverageGradients(*impl.net, batch.size(), shard.global_size());
      optimizer.step();
    }
    return parallel.Sum({loss_sum})[0] / train.size();
  };
  if (!validation.empty()) {
    hooks.validate = [&](EpochRecord* record) {
      std::vector<std::vector<int>> confusion;
      record->validation_loss = EvaluateInto(impl, validation, 32, &confusion);
      const ClassificationMetrics m = MetricsFromConfusion(confusion, task == SemTask::kBinary);
      record->metrics = {{"accuracy", m.accuracy}, {"f1", m.f1}};
    };
  }
  const TrainingRun run =
      NamedTrainingRun(options.loop.output_dir, "sem", kSemKind, SemOptionValues(options.model));
  result.history = RunTrainingLoop(options.loop, run, *impl.net, optimizer, hooks).history;
  impl.net->eval();
  // Rank 0 alone evaluates (the other ranks' result has only the weights).
  if (options.loop.distributed.is_main()) {
    result.validation = EvaluateSem(result.encoder, validation);
  }
  return result;
}

EmbeddingCache BuildSemEmbeddingCache(const SymmetryEncoder& encoder,
                                      const std::vector<CadModel>& models, const std::string& path,
                                      uint64_t seed) {
  const std::string tag = "sem:" + encoder.Fingerprint();
  EmbeddingCache cache = EmbeddingCache::LoadIfMatching(path, encoder.options().embedding_dim, tag);
  std::vector<CadModel> missing;
  for (const CadModel& model : models) {
    if (!cache.Contains(model.Key())) missing.push_back(model);
  }
  constexpr size_t kBatch = 32;
  for (size_t start = 0; start < missing.size(); start += kBatch) {
    const std::vector<CadModel> chunk(missing.begin() + start,
                                      missing.begin() + std::min(missing.size(), start + kBatch));
    const std::vector<SemExample> examples =
        MakeSemExamples(chunk, encoder.options().num_points, seed);
    std::vector<Points> sets;
    for (const SemExample& e : examples) sets.push_back(e.cad_points);
    const auto embeddings = encoder.EmbedBatch(sets);
    for (size_t i = 0; i < examples.size(); ++i) cache.Put(examples[i].key, embeddings[i]);
  }
  if (!path.empty() && !missing.empty()) cache.Save(path);
  return cache;
}

}  // namespace caoa
