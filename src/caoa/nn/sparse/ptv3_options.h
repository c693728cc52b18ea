// The options of the Point Transformer V3 encoder (point_transformer_v3.h), torch-free so that the
// public headers of the networks built on it (align/sem.h) can hold them.
//
// Point Transformer V3 (Wu et al., CVPR 2024): the points are quantised to a grid, embedded by a
// sparse submanifold convolution, and pass through stages of blocks separated by stride-2 grid
// pooling; each block adds a conditional positional encoding (xCPE: submanifold convolution,
// linear, LayerNorm) and runs pre-norm attention inside patches of `patch_size` consecutive
// voxels of a space-filling-curve order, then an MLP.
#pragma once

#include <string>
#include <vector>

#include "caoa/nn/sparse/serialization.h"

namespace caoa {
namespace sparse {

struct PointTransformerV3Options {
  int in_channels = 3;  // Per-point features (SEM: x, y, z of the normalised frame).
  // Voxel of the input grid in the units of the points (SEM: the unit-diagonal object frame).
  // Paper: 0.02 (2 cm on ScanNet); a 1 m chair then spans about 29 voxels.
  double grid_size = 0.02;
  int stem_kernel = 5;  // Embedding: submanifold convolution k5 + BatchNorm + GELU (paper).
  int cpe_kernel = 3;   // xCPE's submanifold convolution (paper: 3).
  // Per stage: width, blocks, attention heads, patch size (voxels). Paper (the encoder):
  // (32, 64, 128, 256, 512), (2, 2, 2, 6, 2), (2, 4, 8, 16, 32), 1024 everywhere.
  std::vector<int> channels = {32, 64, 128, 256, 512};
  std::vector<int> depths = {2, 2, 2, 6, 2};
  std::vector<int> num_heads = {2, 4, 8, 16, 32};
  std::vector<int> patch_sizes = {1024, 1024, 1024, 1024, 1024};
  double mlp_ratio = 4.0;  // MLP hidden width / channels (paper: 4).
  double drop_path = 0.3;  // Stochastic depth, rising linearly to this over the blocks (paper).
  std::string pool_reduce = "max";  // Grid pooling of the features: "max" (paper) or "mean".
  // Block i of a stage attends along orders[i % size]; the paper's four curves.
  std::vector<SerializationOrder> orders = AllSerializationOrders();
  // Permute `orders` at the input and after every pooling (paper: true). Seeded: training varies
  // the seed per step, inference uses a fixed one (deterministic embeddings).
  bool shuffle_orders = true;

  // The published encoder (PTv3's ScanNet configuration without the decoder).
  static PointTransformerV3Options Paper();
  // What trains on 2 CPU cores: three stages (32, 64, 128) of one block each, patches of 128,
  // a 0.04 grid and a k3 stem, no stochastic depth.
  static PointTransformerV3Options Compact();
  int num_stages() const { return static_cast<int>(channels.size()); }
  void Check() const;  // Throws caoa::Error.
};

// "32,64,128" <-> {32, 64, 128}; "z,hilbert" <-> orders (checkpoint option strings). The parsers
// throw caoa::Error on a malformed list.
std::string JoinInts(const std::vector<int>& values);
std::vector<int> ParseInts(const std::string& text);
std::string JoinOrders(const std::vector<SerializationOrder>& orders);
std::vector<SerializationOrder> ParseOrders(const std::string& text);

}  // namespace sparse
}  // namespace caoa
