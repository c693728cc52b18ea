#include "caoa/nn/sparse/sparse_tensor.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "caoa/util/check.h"

namespace caoa {
namespace sparse {

torch::Tensor SparseTensor::Coordinates() const {
  const std::vector<Coordinate>& rows = Map().coordinates();
  torch::Tensor out = torch::empty({static_cast<int64_t>(rows.size()), 4}, torch::kInt32);
  int32_t* data = out.data_ptr<int32_t>();
  for (size_t i = 0; i < rows.size(); ++i) std::copy(rows[i].begin(), rows[i].end(), data + 4 * i);
  return out;
}

torch::Tensor SparseTensor::BatchIndices() const {
  const std::vector<Coordinate>& rows = Map().coordinates();
  torch::Tensor out = torch::empty({static_cast<int64_t>(rows.size())}, torch::kInt64);
  int64_t* data = out.data_ptr<int64_t>();
  for (size_t i = 0; i < rows.size(); ++i) data[i] = rows[i][0];
  return out;
}

SparseTensor SparseTensor::WithFeatures(torch::Tensor new_features) const {
  SparseTensor out{std::move(new_features), manager, tensor_stride};
  CheckSparseTensor(out, -1, "SparseTensor::WithFeatures");
  return out;
}

void CheckSparseTensor(const SparseTensor& x, int64_t channels, const char* who) {
  CAOA_CHECK(x.manager != nullptr) << who << ": sparse tensor without coordinates";
  CAOA_CHECK(x.features.defined()) << who << ": undefined features";
  CAOA_CHECK(x.features.scalar_type() == torch::kFloat32)
      << who << ": features must be float32, got " << x.features.scalar_type();
  CAOA_CHECK(x.features.device().is_cpu())
      << who << ": features must be on the CPU, got " << x.features.device();
  CAOA_CHECK(x.features.dim() == 2)
      << who << ": features must be [N, C], got " << x.features.sizes();
  CAOA_CHECK(x.features.size(0) == x.Map().size())
      << who << ": " << x.features.size(0) << " feature rows for " << x.Map().size()
      << " coordinates";
  CAOA_CHECK(channels < 0 || x.features.size(1) == channels)
      << who << ": features have " << x.features.size(1) << " channels, expected " << channels;
}

SparseTensor MakeSparseTensor(const torch::Tensor& coordinates, const torch::Tensor& features) {
  CAOA_CHECK(coordinates.defined()) << "MakeSparseTensor: undefined coordinates";
  CAOA_CHECK(coordinates.scalar_type() == torch::kInt32)
      << "MakeSparseTensor: coordinates must be int32, got " << coordinates.scalar_type();
  CAOA_CHECK(coordinates.device().is_cpu()) << "MakeSparseTensor: coordinates must be on the CPU";
  CAOA_CHECK(coordinates.dim() == 2 && coordinates.size(1) == 4)
      << "MakeSparseTensor: coordinates must be [N, 4] (batch, x, y, z), got "
      << coordinates.sizes();
  CAOA_CHECK(features.defined() && features.dim() == 2)
      << "MakeSparseTensor: features must be [N, C]";
  CAOA_CHECK(features.size(0) == coordinates.size(0))
      << "MakeSparseTensor: " << features.size(0) << " feature rows for " << coordinates.size(0)
      << " coordinates";
  const torch::Tensor c = coordinates.contiguous();
  const int32_t* data = c.data_ptr<int32_t>();
  std::vector<Coordinate> rows(c.size(0));
  for (int64_t i = 0; i < c.size(0); ++i)
    std::copy(data + 4 * i, data + 4 * i + 4, rows[i].begin());
  SparseTensor out;
  out.manager =
      std::make_shared<CoordinateManager>(CoordinateMap::FromCoordinates(std::move(rows), 1));
  out.features = features;
  CheckSparseTensor(out, -1, "MakeSparseTensor");
  return out;
}

Voxelization Voxelize(const torch::Tensor& points, const torch::Tensor& batch, float voxel_size,
                      const torch::Tensor& features) {
  CAOA_CHECK(voxel_size > 0.0f && std::isfinite(voxel_size))
      << "Voxelize: voxel size " << voxel_size << " must be positive";
  CAOA_CHECK(points.defined() && points.scalar_type() == torch::kFloat32 && points.dim() == 2 &&
             points.size(1) == 3 && points.device().is_cpu())
      << "Voxelize: points must be a float32 CPU tensor [P, 3]";
  const int64_t n = points.size(0);
  if (batch.defined()) {
    CAOA_CHECK(batch.scalar_type() == torch::kInt64 && batch.dim() == 1 && batch.size(0) == n)
        << "Voxelize: batch must be int64 [P] with P = " << n << ", got " << batch.scalar_type()
        << " " << batch.sizes();
  }
  if (features.defined()) {
    CAOA_CHECK(features.scalar_type() == torch::kFloat32 && features.dim() == 2 &&
               features.size(0) == n)
        << "Voxelize: features must be float32 [P, C] with P = " << n << ", got "
        << features.scalar_type() << " " << features.sizes();
  }
  const torch::Tensor p = points.contiguous();
  const float* xyz = p.data_ptr<float>();
  const torch::Tensor b = batch.defined() ? batch.contiguous() : torch::Tensor();
  const int64_t* item = b.defined() ? b.data_ptr<int64_t>() : nullptr;
  std::vector<Coordinate> per_point(n);
  for (int64_t i = 0; i < n; ++i) {
    Coordinate& c = per_point[i];
    const int64_t batch_index = item ? item[i] : 0;
    CAOA_CHECK(batch_index >= 0 && batch_index <= kMaxBatchIndex)
        << "Voxelize: point " << i << " has batch index " << batch_index;
    c[0] = static_cast<int32_t>(batch_index);
    for (int d = 0; d < 3; ++d) {
      const float v = std::floor(xyz[3 * i + d] / voxel_size);
      CAOA_CHECK(v >= kMinSpatialCoordinate && v <= kMaxSpatialCoordinate)
          << "Voxelize: point " << i << " (" << xyz[3 * i] << ", " << xyz[3 * i + 1] << ", "
          << xyz[3 * i + 2] << ") lies outside the voxel range at voxel size " << voxel_size;
      c[d + 1] = static_cast<int32_t>(v);
    }
  }
  // Unique voxels in key order, whatever the order of the points.
  std::vector<int64_t> inverse;
  CoordinateMap map = CoordinateMap::Unique(per_point, 1, &inverse);
  const int64_t voxels = map.size();
  Voxelization out;
  out.point_to_voxel = torch::empty({n}, torch::kInt64);
  std::copy(inverse.begin(), inverse.end(), out.point_to_voxel.data_ptr<int64_t>());
  out.points_per_voxel = torch::zeros({voxels});
  float* counts = out.points_per_voxel.data_ptr<float>();
  for (int64_t row : inverse) counts[row] += 1.0f;
  out.tensor.manager = std::make_shared<CoordinateManager>(std::move(map));
  if (features.defined()) {
    out.tensor.features =
        torch::zeros({voxels, features.size(1)}).index_add(0, out.point_to_voxel, features) /
        out.points_per_voxel.unsqueeze(1);
  } else {
    out.tensor.features = torch::ones({voxels, 1});  // The mean of ones.
  }
  return out;
}

Voxelization VoxelizeClouds(const std::vector<const Points*>& clouds, float voxel_size) {
  int64_t total = 0;
  for (const Points* cloud : clouds) {
    CAOA_CHECK(cloud != nullptr) << "VoxelizeClouds: missing cloud";
    total += static_cast<int64_t>(cloud->size());
  }
  torch::Tensor points = torch::empty({total, 3});
  torch::Tensor batch = torch::empty({total}, torch::kInt64);
  float* xyz = points.data_ptr<float>();
  int64_t* item = batch.data_ptr<int64_t>();
  int64_t i = 0;
  for (size_t b = 0; b < clouds.size(); ++b) {
    for (const Vector3f& p : *clouds[b]) {
      for (int d = 0; d < 3; ++d) xyz[3 * i + d] = p[d];
      item[i++] = static_cast<int64_t>(b);
    }
  }
  return Voxelize(points, batch, voxel_size);
}

torch::Tensor GlobalMaxPool(const SparseTensor& x) {
  CheckSparseTensor(x, -1, "GlobalMaxPool");
  const torch::Tensor index = x.BatchIndices().unsqueeze(1).expand({x.size(), x.channels()});
  return torch::zeros({x.batch_size(), x.channels()})
      .scatter_reduce(0, index, x.features, "amax", /*include_self=*/false);
}

torch::Tensor GlobalAvgPool(const SparseTensor& x) {
  CheckSparseTensor(x, -1, "GlobalAvgPool");
  const torch::Tensor index = x.BatchIndices();
  const torch::Tensor counts =
      torch::zeros({x.batch_size()}).index_add_(0, index, torch::ones({x.size()}));
  const torch::Tensor sums =
      torch::zeros({x.batch_size(), x.channels()}).index_add(0, index, x.features);
  return sums / counts.clamp_min(1.0).unsqueeze(1);
}

SparseTensor Relu(const SparseTensor& x) { return x.WithFeatures(torch::relu(x.features)); }

SparseTensor CatFeatures(const std::vector<SparseTensor>& parts) {
  CAOA_CHECK(!parts.empty()) << "CatFeatures: nothing to concatenate";
  std::vector<torch::Tensor> features;
  for (const SparseTensor& part : parts) {
    CAOA_CHECK(part.manager == parts.front().manager &&
               part.tensor_stride == parts.front().tensor_stride)
        << "CatFeatures: tensors on different coordinates";
    features.push_back(part.features);
  }
  return parts.front().WithFeatures(torch::cat(features, 1));
}

}  // namespace sparse
}  // namespace caoa
