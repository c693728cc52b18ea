#include "caoa/capcm/network.h"

#include <cmath>

#include "caoa/nn/point_ops.h"
#include "caoa/util/check.h"

namespace caoa {
namespace {

torch::nn::Linear MakeLinear(int64_t in, int64_t out, bool bias = true) {
  return torch::nn::Linear(torch::nn::LinearOptions(in, out).bias(bias));
}

// Folding codes of the children of a seed: the first `count` cells of a square grid in
// [-1, 1]^2 (2 x 2 for the default x4 upsampling).
torch::Tensor FoldingGrid(int count) {
  const int side = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(count))));
  torch::Tensor grid = torch::zeros({count, 2});
  auto cells = grid.accessor<float, 2>();
  for (int i = 0; i < count; ++i) {
    const double step = side > 1 ? 2.0 / (side - 1) : 0.0;
    cells[i][0] = static_cast<float>(side > 1 ? -1.0 + step * (i % side) : 0.0);
    cells[i][1] = static_cast<float>(side > 1 ? -1.0 + step * (i / side) : 0.0);
  }
  return grid;
}

}  // namespace

CapcmNetImpl::CapcmNetImpl(const CapcmNetworkOptions& options) : options_(options) {
  options_.Check();
  if (options_.architecture == CapcmArchitecture::kOdgnet) {
    odgnet_ = register_module("odgnet", Odgnet(options_.odgnet));
    return;
  }
  const int64_t f = options_.point_feature_dim, h = options_.local_feature_dim;
  const int64_t c = options_.center_feature_dim, g = options_.global_feature_dim;
  const int64_t d = options_.decoder_hidden;
  point_mlp1_ = register_module("point_mlp1", MakeLinear(4, 32));
  point_mlp2_ = register_module("point_mlp2", MakeLinear(32, f));
  // The edge function relu(W [f_j - f_i, f_i, p_j - p_i] + b) of EdgeConv, factorised into a
  // per-point projection (computed once for all N points), a per-centre term and an offset term,
  // so that the k x S neighbourhoods need only additions before the max.
  edge_neighbor_ = register_module("edge_neighbor", MakeLinear(f, h));
  edge_center_ = register_module("edge_center", MakeLinear(f, h, /*bias=*/false));
  edge_offset_ = register_module("edge_offset", MakeLinear(3, h, /*bias=*/false));
  edge_out_ = register_module("edge_out", MakeLinear(h, h));
  center_mlp1_ = register_module("center_mlp1", MakeLinear(h + f, c));
  center_mlp2_ = register_module("center_mlp2", MakeLinear(c, c));
  // Global feature from the pooled centre features and the pooled per-point projection of all
  // points, object and context.
  global_mlp_ = register_module("global_mlp", MakeLinear(c + h, g));
  const int64_t regressed = options_.decoder == CapcmDecoder::kSeedUpsample
                                ? options_.regressed_seeds
                                : options_.coarse_points();
  coarse_mlp1_ = register_module("coarse_mlp1", MakeLinear(g, g));
  coarse_mlp2_ = register_module("coarse_mlp2", MakeLinear(g, 3 * regressed));
  seed_position_ = register_module("seed_position", MakeLinear(3, d));
  seed_global_ = register_module("seed_global", MakeLinear(g, d, /*bias=*/false));
  if (options_.decoder == CapcmDecoder::kSeedUpsample) {
    seed_feature_ = register_module("seed_feature", MakeLinear(c, d, /*bias=*/false));
  }
  child_code_ = register_module("child_code", MakeLinear(2, d, /*bias=*/false));
  child_mlp_ = register_module("child_mlp", MakeLinear(d, d / 2 > 0 ? d / 2 : 1));
  child_offset_ = register_module("child_offset", MakeLinear(d / 2 > 0 ? d / 2 : 1, 3));
  child_grid_ = register_buffer("child_grid", FoldingGrid(options_.upsample_factor));
}

// The stand-in's linear layers, counted by MultiplyAdds().
#define L(layer, x) ApplyLinear(layer, x, &counter_)

CapcmNetImpl::Encoded CapcmNetImpl::Encode(const torch::Tensor& xyz, const torch::Tensor& flags) {
  const torch::Tensor object_mask = flags > 0;
  const torch::Tensor features = torch::relu(
      L(point_mlp2_, torch::relu(L(point_mlp1_, torch::cat({xyz, flags.unsqueeze(-1)}, 2)))));
  const torch::Tensor center_index =
      FarthestPointSampleIndices(xyz, options_.num_centers, object_mask);
  Encoded encoded;
  encoded.centers = GatherRows(xyz, center_index);
  // Neighbourhoods of object centres among all points: the context right next to the object
  // (floor, wall, neighbouring furniture) enters the local features.
  const torch::Tensor neighbors = KNearestIndices(encoded.centers, xyz, options_.neighbors);
  const torch::Tensor point_projection = L(edge_neighbor_, features);
  const torch::Tensor center_own = GatherRows(features, center_index);
  const torch::Tensor offsets = GatherRows(xyz, neighbors) - encoded.centers.unsqueeze(2);
  const torch::Tensor edges =
      torch::relu(GatherRows(point_projection, neighbors) +
                  L(edge_center_, center_own).unsqueeze(2) + L(edge_offset_, offsets));
  const torch::Tensor local = torch::relu(L(edge_out_, std::get<0>(edges.max(2))));
  encoded.center_features = torch::relu(
      L(center_mlp2_, torch::relu(L(center_mlp1_, torch::cat({local, center_own}, 2)))));
  const torch::Tensor scene = std::get<0>(torch::relu(point_projection).max(1));
  const torch::Tensor object = std::get<0>(encoded.center_features.max(1));
  encoded.global = torch::relu(L(global_mlp_, torch::cat({object, scene}, 1)));
  return encoded;
}

