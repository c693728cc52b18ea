#include "caoa/align/torch_ops.h"

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <sstream>

#include "caoa/dataset/storage.h"
#include "caoa/nn/runtime.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"
#include "caoa/util/logging.h"
#include "caoa/util/random.h"

namespace caoa {

void CheckTensor(const torch::Tensor& tensor, const std::vector<int64_t>& shape,
                 const std::string& name) {
  CAOA_CHECK(tensor.defined()) << name << ": undefined tensor";
  CAOA_CHECK(tensor.scalar_type() == torch::kFloat32)
      << name << ": expected float32, got " << tensor.scalar_type();
  CAOA_CHECK(tensor.device().is_cpu()) << name << ": expected a CPU tensor";
  bool matches = tensor.dim() == static_cast<int64_t>(shape.size());
  for (size_t d = 0; matches && d < shape.size(); ++d) {
    matches = shape[d] < 0 || tensor.size(d) == shape[d];
  }
  if (!matches) {
    std::ostringstream expected;
    for (int64_t s : shape) expected << (s < 0 ? std::string("*") : std::to_string(s)) << " ";
    CAOA_CHECK(false) << name << ": shape " << tensor.sizes() << ", expected [ " << expected.str()
                      << "]";
  }
}

torch::Tensor PointsToTensor(const Points& points) {
  torch::Tensor out = torch::empty({static_cast<int64_t>(points.size()), 3});
  float* data = out.data_ptr<float>();
  for (size_t i = 0; i < points.size(); ++i) {
    for (int d = 0; d < 3; ++d) data[3 * i + d] = points[i][d];
  }
  return out;
}

torch::Tensor StackPoints(const std::vector<Points>& sets) {
  CAOA_CHECK(!sets.empty()) << "no point sets";
  const size_t n = sets.front().size();
  torch::Tensor out = torch::empty({static_cast<int64_t>(sets.size()), static_cast<int64_t>(n), 3});
  float* data = out.data_ptr<float>();
  for (size_t b = 0; b < sets.size(); ++b) {
    CAOA_CHECK_EQ(sets[b].size(), n);
    for (size_t i = 0; i < n; ++i) {
      for (int d = 0; d < 3; ++d) data[(b * n + i) * 3 + d] = sets[b][i][d];
    }
  }
  return out;
}

torch::Tensor ChamferLoss(const torch::Tensor& a, const torch::Tensor& b) {
  CheckTensor(a, {-1, -1, 3}, "ChamferLoss a");
  CheckTensor(b, {a.size(0), -1, 3}, "ChamferLoss b");
  CAOA_CHECK(a.size(1) > 0 && b.size(1) > 0) << "Chamfer loss of an empty set";
  // |a|^2 + |b|^2 - 2 a.b, clamped at 0 against rounding.
  const torch::Tensor squared = (a.pow(2).sum(-1).unsqueeze(2) + b.pow(2).sum(-1).unsqueeze(1) -
                                 2.0 * torch::bmm(a, b.transpose(1, 2)))
                                    .clamp_min(0.0);
  return std::get<0>(squared.min(2)).mean(1) + std::get<0>(squared.min(1)).mean(1);
}

namespace {

// Sign-corrected SVD: M = U diag(s) V^T with U V^T a proper rotation (det +1).
struct SignedSvd {
  torch::Tensor u, s, v;
};

SignedSvd ComputeSignedSvd(const torch::Tensor& matrices) {
  auto [u, s, vh] = torch::linalg_svd(matrices, /*full_matrices=*/false);
  torch::Tensor v = vh.transpose(1, 2);
  const torch::Tensor sign = torch::sign(torch::linalg_det(torch::bmm(u, vh)));
  // Flip the last column of U and the last singular value where U V^T is a reflection.
  torch::Tensor flip = torch::ones_like(s);
  flip.select(1, 2).copy_(torch::where(sign < 0, -torch::ones_like(sign), torch::ones_like(sign)));
  u = u * flip.unsqueeze(1);
  s = s * flip;
  return {u, s, v};
}

class So3Projection : public torch::autograd::Function<So3Projection> {
 public:
  static torch::Tensor forward(torch::autograd::AutogradContext* context,
                               const torch::Tensor& matrices) {
    const SignedSvd svd = ComputeSignedSvd(matrices);
    context->save_for_backward({svd.u, svd.s, svd.v});
    return torch::bmm(svd.u, svd.v.transpose(1, 2));
  }

