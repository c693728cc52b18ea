#include "caoa/io/vox.h"

#include <cmath>
#include <cstdint>

#include "caoa/util/binary_io.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"

namespace caoa {
namespace {

constexpr size_t kHeaderBytes = 3 * sizeof(int32_t) + sizeof(float) + 16 * sizeof(float);

// The first non-finite value of `values`, or -1.
long FirstNonFinite(const std::vector<float>& values) {
  for (size_t i = 0; i < values.size(); ++i) {
    if (!std::isfinite(values[i])) return static_cast<long>(i);
  }
  return -1;
}

}  // namespace

VoxGrid ParseVox(const std::string& bytes, const std::string& path) {
  ByteReader reader(bytes.data(), bytes.size(), path, ".vox distance field");
  VoxGrid grid;
  for (int axis = 0; axis < 3; ++axis) {
    const int32_t dim = reader.Get<int32_t>();
    CAOA_CHECK_INPUT(dim >= 1 && dim <= kMaxVoxDim, path,
                     ".vox dims[" << axis << "] = " << dim << ", expected 1.." << kMaxVoxDim);
    grid.dims[axis] = dim;
  }
  grid.voxel_size = reader.Get<float>();
  CAOA_CHECK_INPUT(std::isfinite(grid.voxel_size) && grid.voxel_size > 0.0f, path,
                   ".vox voxel size (res) " << grid.voxel_size << " is not a positive number");
  for (int column = 0; column < 4; ++column) {
    for (int row = 0; row < 4; ++row) {
      const float value = reader.Get<float>();
      CAOA_CHECK_INPUT(std::isfinite(value), path,
                       ".vox grid2world entry (" << row << ", " << column << ") is " << value);
      grid.grid_to_world(row, column) = value;
    }
  }
  const size_t count = static_cast<size_t>(grid.dims.x()) * grid.dims.y() * grid.dims.z();
  const size_t field_bytes = count * sizeof(float);
  const size_t remaining = bytes.size() - kHeaderBytes;
  CAOA_CHECK_INPUT(remaining == field_bytes || remaining == 2 * field_bytes, path,
                   ".vox of " << grid.dims.x() << "x" << grid.dims.y() << "x" << grid.dims.z()
                              << " voxels needs " << kHeaderBytes + field_bytes << " bytes (or "
                              << kHeaderBytes + 2 * field_bytes
                              << " with probabilities), the file has " << bytes.size());
  grid.distances = reader.GetArray<float>(count);
  if (remaining == 2 * field_bytes) grid.probabilities = reader.GetArray<float>(count);
  const long bad = FirstNonFinite(grid.distances);
  CAOA_CHECK_INPUT(
      bad < 0, path,
      ".vox distance of voxel " << bad << " (byte " << kHeaderBytes + 4 * bad << ") is not finite");
  const long bad_probability = FirstNonFinite(grid.probabilities);
  CAOA_CHECK_INPUT(bad_probability < 0, path,
                   ".vox probability of voxel " << bad_probability << " is not finite");
  return grid;
}

VoxGrid ReadVox(const std::string& path) { return ParseVox(ReadFileToString(path), path); }

void WriteVox(const std::string& path, const VoxGrid& grid) {
  const size_t count = static_cast<size_t>(grid.dims.x()) * grid.dims.y() * grid.dims.z();
  CAOA_CHECK(grid.distances.size() == count)
      << "vox grid has " << grid.distances.size() << " distances for " << count << " voxels";
  CAOA_CHECK(grid.probabilities.empty() || grid.probabilities.size() == count)
      << "vox grid probabilities do not match its distances";
  ByteWriter writer;
  for (int axis = 0; axis < 3; ++axis) writer.Put<int32_t>(grid.dims[axis]);
  writer.Put<float>(grid.voxel_size);
  for (int column = 0; column < 4; ++column) {
    for (int row = 0; row < 4; ++row) writer.Put<float>(grid.grid_to_world(row, column));
  }
  writer.PutArray(grid.distances);
  writer.PutArray(grid.probabilities);
  WriteFileAtomic(path, writer.bytes());
}

Eigen::Matrix4d VoxModelFrame::ModelFromGrid() const {
  Eigen::Matrix4d matrix = Eigen::Matrix4d::Identity();
  matrix.topLeftCorner<3, 3>() *= scale;
  matrix.topRightCorner<3, 1>() = offset;
  return matrix;
}

VoxModelFrame ModelFrameFromBox(const VoxGrid& grid, const Eigen::Vector3d& center,
                                const Eigen::Vector3d& bbox_half_extent) {
  CAOA_CHECK(grid.dims == Eigen::Vector3i::Constant(kPoolVoxDim))
      << "the grid-to-model mapping is only known for the pool's " << kPoolVoxDim
      << "^3 grids, not " << grid.dims.transpose();
  const double longest = bbox_half_extent.maxCoeff();
  CAOA_CHECK(std::isfinite(longest) && longest > 0.0 && center.allFinite())
      << "degenerate model box: center " << center.transpose() << ", half extent "
      << bbox_half_extent.transpose();
  VoxModelFrame frame;
  frame.scale = longest / kPoolVoxHalfExtentVoxels;
  frame.offset = center - Eigen::Vector3d::Constant(kPoolVoxCenterIndex * frame.scale);
  return frame;
}

}  // namespace caoa