torch::Tensor CapcmNetImpl::SeedHidden(const Encoded& encoded, const torch::Tensor& seeds) {
  torch::Tensor hidden = L(seed_position_, seeds) + L(seed_global_, encoded.global).unsqueeze(1);
  if (options_.decoder == CapcmDecoder::kSeedUpsample) {
    // Each seed reads the feature of its nearest object centre. The bias-free projection is
    // applied to the S centres before the gather (the same numbers as projecting the gathered
    // rows, for half the work: S = 256 centres vs 512 seeds).
    const torch::Tensor nearest = NearestNeighbors(seeds, encoded.centers).indices;
    hidden = hidden + GatherRows(L(seed_feature_, encoded.center_features), nearest);
  }
  return torch::relu(hidden);
}

torch::Tensor CapcmNetImpl::Upsample(const torch::Tensor& seeds, const torch::Tensor& hidden) {
  const int64_t batch = seeds.size(0), count = seeds.size(1);
  const int64_t factor = options_.upsample_factor;
  const torch::Tensor codes = L(child_code_, child_grid_).view({1, 1, factor, -1});
  const torch::Tensor children = torch::relu(hidden.unsqueeze(2) + codes);
  const torch::Tensor offsets = L(child_offset_, torch::relu(L(child_mlp_, children)));
  return (seeds.unsqueeze(2) + offsets).reshape({batch, count * factor, 3});
}

CapcmOutput CapcmNetImpl::forward(const torch::Tensor& inputs) {
  CheckPointTensor(inputs, "CAPCM inputs", 4);
  CAOA_CHECK(inputs.scalar_type() == torch::kFloat)
      << "CAPCM inputs must be float32, got " << inputs.scalar_type();
  CAOA_CHECK(inputs.size(1) == options_.input_points())
      << "CAPCM inputs must have " << options_.input_points() << " rows (object_points "
      << options_.object_points << " + context_points " << options_.context_points << "), got "
      << inputs.size(1);
  const int64_t batch = inputs.size(0);
  const torch::Tensor xyz = inputs.slice(2, 0, 3);
  const torch::Tensor flags = inputs.select(2, 3);
  CapcmOutput output;
  {
    // The normalisation is preprocessing: no gradient flows into it.
    torch::NoGradGuard no_grad;
    const torch::Tensor object_mask = (flags > 0).unsqueeze(-1).expand_as(xyz);
    CAOA_CHECK(object_mask.any(1).all().item<bool>())
        << "CAPCM inputs: every batch row needs object points (flag +1)";
    const double big = 1e30;
    const torch::Tensor low = xyz.masked_fill(~object_mask, big).amin(1, /*keepdim=*/true);
    const torch::Tensor high = xyz.masked_fill(~object_mask, -big).amax(1, /*keepdim=*/true);
    output.center = 0.5 * (low + high);
    output.scale = (0.5 * (high - low)).amax(2, /*keepdim=*/true).clamp_min(1e-3);
  }
  const torch::Tensor normalised = (xyz - output.center) / output.scale;
  if (odgnet_) {
    OdgnetOutput odg = odgnet_->forward(normalised, flags, &counter_);
    output.coarse = odg.coarse;
    output.fine = odg.stages.back();
    odg.stages.pop_back();
    output.intermediate = std::move(odg.stages);
    output.dictionaries = std::move(odg.dictionaries);
    return output;
  }
  const Encoded encoded = Encode(normalised, flags);
  const torch::Tensor regressed =
      L(coarse_mlp2_, torch::relu(L(coarse_mlp1_, encoded.global))).view({batch, -1, 3});
  output.coarse = options_.decoder == CapcmDecoder::kSeedUpsample
                      ? torch::cat({regressed, encoded.centers}, 1)
                      : regressed;
  output.fine = Upsample(output.coarse, SeedHidden(encoded, output.coarse));
  return output;
}

int64_t CapcmNetImpl::MultiplyAdds(const torch::Tensor& inputs) {
  torch::NoGradGuard no_grad;
  counter_ = MacCounter{true, 0};
  try {
    forward(inputs);
  } catch (...) {
    counter_ = MacCounter{};
    throw;
  }
  const int64_t count = counter_.count;
  counter_ = MacCounter{};
  return count;
}

#undef L

}  // namespace caoa
