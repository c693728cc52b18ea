// Room structure removal for the built-in instance segmenter: the floor, the walls and the
// ceiling of a scan are found by constrained RANSAC plane fitting and every point within a margin
// of them is labelled structure, so that the remaining points are the room's objects.
//
// The scan frame is ScanNet's: metres, +Z up (the floor is roughly horizontal, walls roughly
// vertical). Plane fitting is our own seeded RANSAC rather than Open3D's SegmentPlane: the
// hypotheses are constrained to the orientation sought (a horizontal floor, vertical walls, with
// points whose normals agree), which SegmentPlane cannot do (it returns the largest plane of any
// orientation, a large table top as readily as the floor), and the result is bit-identical for a
// given seed whatever the thread count (SegmentPlane draws from Open3D's global generator inside
// an OpenMP loop).
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "caoa/geometry/types.h"

namespace caoa {

struct StructureOptions {
  // Inlier distance of the RANSAC plane hypotheses (metres).
  double plane_distance_m = 0.02;
  // Points within this distance of the floor, a wall or the ceiling are structure; objects keep
  // the points farther away (a chair loses the bottom 3 cm of its legs).
  double margin_m = 0.03;
  // Floor and ceiling normals within this angle of +Z; wall normals within this of horizontal.
  double max_floor_tilt_deg = 8.0;
  double max_wall_tilt_deg = 5.0;
  // A point supports a plane only if its normal is within this angle of the plane's normal.
  double normal_tolerance_deg = 30.0;
  int ransac_iterations = 300;
  // Hypotheses are scored on at most this many candidate points (a seeded subset).
  int ransac_sample_points = 6000;
  // Horizontal planes searched for the floor and the ceiling (largest first).
  int max_horizontal_planes = 5;
  // Vertical planes tried for the walls (accepted and rejected together).
  int max_vertical_planes = 24;
  // Planes supported by fewer normal-consistent inliers are not searched further.
  int min_plane_points = 150;
  // Among the horizontal planes, the floor is the lowest one with at least this share of the
  // largest one's inliers.
  double floor_min_share = 0.15;
  // A vertical plane is a wall when its inliers span at least this height (5th to 95th
  // percentile) and it has at least min_wall_points inliers: furniture fronts are lower (median
  // cabinet 0.87 m, bookshelf 1.21 m) while walls reach from the furniture to the ceiling.
  double min_wall_height_m = 1.5;
  int min_wall_points = 300;
  // Along a wall, 10 cm bins whose inliers span at least min_wall_bin_height_m belong to it;
  // gaps up to max_wall_gap_m between such bins (doors, furniture in front) are closed. Only
  // points within that extent are removed, so that the infinite plane of a wall does not cut
  // through the objects of an L-shaped room's other wing.
  double min_wall_bin_height_m = 0.3;
  double max_wall_gap_m = 1.2;
  // Within that extent less wall_end_trim_m at each end, the points behind a wall (farther than
  // the margin on its emptier side, points of any class) are at most this share of those in
  // front: walls bound the room, while the front of a tall cabinet has the rest of the cabinet
  // and the wall behind it (measured on the train world: at most 2% for walls, 20% to 140% for
  // fronts accepted by the height test).
  double max_behind_share = 0.05;
  // ... and the points in front (any class, within the same part of the extent) reach at least
  // this far from it (90th percentile): from inside a cabinet's front, the "room" is the
  // cabinet's own depth.
  double min_room_depth_m = 1.0;
  // Left out of those two tests at both ends of the extent (which reaches 5 cm past the wall's
  // last inliers): at the reflex corner of an L-shaped room the adjoining wall and the floor of
  // the other wing lie behind the plane just past the wall's end. With 0 (the first segmenter),
  // the two walls of an L-shaped room's notch failed the test and every object touching them was
  // merged with them into one cluster (on the val world, 31 clusters in 23 of the 100 rooms held
  // more than 1,500 vertices of no object; 5 in 3 rooms with 0.25).
  double wall_end_trim_m = 0.25;
  // The ceiling: a horizontal plane at least this far above the floor with min_ceiling_points
  // inliers; every point above it minus the margin is removed.
  double min_ceiling_height_m = 1.9;
  int min_ceiling_points = 800;
  uint64_t seed = 7;
  void Check() const;  // Throws InputError.
};

// Per-point classes.
enum class PointClass : uint8_t { kObject = 0, kFloor, kWall, kCeiling, kOutside };

// A plane n.x + d = 0 with |n| = 1.
struct Plane {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  double offset = 0.0;
  double SignedDistance(const Vector3f& p) const { return normal.dot(p.cast<double>()) + offset; }
};

struct StructureResult {
  std::vector<PointClass> point_class;  // One per input point.
  bool has_floor = false;
  Plane floor;               // Normal towards +Z: SignedDistance = height above the floor.
  std::vector<Plane> walls;  // Normals towards the room.
  bool has_ceiling = false;
  Plane ceiling;  // Normal towards +Z.
  // Height of `p` above the floor (the floor plane, or else the lowest point of the scan).
  double HeightAboveFloor(const Vector3f& p) const;
  double fallback_floor_z = 0.0;  // Used when has_floor is false.
  int CountObjectPoints() const;
};

// Labels the floor, walls, ceiling and the points outside the walls. `normals` as from
// EstimateNormals in geometry/normals.h (one per point). An empty input gives an empty result.
StructureResult RemoveStructure(const Points& points, const Points& normals,
                                const StructureOptions& options);

}  // namespace caoa
