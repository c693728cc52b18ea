// CapcmModel's implementation, shared with the trainer. Pulls in torch/torch.h.
#pragma once

#include <torch/torch.h>

#include <string>
#include <vector>

#include "caoa/capcm/model.h"
#include "caoa/capcm/network.h"
#include "caoa/nn/checkpoint.h"

namespace caoa {

struct CapcmModel::Impl {
  explicit Impl(const CapcmNetworkOptions& options) : net(options) {}
  CapcmNet net;
};

constexpr char kCapcmKind[] = "capcm";

// The network options as stored in weights and checkpoints (nn/checkpoint.h), and back (throws
// InputError naming `path` on a missing or invalid option).
NetworkOptionValues CapcmOptionValues(const CapcmNetworkOptions& options);
CapcmNetworkOptions CapcmOptionsFromValues(const NetworkOptionValues& values,
                                           const std::string& path);
bool SameNetworkOptions(const CapcmNetworkOptions& a, const CapcmNetworkOptions& b);

// Network input rows (B x input_points x 4) for completion inputs; `centers` receives the
// subtracted centre of each object's box (B x 3). Deterministic (fixed resampling seed).
torch::Tensor MakeInputTensor(const CapcmNetworkOptions& options,
                              const std::vector<CompletionInput>& inputs,
                              std::vector<Vector3f>* centers);

// The training loss (in the network's normalised frame): CD-L1 of the coarse points, of every
// intermediate upsampling stage and of the completion against `targets` (input frame,
// B x M x 3), plus orthogonality_weight x OrthogonalityLoss of every dictionary.
torch::Tensor CapcmLoss(const CapcmOutput& output, const torch::Tensor& targets,
                        double orthogonality_weight);

}  // namespace caoa