  static torch::autograd::tensor_list backward(torch::autograd::AutogradContext* context,
                                               torch::autograd::tensor_list grad_outputs) {
    const auto saved = context->get_saved_variables();
    const torch::Tensor& u = saved[0];
    const torch::Tensor& s = saved[1];
    const torch::Tensor& v = saved[2];
    const torch::Tensor x = torch::bmm(torch::bmm(u.transpose(1, 2), grad_outputs[0]), v);
    torch::Tensor denominator = s.unsqueeze(2) + s.unsqueeze(1);
    // Guard against a (near) singular input, where s_i + s_j -> 0.
    denominator = torch::where(denominator.abs() < 1e-6, torch::full_like(denominator, 1e-6),
                               denominator);
    const torch::Tensor y = (x - x.transpose(1, 2)) / denominator;
    return {torch::bmm(torch::bmm(u, y), v.transpose(1, 2))};
  }
};

}  // namespace

torch::Tensor ProjectToSO3(const torch::Tensor& matrices) {
  CheckTensor(matrices, {-1, 3, 3}, "ProjectToSO3 input");
  return So3Projection::apply(matrices);
}

void SetLearningRate(torch::optim::Optimizer* optimizer, double learning_rate) {
  for (auto& group : optimizer->param_groups()) group.options().set_lr(learning_rate);
}

std::string ModuleFingerprint(torch::nn::Module& module) {
  uint64_t hash = 0x51ed270b27ull;
  const auto mix = [&](const std::string& name, const torch::Tensor& tensor) {
    hash = MixBits(hash ^ std::hash<std::string>()(name));
    const torch::Tensor values = tensor.detach().contiguous().to(torch::kFloat32);
    const auto* words = reinterpret_cast<const uint32_t*>(values.data_ptr<float>());
    for (int64_t i = 0; i < values.numel(); ++i) hash = MixBits(hash ^ words[i]);
  };
  for (const auto& item : module.named_parameters()) mix(item.key(), item.value());
  for (const auto& item : module.named_buffers()) mix(item.key(), item.value());
  char text[17];
  std::snprintf(text, sizeof(text), "%016llx", static_cast<unsigned long long>(hash));
  return text;
}

void SaveCheckpoint(const std::string& path, const std::string& network_kind,
                    const std::vector<double>& config, torch::nn::Module& module,
                    torch::optim::Optimizer* optimizer, int epoch) {
  torch::serialize::OutputArchive archive;
  const std::vector<uint8_t> kind_bytes(network_kind.begin(), network_kind.end());
  archive.write("kind", torch::tensor(std::vector<int64_t>(kind_bytes.begin(), kind_bytes.end())));
  archive.write("config", torch::tensor(config, torch::kFloat64));
  archive.write("epoch", torch::tensor(static_cast<int64_t>(epoch)));
  torch::serialize::OutputArchive model_archive;
  module.save(model_archive);
  archive.write("model", model_archive);
  if (optimizer != nullptr) {
    torch::serialize::OutputArchive optimizer_archive;
    optimizer->save(optimizer_archive);
    archive.write("optimizer", optimizer_archive);
  }
  std::ostringstream bytes;
  archive.save_to(bytes);
  WriteFileAtomic(path, bytes.str());
}

namespace {

torch::serialize::InputArchive OpenCheckpoint(const std::string& path) {
  CAOA_CHECK_INPUT(FileExists(path), path, "checkpoint not found");
  torch::serialize::InputArchive archive;
  try {
    archive.load_from(path);
  } catch (const c10::Error& error) {
    throw InputError(path, std::string("unreadable checkpoint: ") + error.what_without_backtrace());
  }
  return archive;
}

}  // namespace

std::vector<double> ReadCheckpointConfig(const std::string& path,
                                         const std::string& network_kind) {
  torch::serialize::InputArchive archive = OpenCheckpoint(path);
  torch::Tensor kind, config;
  try {
    archive.read("kind", kind);
    archive.read("config", config);
  } catch (const c10::Error& error) {
    throw InputError(path, std::string("not a caoa checkpoint: ") + error.what_without_backtrace());
  }
  std::string stored_kind;
  for (int64_t i = 0; i < kind.numel(); ++i) stored_kind += static_cast<char>(kind[i].item<int64_t>());
  CAOA_CHECK_INPUT(stored_kind == network_kind, path,
                   "checkpoint of a " << stored_kind << " network, expected " << network_kind);
  config = config.contiguous();
  return std::vector<double>(config.data_ptr<double>(), config.data_ptr<double>() + config.numel());
}

int LoadCheckpoint(const std::string& path, torch::nn::Module& module,
                   torch::optim::Optimizer* optimizer) {
  torch::serialize::InputArchive archive = OpenCheckpoint(path);
  torch::Tensor epoch;
  try {
    archive.read("epoch", epoch);
    torch::serialize::InputArchive model_archive;
    archive.read("model", model_archive);
    module.load(model_archive);
    if (optimizer != nullptr) {
      torch::serialize::InputArchive optimizer_archive;
      archive.read("optimizer", optimizer_archive);
      optimizer->load(optimizer_archive);
    }
  } catch (const c10::Error& error) {
    throw InputError(path, std::string("checkpoint does not match the network: ") +
                               error.what_without_backtrace());
  }
  return static_cast<int>(epoch.item<int64_t>());
}

std::vector<EpochRecord> RunTrainingLoop(const TrainLoopOptions& options,
                                         const std::string& name, const std::string& network_kind,
                                         const std::vector<double>& config,
                                         torch::nn::Module& module,
                                         torch::optim::Optimizer& optimizer,
                                         const TrainingHooks& hooks) {
  options.Check();
  ConfigureTorchThreads(options.num_threads);
  const bool write_files = !options.output_dir.empty();
  if (write_files) EnsureWritableFolder(options.output_dir);
  const std::string checkpoint =
      write_files ? JoinPaths(options.output_dir, name + ".ckpt") : std::string();
  TrainingLog log(write_files ? JoinPaths(options.output_dir, name + "_log.csv") : "",
                  write_files ? JoinPaths(options.output_dir, name + "_curve.png") : "",
                  name + " learning curve");
  int first_epoch = 0;
  if (write_files && !options.resume && FileExists(checkpoint)) {
    // Starting over: the old checkpoint must go before the new log is written, or a run killed in
    // its first epoch would leave the old run's checkpoint to be resumed with the new run's log.
    CAOA_CHECK_INPUT(std::remove(checkpoint.c_str()) == 0, checkpoint,
                     "cannot remove the old checkpoint: " << std::strerror(errno));
  }
  if (write_files && options.resume && FileExists(checkpoint)) {
    CAOA_CHECK_INPUT(ReadCheckpointConfig(checkpoint, network_kind) == config, checkpoint,
                     "checkpoint of a " << network_kind << " network with other options; use "
                     "another output folder or --no-resume");
    first_epoch = LoadCheckpoint(checkpoint, module, &optimizer);
    log.LoadExisting(first_epoch);
    LOG(INFO) << name << ": resumed from " << checkpoint << " after epoch " << first_epoch;
  }
  for (int epoch = first_epoch; epoch < options.epochs; ++epoch) {
    const auto start = std::chrono::steady_clock::now();
    EpochRecord record;
    record.epoch = epoch + 1;
    record.learning_rate = CosineLearningRate(options.learning_rate, options.min_learning_rate,
                                              epoch, options.epochs);
    SetLearningRate(&optimizer, record.learning_rate);
    module.train();
    {
      Progress progress(StrCat(name, " epoch ", epoch + 1, "/", options.epochs),
                        hooks.steps_per_epoch, options.log_interval_s);
      record.train_loss = hooks.train_epoch(epoch, &progress);
      progress.Finish(StrCat("loss ", record.train_loss, " lr ", record.learning_rate));
    }
    record.validation_loss = std::numeric_limits<double>::quiet_NaN();
    if (hooks.validate) {
      module.eval();
      torch::NoGradGuard no_grad;
      hooks.validate(&record);
    }
    record.seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    log.Append(record);
    if (write_files) SaveCheckpoint(checkpoint, network_kind, config, module, &optimizer, epoch + 1);
  }
  module.eval();
  return log.records();
}

}  // namespace caoa
