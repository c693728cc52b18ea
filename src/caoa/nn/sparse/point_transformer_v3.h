// The Point Transformer V3 encoder (Wu et al., CVPR 2024) on the sparse engine (options and
// structure: ptv3_options.h). Per forward:
//   points [P, 3] --voxel mean of the features at grid_size--> stem: SubMConv(k stem) BN GELU
//   stage s (tensor stride 2^s): [grid pooling (s > 0): Linear, max (or mean) over each stride-2
//     cell, BN, GELU] then depth[s] blocks:
//       x = x + xCPE(x)                       SubMConv k3 (bias), Linear, LayerNorm
//       x = x + DropPath(Attn(LN(x)))         attention inside serialised patches
//       x = x + DropPath(MLP(LN(x)))          Linear, GELU, Linear (hidden = mlp_ratio x width)
// Serialised patch attention: the voxels of the stage, ordered along block i's curve
// (orders[i % n], the orders shuffled per stage by the seed when shuffle_orders), are cut into
// patches of K = min(patch_size, the fewest voxels of any batch item) consecutive voxels of one
// item; an item whose count is not a multiple of K gets its last patch filled up with the voxels
// one patch earlier (PTv3's padding), and each voxel takes its output from its own slot. Multi-head
// softmax attention (qkv and projection with bias) runs inside each patch.
// Internal to the LibTorch folders (includes torch/torch.h).
#pragma once

#include <torch/torch.h>

#include <cstdint>
#include <vector>

#include "caoa/nn/sparse/ptv3_options.h"
#include "caoa/nn/sparse/sparse_conv.h"

namespace caoa {
namespace sparse {

// The slots of serialised patches: gather[m] is the row in slot m (patches of `patch` consecutive
// slots), scatter[r] the slot whose output row r keeps.
struct PatchLayout {
  torch::Tensor gather;   // [M] int64, M a multiple of patch.
  torch::Tensor scatter;  // [N] int64.
  int64_t patch = 0;
};
// From the rows in serialised order (batch items contiguous, as SerializedOrder gives them) and
// the batch index of every row (coordinates[r][0]).
PatchLayout MakePatchLayout(const std::vector<int64_t>& order,
                            const std::vector<Coordinate>& coordinates, int patch_size);

// Multi-head attention inside the patches of a layout: features [N, C] -> [N, C].
class SerializedAttentionImpl : public torch::nn::Cloneable<SerializedAttentionImpl> {
 public:
  SerializedAttentionImpl(int64_t channels, int64_t num_heads);
  void reset() override;
  torch::Tensor forward(const torch::Tensor& features, const PatchLayout& layout);
  int64_t last_multiply_adds() const { return last_multiply_adds_; }

  int64_t channels, num_heads;
  torch::nn::Linear qkv{nullptr}, proj{nullptr};

 private:
  int64_t last_multiply_adds_ = 0;
};
TORCH_MODULE(SerializedAttention);

class PointTransformerV3Impl : public torch::nn::Cloneable<PointTransformerV3Impl> {
 public:
  explicit PointTransformerV3Impl(const PointTransformerV3Options& options);
  void reset() override;
  // points [P, 3], batch [P] int64 (undefined: one item), features [P, in_channels] (undefined:
  // the points, in_channels must be 3); `order_seed` picks the shuffled orders. Returns the last
  // stage's sparse tensor (channels.back() features per voxel).
  SparseTensor forward(const torch::Tensor& points, const torch::Tensor& batch = {},
                       const torch::Tensor& features = {}, uint64_t order_seed = 0);
  // Multiply-adds of the last forward (convolution pairs x C_in x C_out, linear layers, attention
  // scores and weighted sums), summed over the batch; stride-1 voxels of the last forward.
  int64_t last_multiply_adds() const { return last_multiply_adds_; }
  int64_t last_voxels() const { return last_voxels_; }
  // The orders block i of stage s used in the last forward (for tests and logs).
  const std::vector<std::vector<SerializationOrder>>& last_orders() const { return last_orders_; }

  PointTransformerV3Options options;

 private:
  struct Block {
    SparseConv3d cpe_conv{nullptr};
    torch::nn::Linear cpe_linear{nullptr};
    torch::nn::LayerNorm cpe_norm{nullptr}, norm1{nullptr}, norm2{nullptr};
    SerializedAttention attention{nullptr};
    torch::nn::Sequential mlp{nullptr};
    double drop_path = 0.0;
  };
  struct Pooling {
    torch::nn::Linear proj{nullptr};
    SparseBatchNorm norm{nullptr};
  };
  SparseTensor RunBlock(Block& block, const SparseTensor& x, const PatchLayout& layout,
                        const torch::Tensor& row_batch);
  torch::Tensor DropPath(const torch::Tensor& branch, double p, const torch::Tensor& row_batch,
                         int batch_size);

  SparseConv3d stem_conv{nullptr};
  SparseBatchNorm stem_norm{nullptr};
  std::vector<Pooling> poolings_;           // Before stages 1..n-1.
  std::vector<std::vector<Block>> blocks_;  // Per stage.
  int64_t last_multiply_adds_ = 0;
  int64_t last_voxels_ = 0;
  std::vector<std::vector<SerializationOrder>> last_orders_;
};
TORCH_MODULE(PointTransformerV3);

// Mean grid pooling: per stride-2 cell, the mean of the features of its rows (tensor stride x 2);
// the alternative to MaxPool(x, 2, 2) (PTv3's reduce = "mean").
SparseTensor MeanGridPool(const SparseTensor& x);

}  // namespace sparse
}  // namespace caoa
