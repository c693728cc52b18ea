// A MinkowskiFCNN-style backbone on the sparse engine: the structure of MinkowskiEngine's FCNN
// (examples/classification_modelnet40.py, Choy et al.), the Siamese encoder CAOA's OCAM uses.
//   points [P, in] --mlp1 (Linear, BN, LeakyReLU per point)--> voxel mean at voxel_size
//   conv1 k3 s1 -> maxpool k3 s2 = y1 (tensor stride 2)
//   conv2 k3 s2 -> maxpool = y2 (8); conv3 -> pool = y3 (32); conv4 -> pool = y4 (128)
//   y1..y4 sliced back onto the stride-1 voxels and concatenated
//   conv5: three k3 s2 convolutions to the embedding width (stride 8)
//   global max pool ++ global average pool -> head MLP (Linear, BN, LeakyReLU, dropout after the
//   first) -> out_channels per batch item.
// Every convolution is followed by batch norm and LeakyReLU (slope 0.01), as in the example.
// Not trained here yet; OCAM on it is issue #21 section 2.
#pragma once

#include <torch/torch.h>

#include <vector>

#include "caoa/nn/sparse/sparse_conv.h"

namespace caoa {
namespace sparse {

struct MinkowskiFcnnOptions {
  int in_channels = 3;  // Per-point features: x, y, z in the normalised object frame.
  // mlp1, conv1, conv2, conv3, conv4 widths. Paper: MinkowskiEngine's (32, 48, 64, 96, 128).
  std::vector<int> channels = {32, 48, 64, 96, 128};
  int embedding_channels = 1024;                // conv5's last width (E/4, E/2, E). Paper: 1024.
  std::vector<int> head_channels = {512, 256};  // Hidden widths of the head. Paper: 512, 256.
  int out_channels = 256;                       // Features per point set (OCAM's feature_dim).
  double dropout = 0.5;  // After the head's first block (MinkowskiDropout's default).
  // Voxel size in the normalised object frame (unit box diagonal): 0.05, the dense OCAM grid's
  // cell (32 cells over [-0.8, 0.8]) and the 5 cm of MinkowskiEngine's ModelNet example.
  float voxel_size = 0.05f;

  // The published widths and depths (MinkowskiEngine's ModelNet40 example).
  static MinkowskiFcnnOptions Paper();
  // Ours, to train on 2 CPU cores: half the stage widths, a 256-wide embedding, one 256 hidden
  // layer in the head.
  static MinkowskiFcnnOptions Compact();
  void Check() const;  // Throws caoa::Error.
};

class MinkowskiFcnnImpl : public torch::nn::Cloneable<MinkowskiFcnnImpl> {
 public:
  explicit MinkowskiFcnnImpl(const MinkowskiFcnnOptions& options);
  void reset() override;
  // points [P, 3] (normalised frame), batch [P] int64 (undefined: one item), features [P, in]
  // (undefined: the points themselves, in_channels must be 3) -> [B, out_channels].
  torch::Tensor forward(const torch::Tensor& points, const torch::Tensor& batch = {},
                        const torch::Tensor& features = {});
  // Multiply-adds of the last forward: the convolutions' kernel-map pairs x C_in x C_out plus the
  // linear layers, summed over the batch.
  int64_t last_multiply_adds() const { return last_multiply_adds_; }
  int64_t last_voxels() const { return last_voxels_; }  // Stride-1 voxels of the last forward.

  MinkowskiFcnnOptions options;

 private:
  SparseTensor Block(SparseConv3d& conv, SparseBatchNorm& norm, const SparseTensor& x);
  torch::nn::Sequential mlp1{nullptr}, head{nullptr};
  std::vector<SparseConv3d> convs;  // conv1..conv4, then conv5's three.
  std::vector<SparseBatchNorm> norms;
  int64_t last_multiply_adds_ = 0;
  int64_t last_voxels_ = 0;
};
TORCH_MODULE(MinkowskiFcnn);

int64_t CountParameters(const torch::nn::Module& module);

}  // namespace sparse
}  // namespace caoa
