// Scan2CAD's `.vox` distance fields (the CAD pool of shared/data/real/scan2cad_cads):
//   int32 dims[3]; float32 res; float32 grid2world[16] (column-major);
//   float32 distances[dims[0] * dims[1] * dims[2]] (x fastest, then y, then z);
//   optionally float32 probabilities[same count] (Scan2CAD's scan heatmaps; CAD files have none).
// Little-endian, nothing else before or after. The pool's CAD files are 32^3, res 1/14.
//
// The distances are unsigned in practice (a few enclosed voxels are negative; read |d|) and in
// the model's normalised unit, 1 = the longest half-extent of its box (`max(bbox)` of Scan2CAD).
// The stored grid2world is not the frame of the ShapeNet model: ModelFromVoxGrid below is (the
// mapping measured in shared/data/real/README.md).
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "caoa/geometry/types.h"

namespace caoa {

struct VoxGrid {
  Eigen::Vector3i dims = Eigen::Vector3i::Zero();
  float voxel_size = 0.0f;                                      // `res` as stored.
  Eigen::Matrix4f grid_to_world = Eigen::Matrix4f::Identity();  // As stored (not the model frame).
  std::vector<float> distances;                                 // x fastest; size = dims product.
  std::vector<float> probabilities;                             // Empty, or the size of distances.

  size_t NumVoxels() const { return distances.size(); }
  size_t Index(int x, int y, int z) const {
    return (static_cast<size_t>(z) * dims.y() + y) * dims.x() + x;
  }
  float At(int x, int y, int z) const { return distances[Index(x, y, z)]; }
};

// Largest grid side the reader accepts (Scan2CAD uses 32 for CADs, 64 and 128 for scans).
constexpr int kMaxVoxDim = 512;

// Reads / parses a `.vox` file. Throws InputError naming `path` on a short or long file, a
// dimension outside [1, kMaxVoxDim], a non-positive or non-finite voxel size, a non-finite
// matrix entry or distance (NaN, inf), with the byte offset where it applies.
VoxGrid ReadVox(const std::string& path);
VoxGrid ParseVox(const std::string& bytes, const std::string& path);
// Writes the same layout (atomically), probabilities when present.
void WriteVox(const std::string& path, const VoxGrid& grid);

// The pool's grid-to-model mapping (README of shared/data/real, verified on the 48 real meshes):
// voxel index (x, y, z) -> model_normalized point `center + max(bbox) * ((x, y, z) - 16) / 14`,
// i.e. the longest half-extent spans 14 voxels and the box centre is at index 16. Only measured
// for the pool's 32^3 grids; other sizes are refused (Error).
struct VoxModelFrame {
  double scale = 0.0;                                // Model units per voxel: max(bbox) / 14.
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();  // Model point of voxel index (0, 0, 0).
  Eigen::Matrix4d ModelFromGrid() const;
};
constexpr int kPoolVoxDim = 32;
constexpr double kPoolVoxHalfExtentVoxels = 14.0;
constexpr double kPoolVoxCenterIndex = 16.0;
// From the model's Scan2CAD box (`center`, half extent `bbox`, both CAD frame).
VoxModelFrame ModelFrameFromBox(const VoxGrid& grid, const Eigen::Vector3d& center,
                                const Eigen::Vector3d& bbox_half_extent);

}  // namespace caoa
