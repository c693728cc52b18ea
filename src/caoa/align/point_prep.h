// Point-set preparation shared by the alignment networks (torch-free): the normalised object
// frame, fixed-size resampling, occupancy voxelisation (OCAM) and kNN patch grouping (SEM).
#pragma once

#include <cstdint>
#include <vector>

#include "caoa/geometry/pose.h"
#include "caoa/geometry/types.h"

namespace caoa {

// The normalised frame in which OCAM sees an object and expresses its pose:
//   p_normalised = (p_scan - center) / scale
// with `center` the centroid of the object's points (the paper's translation is an offset from
// it) and `scale` the diagonal of the points' axis-aligned box. CAD models are in the ShapeNet
// frame (box diagonal 1, centred at the origin), so in this frame a well-fitting CAD model has a
// scale near 1 per axis and a translation near 0: regression targets of order one.
struct ObjectFrame {
  Vector3f center = Vector3f::Zero();
  float scale = 1.0f;

  // Throws caoa::Error on an empty set or a degenerate (zero-size) box.
  static ObjectFrame FromPoints(const Points& object);
  Points ToFrame(const Points& points) const;
  // scan_from_cad expressed in the frame (t' = (t - c) / d, s' = s / d, R unchanged), and back.
  Pose9 PoseToFrame(const Pose9& scan_from_cad) const;
  Pose9 PoseFromFrame(const Pose9& normalised_pose) const;
};

// Exactly `count` points: all of them in order when the size matches, otherwise ResampleIndices
// with a generator seeded by `seed` (deterministic). Throws caoa::Error on an empty set.
Points ResamplePoints(const Points& points, int count, uint64_t seed);

// `count` uniform surface samples of a mesh, deterministic in `seed`.
Points SampleMeshPoints(const TriangleMesh& mesh, int count, uint64_t seed);

// Centres the points at the centre of their box and divides by its diagonal, keeping the
// orientation (SEM and retrieval inputs; symmetry is a property of the canonical orientation).
Points NormalizeToUnitBox(const Points& points);

// Up axes: raw ScanNet scans (and our simulated ones) are +Z up; ShapeNet / Scan2CAD CAD frames
// are +Y up. Heading augmentations must turn each point set about its own frame's up axis.
inline Vector3f ScanUpAxis() { return Vector3f::UnitZ(); }
inline Vector3f CadUpAxis() { return Vector3f::UnitY(); }
// A CAD-frame point set turned upright into the scan convention: the quarter turn about +X that
// takes CadUpAxis() to ScanUpAxis(), (x, y, z) -> (x, -z, y). What an object of a synthetic
// dataset (views of one model, CAD frame) becomes before retrieval, which sees scan objects.
Points CadFrameUprightInScanConvention(const Points& points);

// Rotates points about the +Y axis through `pivot`.
Points RotatedAboutY(const Points& points, double angle_rad, const Vector3f& pivot);
// Rotates points about a unit `axis` through `pivot`.
Points RotatedAboutAxis(const Points& points, const Vector3f& axis, double angle_rad,
                        const Vector3f& pivot);

struct VoxelGridOptions {
  int resolution = 32;       // Cells per side.
  float half_extent = 0.8f;  // The grid spans [-half_extent, half_extent]^3 (normalised units).
  void Check() const;
};
// Binary occupancy, written to `grid` (resolution^3 floats, z fastest: index (x*R + y)*R + z).
// Points outside the grid are dropped. Returns the number of occupied cells.
int VoxelizeOccupancy(const Points& points, const VoxelGridOptions& options, float* grid);

struct PatchOptions {
  int num_patches = 64;  // Patch centres chosen by farthest-point sampling.
  int patch_size = 16;   // kNN neighbours per centre (the centre included).
  void Check() const;
};
// Fills `centers` (num_patches x 3) and `local` (num_patches x patch_size x 3, neighbours minus
// their centre). Requires at least patch_size points.
void GroupPatches(const Points& points, const PatchOptions& options, float* centers, float* local);

}  // namespace caoa
