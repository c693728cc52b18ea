// CapcmModel's implementation, shared with the trainer. Pulls in torch/torch.h.
#pragma once

#include <torch/torch.h>

#include <string>
#include <vector>

#include "caoa/capcm/model.h"
#include "caoa/capcm/network.h"

namespace caoa {

struct CapcmModel::Impl {
  explicit Impl(const CapcmNetworkOptions& options) : net(options) {}
  CapcmNet net;
};

// Serialisation of the network options into / out of an archive (under "capcm_options/...").
void WriteNetworkOptions(const CapcmNetworkOptions& options,
                         torch::serialize::OutputArchive* archive);
CapcmNetworkOptions ReadNetworkOptions(torch::serialize::InputArchive* archive,
                                       const std::string& path);
bool SameNetworkOptions(const CapcmNetworkOptions& a, const CapcmNetworkOptions& b);

// Writes / reads an archive atomically through util/file.h.
void SaveArchiveAtomic(torch::serialize::OutputArchive* archive, const std::string& path);
void LoadArchive(const std::string& path, torch::serialize::InputArchive* archive);

// Network input rows (B x input_points x 4) for completion inputs; `centers` receives the
// subtracted centre of each object's box (B x 3). Deterministic (fixed resampling seed).
torch::Tensor MakeInputTensor(const CapcmNetworkOptions& options,
                              const std::vector<CompletionInput>& inputs,
                              std::vector<Vector3f>* centers);

}  // namespace caoa
