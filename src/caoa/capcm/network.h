// The CAPCM network (LibTorch module). Include only from .cc files: it pulls in torch/torch.h.
//
// Input: B x N x 4 rows (x, y, z, flag) in any metric frame, flag +1 for object points and -1 for
// context points (dataset/sample.h). The network first maps every sample into a normalised frame:
// centred on the centre of the object points' axis-aligned box and divided by the box's largest
// half extent, so that the observed part of the object spans [-1, 1] on its longest axis whatever
// its size in metres (a 30 cm lamp and a 3 m sofa look alike) while context keeps its position
// relative to the object. The object box, not the box of all points, because context (up to
// R_ctxt = 1 m around the object) would otherwise shrink small objects to a few per cent of the
// frame. Outputs come back in the normalised frame with the transform to return to the input.
#pragma once

#include <torch/torch.h>

#include <vector>

#include "caoa/capcm/capcm_options.h"
#include "caoa/capcm/odgnet.h"

namespace caoa {

struct CapcmOutput {
  torch::Tensor coarse;  // B x coarse_points x 3, normalised frame.
  torch::Tensor fine;    // B x output_points x 3, normalised frame.
  // ODGNet: the outputs of the upsampling stages before the last (multi-level loss) and its
  // dictionaries (dim x atoms, the orthogonality constraint); empty for the stand-in.
  std::vector<torch::Tensor> intermediate;
  std::vector<torch::Tensor> dictionaries;
  torch::Tensor center;  // B x 1 x 3: input frame = normalised * scale + center.
  torch::Tensor scale;   // B x 1 x 1.

  torch::Tensor FineInInputFrame() const { return fine * scale + center; }
  // Points of the input frame (B x M x 3) in the normalised frame (e.g. training targets).
  torch::Tensor Normalize(const torch::Tensor& points) const { return (points - center) / scale; }
};

class CapcmNetImpl : public torch::nn::Module {
 public:
  explicit CapcmNetImpl(const CapcmNetworkOptions& options);
  // inputs: B x input_points x 4 float32 CPU; throws caoa::Error on another shape, dtype or
  // device, or when a row has no object point.
  CapcmOutput forward(const torch::Tensor& inputs);
  const CapcmNetworkOptions& options() const { return options_; }
  // Multiply-adds of one forward pass on `inputs` (linear layers and attention products; no
  // gradient is recorded).
  int64_t MultiplyAdds(const torch::Tensor& inputs);

 private:
  struct Encoded {
    torch::Tensor centers;          // B x S x 3 (normalised), farthest-point object samples.
    torch::Tensor center_features;  // B x S x center_feature_dim.
    torch::Tensor global;           // B x global_feature_dim.
  };
  Encoded Encode(const torch::Tensor& xyz, const torch::Tensor& flags);
  torch::Tensor SeedHidden(const Encoded& encoded, const torch::Tensor& seeds);
  torch::Tensor Upsample(const torch::Tensor& seeds, const torch::Tensor& hidden);

  CapcmNetworkOptions options_;
  MacCounter counter_;
  Odgnet odgnet_{nullptr};  // kOdgnet; the stand-in's layers below are left unregistered then.
  // Encoder.
  torch::nn::Linear point_mlp1_{nullptr}, point_mlp2_{nullptr};
  torch::nn::Linear edge_neighbor_{nullptr}, edge_center_{nullptr}, edge_offset_{nullptr};
  torch::nn::Linear edge_out_{nullptr};
  torch::nn::Linear center_mlp1_{nullptr}, center_mlp2_{nullptr};
  torch::nn::Linear global_mlp_{nullptr};
  // Coarse decoder.
  torch::nn::Linear coarse_mlp1_{nullptr}, coarse_mlp2_{nullptr};
  // Refinement.
  torch::nn::Linear seed_position_{nullptr}, seed_feature_{nullptr}, seed_global_{nullptr};
  torch::nn::Linear child_code_{nullptr}, child_mlp_{nullptr}, child_offset_{nullptr};
  torch::Tensor child_grid_;  // upsample_factor x 2, fixed folding codes (a buffer).
};
TORCH_MODULE(CapcmNet);

}  // namespace caoa
