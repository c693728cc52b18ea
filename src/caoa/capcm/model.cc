#include "caoa/capcm/model.h"

#include <algorithm>

#include "caoa/capcm/model_internal.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"
#include "caoa/util/parallel.h"
#include "caoa/util/random.h"

namespace caoa {
namespace {

// Resampling seed of inference inputs: fixed, so Complete() is a function of its inputs.
constexpr uint64_t kInputResampleSeed = 0x43415043;  // "CAPC"

// Writes `count` rows (x, y, z, flag) drawn from `points`: a random subset when there are
// enough, else every point once plus random repeats.
void ResampleRows(const Points& points, const Vector3f& center, int count, float flag, Rng* rng,
                  float* rows) {
  const int n = static_cast<int>(points.size());
  std::vector<int> order(n);
  for (int i = 0; i < n; ++i) order[i] = i;
  for (int r = 0; r < count; ++r) {
    int index;
    if (r < n) {
      // Partial Fisher-Yates: the first `count` entries become a random subset.
      const int pick = rng->UniformInt(r, n - 1);
      std::swap(order[r], order[pick]);
      index = order[r];
    } else {
      index = rng->UniformInt(0, n - 1);
    }
    const Vector3f p = points[index] - center;
    rows[4 * r] = p.x();
    rows[4 * r + 1] = p.y();
    rows[4 * r + 2] = p.z();
    rows[4 * r + 3] = flag;
  }
}

void CheckFinite(const Points& points, const char* name) {
  for (const Vector3f& p : points) {
    CAOA_CHECK(p.allFinite()) << "CAPCM " << name << " points must be finite";
  }
}

const char* const kOptionNames[] = {"decoder",           "object_points",      "context_points",
                                    "point_feature_dim", "num_centers",        "neighbors",
                                    "local_feature_dim", "center_feature_dim", "global_feature_dim",
                                    "regressed_seeds",   "upsample_factor",    "decoder_hidden"};

std::vector<int*> OptionFields(CapcmNetworkOptions* o, int* decoder) {
  return {decoder,
          &o->object_points,
          &o->context_points,
          &o->point_feature_dim,
          &o->num_centers,
          &o->neighbors,
          &o->local_feature_dim,
          &o->center_feature_dim,
          &o->global_feature_dim,
          &o->regressed_seeds,
          &o->upsample_factor,
          &o->decoder_hidden};
}

// ODGNet's options, stored by name only for ODGNet networks (files of the stand-in, written
// before ODGNet existed, have none and read as the stand-in).
const char* const kOdgnetOptionNames[] = {
    "odgnet_num_seeds",          "odgnet_seed_feature_dim",
    "odgnet_global_feature_dim", "odgnet_decoder_dim",
    "odgnet_num_dictionaries",   "odgnet_encoder_neighbors",
    "odgnet_attention_dim",      "odgnet_attention_hidden_multiplier",
    "odgnet_up_neighbors",       "odgnet_up_query_dim"};
constexpr char kOdgnetUpFactors[] = "odgnet_up_factors";
constexpr char kArchitecture[] = "architecture";

std::vector<int*> OdgnetFields(OdgnetOptions* o) {
  return {&o->num_seeds,          &o->seed_feature_dim,
          &o->global_feature_dim, &o->decoder_dim,
          &o->num_dictionaries,   &o->encoder_neighbors,
          &o->attention_dim,      &o->attention_hidden_multiplier,
          &o->up_neighbors,       &o->up_query_dim};
}

}  // namespace

NetworkOptionValues CapcmOptionValues(const CapcmNetworkOptions& options) {
  CapcmNetworkOptions copy = options;
  int decoder = static_cast<int>(options.decoder);
  const std::vector<int*> fields = OptionFields(&copy, &decoder);
  NetworkOptionValues values;
  for (size_t i = 0; i < fields.size(); ++i) values.ints[kOptionNames[i]] = *fields[i];
  if (options.architecture == CapcmArchitecture::kOdgnet) {
    values.strings[kArchitecture] = CapcmArchitectureName(options.architecture);
    const std::vector<int*> odgnet = OdgnetFields(&copy.odgnet);
    for (size_t i = 0; i < odgnet.size(); ++i) values.ints[kOdgnetOptionNames[i]] = *odgnet[i];
    values.strings[kOdgnetUpFactors] = FormatUpFactors(options.odgnet.up_factors);
  }
  return values;
}

CapcmNetworkOptions CapcmOptionsFromValues(const NetworkOptionValues& values,
                                           const std::string& path) {
  CapcmNetworkOptions options;
  int decoder = 0;
  const std::vector<int*> fields = OptionFields(&options, &decoder);
  for (size_t i = 0; i < fields.size(); ++i) {
    *fields[i] = static_cast<int>(values.Int(kOptionNames[i], path));
  }
  CAOA_CHECK_INPUT(decoder == 0 || decoder == 1, path, "unknown decoder " << decoder);
  options.decoder = static_cast<CapcmDecoder>(decoder);
  if (values.strings.count(kArchitecture) > 0) {
    try {
      options.architecture = ParseCapcmArchitecture(values.String(kArchitecture, path));
    } catch (const InputError&) {
      CAOA_CHECK_INPUT(false, path,
                       "unknown CAPCM architecture '" << values.String(kArchitecture, path) << "'");
    }
  }
  if (options.architecture == CapcmArchitecture::kOdgnet) {
    const std::vector<int*> odgnet = OdgnetFields(&options.odgnet);
    for (size_t i = 0; i < odgnet.size(); ++i) {
      *odgnet[i] = static_cast<int>(values.Int(kOdgnetOptionNames[i], path));
    }
    options.odgnet.up_factors = ParseUpFactors(values.String(kOdgnetUpFactors, path));
  }
  options.Check();
  return options;
}

bool SameNetworkOptions(const CapcmNetworkOptions& a, const CapcmNetworkOptions& b) {
  CapcmNetworkOptions copy_a = a, copy_b = b;
  int decoder_a = static_cast<int>(a.decoder), decoder_b = static_cast<int>(b.decoder);
  const std::vector<int*> fields_a = OptionFields(&copy_a, &decoder_a);
  const std::vector<int*> fields_b = OptionFields(&copy_b, &decoder_b);
  for (size_t i = 0; i < fields_a.size(); ++i) {
    if (*fields_a[i] != *fields_b[i]) return false;
  }
  return CapcmOptionValues(a) == CapcmOptionValues(b);
}

torch::Tensor MakeInputTensor(const CapcmNetworkOptions& options,
                              const std::vector<CompletionInput>& inputs,
                              std::vector<Vector3f>* centers) {
  CAOA_CHECK(!inputs.empty()) << "CAPCM: no inputs to complete";
  const int rows = options.input_points();
  torch::Tensor tensor = torch::empty({static_cast<int64_t>(inputs.size()), rows, 4});
  float* data = tensor.data_ptr<float>();
  centers->clear();
  for (size_t i = 0; i < inputs.size(); ++i) {
    const CompletionInput& input = inputs[i];
    CAOA_CHECK(!input.object.empty()) << "CAPCM: object " << i << " has no points";
    CheckFinite(input.object, "object");
    CheckFinite(input.context, "context");
    const Vector3f center = Aabb::FromPoints(input.object).Center();
    centers->push_back(center);
    Rng rng(kInputResampleSeed);
    float* sample_rows = data + i * rows * 4;
    ResampleRows(input.object, center, options.object_points, 1.0f, &rng, sample_rows);
    if (options.context_points == 0) continue;
    float* context_rows = sample_rows + options.object_points * 4;
    // Without context the rows are filled with object points, as the batch loader does.
    if (input.context.empty()) {
      ResampleRows(input.object, center, options.context_points, 1.0f, &rng, context_rows);
    } else {
      ResampleRows(input.context, center, options.context_points, -1.0f, &rng, context_rows);
    }
  }
  return tensor;
}

CapcmModel::CapcmModel(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
CapcmModel::CapcmModel(CapcmModel&&) noexcept = default;
CapcmModel& CapcmModel::operator=(CapcmModel&&) noexcept = default;
CapcmModel::~CapcmModel() = default;

CapcmModel CapcmModel::Create(const CapcmNetworkOptions& options, uint64_t seed) {
  options.Check();
  torch::manual_seed(seed);
  return CapcmModel(std::make_unique<Impl>(options));
}

CapcmModel CapcmModel::Load(const std::string& path) {
  CAOA_CHECK_INPUT(FileExists(path), path, "CAPCM weights file not found");
  auto impl = std::make_unique<Impl>(
      CapcmOptionsFromValues(ReadCheckpointHeader(path, kCapcmKind).options, path));
  LoadCheckpoint(path, kCapcmKind, *impl->net, nullptr);
  impl->net->eval();
  return CapcmModel(std::move(impl));
}

void CapcmModel::Save(const std::string& path) const {
  CheckpointHeader header;
  header.kind = kCapcmKind;
  header.options = CapcmOptionValues(options());
  SaveCheckpoint(path, header, *impl_->net, nullptr);
}

const CapcmNetworkOptions& CapcmModel::options() const { return impl_->net->options(); }

int64_t CapcmModel::NumParameters() const {
  int64_t count = 0;
  for (const torch::Tensor& parameter : impl_->net->parameters()) count += parameter.numel();
  return count;
}

Points CapcmModel::Complete(const Points& object, const Points& context) const {
  return CompleteBatch({CompletionInput{object, context}}).front();
}

namespace {

// One network call on at most a few objects; the network must be in evaluation mode.
std::vector<Points> CompleteChunk(CapcmNet net, const CapcmNetworkOptions& options,
                                  const std::vector<CompletionInput>& inputs) {
  std::vector<Vector3f> centers;
  const torch::Tensor tensor = MakeInputTensor(options, inputs, &centers);
  // InferenceMode, stricter than NoGradGuard: no version counters or autograd metadata on the
  // intermediate tensors (the outputs are copied into Points before the guard ends).
  c10::InferenceMode inference;
  const torch::Tensor completed = net->forward(tensor).FineInInputFrame().contiguous();
  const int64_t count = completed.size(1);
  const float* data = completed.data_ptr<float>();
  std::vector<Points> result(inputs.size());
  for (size_t i = 0; i < inputs.size(); ++i) {
    result[i].resize(count);
    for (int64_t j = 0; j < count; ++j) {
      const float* p = data + (i * count + j) * 3;
      result[i][j] = Vector3f(p[0], p[1], p[2]) + centers[i];
    }
  }
  return result;
}

}  // namespace

std::vector<Points> CapcmModel::CompleteBatch(const std::vector<CompletionInput>& inputs) const {
  if (inputs.empty()) return {};
  // Network calls of at most kMaxInferenceBatch objects: larger batches are no faster per object
  // with one thread (8.7 ms at 8, 8.2 ms at 32 on the 2-core reference machine) and need about
  // 100 MB more memory at 32; with more threads, chunks run side by side instead.
  constexpr size_t kMaxInferenceBatch = 8;
  const size_t threads = static_cast<size_t>(std::max(1, torch::get_num_threads()));
  // Equal chunks, as many as a multiple of the threads, so parallel chunks end together (24
  // objects on 2 threads: 4 x 6, not 3 x 8 with one thread idle for the third chunk).
  size_t num_chunks = (inputs.size() + kMaxInferenceBatch - 1) / kMaxInferenceBatch;
  if (num_chunks > 1)
    num_chunks = std::min(inputs.size(), (num_chunks + threads - 1) / threads * threads);
  std::vector<std::vector<CompletionInput>> chunks;
  for (size_t c = 0; c < num_chunks; ++c) {
    const size_t begin = inputs.size() * c / num_chunks, end = inputs.size() * (c + 1) / num_chunks;
    chunks.emplace_back(inputs.begin() + begin, inputs.begin() + end);
  }
  CapcmNet net = impl_->net;
  const bool was_training = net->is_training();
  net->eval();
  // Chunks in parallel, one LibTorch thread each (LibTorch runs an operator on the calling thread
  // inside an OpenMP region): on the 2-core reference machine 24 objects take 4 ms each this way,
  // against 6.1 ms in chunks of 8 one after the other on two intra-operator threads.
  std::vector<std::vector<Points>> completed(chunks.size());
  try {
    ParallelFor(static_cast<int>(chunks.size()), static_cast<int>(std::min(chunks.size(), threads)),
                [&](int c) { completed[c] = CompleteChunk(net, options(), chunks[c]); });
  } catch (...) {
    if (was_training) net->train();
    throw;
  }
  if (was_training) net->train();
  std::vector<Points> result;
  result.reserve(inputs.size());
  for (std::vector<Points>& chunk : completed) {
    for (Points& points : chunk) result.push_back(std::move(points));
  }
  return result;
}

}  // namespace caoa
