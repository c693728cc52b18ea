// The sparse tensor of the engine: features [N, C] (float32, CPU) on the rows of a coordinate map
// (coordinate_map.h) at one tensor stride, sharing one CoordinateManager with every tensor derived
// from the same input, so kernel maps are built once per forward and reused by the backward pass.
// Also: voxelisation of point clouds (quantise, unique, feature average, the map back to the
// points), global max / average pooling per batch item and the element-wise operations on the
// features. Internal to the LibTorch folders (includes torch/torch.h).
#pragma once

#include <torch/torch.h>

#include <memory>
#include <vector>

#include "caoa/geometry/types.h"
#include "caoa/nn/sparse/coordinate_map.h"

namespace caoa {
namespace sparse {

struct SparseTensor {
  torch::Tensor features;  // [N, C] float32 on the rows of Map().
  std::shared_ptr<CoordinateManager> manager;
  int tensor_stride = 1;

  const CoordinateMap& Map() const { return manager->Map(tensor_stride); }
  int64_t size() const { return features.size(0); }
  int64_t channels() const { return features.size(1); }
  int batch_size() const { return manager->batch_size(); }
  // [N, 4] int32 (batch, x, y, z) of the rows.
  torch::Tensor Coordinates() const;
  // [N] int64 batch index of the rows.
  torch::Tensor BatchIndices() const;
  // The same coordinates with other features (same N, any C).
  SparseTensor WithFeatures(torch::Tensor new_features) const;
};

// From coordinates [N, 4] int32 (batch, x, y, z; unique) and features [N, C] float32. Throws
// caoa::Error with the reason on a wrong dtype, rank or device, mismatched N or a duplicate.
SparseTensor MakeSparseTensor(const torch::Tensor& coordinates, const torch::Tensor& features);

// Throws caoa::Error unless `x` has defined float32 CPU features [N, C] matching its map (and
// `channels` columns when channels >= 0); `who` names the caller in the message.
void CheckSparseTensor(const SparseTensor& x, int64_t channels, const char* who);

struct Voxelization {
  SparseTensor tensor;             // One row per occupied voxel, sorted by (batch, x, y, z).
  torch::Tensor point_to_voxel;    // [P] int64: the row of each input point.
  torch::Tensor points_per_voxel;  // [N] float32.
};

// Quantises points [P, 3] (float32) to voxels floor(p / voxel_size), batch [P] int64 (or
// undefined: all in item 0); the features of a voxel are the mean of its points' `features`
// [P, C] (undefined: one channel of ones, occupancy). Autograd flows from the voxel features to
// `features`. Throws caoa::Error on bad shapes, a non-positive voxel size or a point so far out
// that its voxel index leaves [-32768, 32767].
Voxelization Voxelize(const torch::Tensor& points, const torch::Tensor& batch, float voxel_size,
                      const torch::Tensor& features = {});
// Point clouds as batch items, occupancy features.
Voxelization VoxelizeClouds(const std::vector<const Points*>& clouds, float voxel_size);

// [B, C]: per batch item, the maximum / mean of its rows' features (B = the manager's batch size;
// an item without rows gives zeros).
torch::Tensor GlobalMaxPool(const SparseTensor& x);
torch::Tensor GlobalAvgPool(const SparseTensor& x);

SparseTensor Relu(const SparseTensor& x);
// Features of tensors on the same coordinates, concatenated along channels.
SparseTensor CatFeatures(const std::vector<SparseTensor>& parts);

}  // namespace sparse
}  // namespace caoa
