// Small LibTorch helpers shared by every network (internal: included only by .cc files and
// tests, since torch/torch.h is slow to compile): argument checks, point sets as tensors, the
// optimizer's learning rate and a digest of a module's weights.
#pragma once

#include <torch/torch.h>

#include <cstdint>
#include <string>
#include <vector>

#include "caoa/geometry/types.h"

namespace caoa {

// Throws caoa::Error unless `tensor` is a defined float32 CPU tensor of the given shape (-1 = any
// size in that dimension).
void CheckTensor(const torch::Tensor& tensor, const std::vector<int64_t>& shape,
                 const std::string& name);

// [N, 3] float32 copy of the points.
torch::Tensor PointsToTensor(const Points& points);
// [B, N, 3] from B sets of N points each.
torch::Tensor StackPoints(const std::vector<Points>& sets);

// Sets the learning rate of every parameter group.
void SetLearningRate(torch::optim::Optimizer* optimizer, double learning_rate);

// A hex digest of the module's parameters, then its buffers (names and float32 values, in
// registration order). It names the weights in embedding caches and `caoa weights-info` prints
// it, so it must not change.
std::string ModuleFingerprint(const torch::nn::Module& module);
// The same digest of named parameters and buffers given as lists (e.g. read from a file without
// building the network).
std::string TensorsFingerprint(const std::vector<std::pair<std::string, torch::Tensor>>& parameters,
                               const std::vector<std::pair<std::string, torch::Tensor>>& buffers);

}  // namespace caoa
