#include "caoa/nn/tensor_util.h"

#include <cstdio>
#include <sstream>

#include "caoa/util/check.h"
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

void SetLearningRate(torch::optim::Optimizer* optimizer, double learning_rate) {
  for (auto& group : optimizer->param_groups()) group.options().set_lr(learning_rate);
}

std::string TensorsFingerprint(const std::vector<std::pair<std::string, torch::Tensor>>& parameters,
                               const std::vector<std::pair<std::string, torch::Tensor>>& buffers) {
  uint64_t hash = 0x51ed270b27ull;
  const auto mix = [&](const std::string& name, const torch::Tensor& tensor) {
    hash = MixBits(hash ^ std::hash<std::string>()(name));
    const torch::Tensor values = tensor.detach().contiguous().to(torch::kFloat32);
    const auto* words = reinterpret_cast<const uint32_t*>(values.data_ptr<float>());
    for (int64_t i = 0; i < values.numel(); ++i) hash = MixBits(hash ^ words[i]);
  };
  for (const auto& [name, tensor] : parameters) mix(name, tensor);
  for (const auto& [name, tensor] : buffers) mix(name, tensor);
  char text[17];
  std::snprintf(text, sizeof(text), "%016llx", static_cast<unsigned long long>(hash));
  return text;
}

std::string ModuleFingerprint(const torch::nn::Module& module) {
  std::vector<std::pair<std::string, torch::Tensor>> parameters, buffers;
  for (const auto& item : module.named_parameters())
    parameters.emplace_back(item.key(), item.value());
  for (const auto& item : module.named_buffers()) buffers.emplace_back(item.key(), item.value());
  return TensorsFingerprint(parameters, buffers);
}

}  // namespace caoa
