#include "caoa/align/point_prep.h"

#include <algorithm>
#include <cmath>

#include "caoa/geometry/knn.h"
#include "caoa/geometry/sampling.h"
#include "caoa/util/check.h"
#include "caoa/util/random.h"

namespace caoa {

ObjectFrame ObjectFrame::FromPoints(const Points& object) {
  CAOA_CHECK(!object.empty()) << "object frame of an empty point set";
  ObjectFrame frame;
  frame.center = Centroid(object);
  frame.scale = Aabb::FromPoints(object).Extent().norm();
  CAOA_CHECK(std::isfinite(frame.scale) && frame.scale > 1e-6f)
      << "degenerate object box (diagonal " << frame.scale << ")";
  return frame;
}

Points ObjectFrame::ToFrame(const Points& points) const {
  Points out;
  out.reserve(points.size());
  const float inverse = 1.0f / scale;
  for (const Vector3f& p : points) out.push_back((p - center) * inverse);
  return out;
}

Pose9 ObjectFrame::PoseToFrame(const Pose9& scan_from_cad) const {
  return Pose9((scan_from_cad.translation - center.cast<double>()) / scale, scan_from_cad.rotation,
               scan_from_cad.scale / scale);
}

Pose9 ObjectFrame::PoseFromFrame(const Pose9& normalised_pose) const {
  return Pose9(normalised_pose.translation * scale + center.cast<double>(),
               normalised_pose.rotation, normalised_pose.scale * scale);
}

Points ResamplePoints(const Points& points, int count, uint64_t seed) {
  CAOA_CHECK(!points.empty()) << "resampling an empty point set";
  CAOA_CHECK_GT(count, 0);
  if (points.size() == static_cast<size_t>(count)) return points;
  Rng rng(seed);
  Points out;
  out.reserve(count);
  for (int index : ResampleIndices(points.size(), count, &rng)) out.push_back(points[index]);
  return out;
}

Points SampleMeshPoints(const TriangleMesh& mesh, int count, uint64_t seed) {
  CAOA_CHECK_GT(count, 0);
  Rng rng(seed);
  return SampleSurfaceUniform(mesh, static_cast<size_t>(count), &rng);
}

Points NormalizeToUnitBox(const Points& points) {
  CAOA_CHECK(!points.empty()) << "normalising an empty point set";
  const Aabb box = Aabb::FromPoints(points);
  const float diagonal = std::max(box.Extent().norm(), 1e-6f);
  const Vector3f center = box.Center();
  Points out;
  out.reserve(points.size());
  for (const Vector3f& p : points) out.push_back((p - center) / diagonal);
  return out;
}

Points RotatedAboutY(const Points& points, double angle_rad, const Vector3f& pivot) {
  const Eigen::Matrix3f rotation = RotationAboutY(angle_rad).toRotationMatrix().cast<float>();
  Points out;
  out.reserve(points.size());
  for (const Vector3f& p : points) out.push_back(rotation * (p - pivot) + pivot);
  return out;
}

Points CadFrameUprightInScanConvention(const Points& points) {
  Points out;
  out.reserve(points.size());
  for (const Vector3f& p : points) out.emplace_back(p.x(), -p.z(), p.y());
  return out;
}

Points RotatedAboutAxis(const Points& points, const Vector3f& axis, double angle_rad,
                        const Vector3f& pivot) {
  const Eigen::Matrix3f rotation =
      Eigen::AngleAxisf(static_cast<float>(angle_rad), axis.normalized()).toRotationMatrix();
  Points out;
  out.reserve(points.size());
  for (const Vector3f& p : points) out.push_back(rotation * (p - pivot) + pivot);
  return out;
}

void VoxelGridOptions::Check() const {
  CAOA_CHECK(resolution >= 8 && resolution <= 128) << "grid resolution " << resolution;
  CAOA_CHECK(half_extent > 0.0f) << "grid half extent " << half_extent;
}

int VoxelizeOccupancy(const Points& points, const VoxelGridOptions& options, float* grid) {
  const int r = options.resolution;
  std::fill(grid, grid + static_cast<size_t>(r) * r * r, 0.0f);
  const float cells_per_unit = r / (2.0f * options.half_extent);
  int occupied = 0;
  for (const Vector3f& p : points) {
    const Eigen::Array3f cell = ((p.array() + options.half_extent) * cells_per_unit).floor();
    if ((cell < 0.0f).any() || (cell >= static_cast<float>(r)).any()) continue;
    const size_t index = (static_cast<size_t>(cell.x()) * r + static_cast<size_t>(cell.y())) * r +
                         static_cast<size_t>(cell.z());
    if (grid[index] == 0.0f) ++occupied;
    grid[index] = 1.0f;
  }
  return occupied;
}

void PatchOptions::Check() const {
  CAOA_CHECK(num_patches >= 1 && patch_size >= 1) << num_patches << " patches of " << patch_size;
}

void GroupPatches(const Points& points, const PatchOptions& options, float* centers, float* local) {
  CAOA_CHECK_GE(points.size(), static_cast<size_t>(options.patch_size));
  std::vector<int> center_indices = FarthestPointSampleIndices(points, options.num_patches);
  // Fewer points than patches: repeat centres (only happens for tiny inputs).
  for (size_t i = 0; center_indices.size() < static_cast<size_t>(options.num_patches); ++i) {
    center_indices.push_back(center_indices[i]);
  }
  const KdTree tree(points);
  for (int g = 0; g < options.num_patches; ++g) {
    const Vector3f& center = points[center_indices[g]];
    for (int d = 0; d < 3; ++d) centers[3 * g + d] = center[d];
    const std::vector<int> neighbours = tree.KNearest(center, options.patch_size);
    for (int k = 0; k < options.patch_size; ++k) {
      const Vector3f offset = points[neighbours[k]] - center;
      float* out = local + (static_cast<size_t>(g) * options.patch_size + k) * 3;
      for (int d = 0; d < 3; ++d) out[d] = offset[d];
    }
  }
}

}  // namespace caoa
