// Procedural rooms and furniture layouts for the simulated world.
//
// A room (rectangular or L-shaped, walls with door and window openings, floor, optional ceiling)
// is furnished by room type (bedroom, office, living room, conference room, bathroom, kitchen),
// with furniture against walls, chairs around tables, objects on tables and cabinets, and small
// unannotated clutter on tables and the floor. Object counts, the category mix and object sizes
// are calibrated on the real S2C-Completion annotation (see room.cc for the numbers and sources).
//
// Frames: the room frame is metres, +Z up, floor at z = 0, walls axis-aligned. A CAD model (Y up,
// back towards +Z) is placed by room_from_cad = T * R_tilt * Rz(yaw) * Rx(90 deg) * S, so that its
// up axis becomes +Z and, at yaw 0, its front faces +Y.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "caoa/geometry/pose.h"
#include "caoa/sim/cad_generator.h"
#include "caoa/sim/scanner.h"
#include "caoa/util/random.h"

namespace caoa {

struct RoomOptions {
  // Share of rooms that are L-shaped (a rectangle minus one corner rectangle).
  double l_shape_probability = 0.25;
  double ceiling_probability = 0.3;     // ScanNet scans rarely capture the ceiling.
  double wall_height_min_m = 2.4;
  double wall_height_max_m = 3.0;
  double max_tilt_deg = 1.5;            // Small tilts of furniture (uneven floors, annotation).
  double clutter_per_object = 0.6;      // Unannotated small objects per annotated one.
  // Scale spread of objects around their category's real median extent.
  double size_jitter = 1.0;             // Multiplies CadCategory::extent_spread.
  // When > 0, the number of annotated objects is fixed instead of drawn from the real
  // distribution (median 8, 90% <= 18, at most 40).
  int fixed_object_count = 0;
  double collision_margin_m = 0.03;
  void Check() const;
};

// A wall segment of the room outline, with its openings (doors, windows).
struct WallOpening {
  double start_m = 0, end_m = 0;       // Along the wall, from its first corner.
  double bottom_m = 0, top_m = 0;      // Heights.
  bool is_door = false;
};

struct Wall {
  Eigen::Vector2d from, to;            // Corners in the room frame (counter-clockwise outline).
  Eigen::Vector2d inward_normal;       // Unit normal pointing into the room.
  std::vector<WallOpening> openings;
  double Length() const { return (to - from).norm(); }
};

// The scan-frame oriented box of an object: centre, yaw and half extents (x, y footprint; z up).
struct OrientedBox {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  double yaw = 0.0;
  Eigen::Vector3d half_extent = Eigen::Vector3d::Zero();
};

struct PlacedObject {
  int library_index = -1;   // Into the library passed to GenerateRoomLayout.
  bool annotated = true;    // false: clutter (a ScanNet instance without a CAD annotation).
  std::string label;        // Raw ScanNet label ("chair", "office chair", "trash can", "books").
  Eigen::Matrix4d room_from_cad = Eigen::Matrix4d::Identity();
  Vector3f color = Vector3f::Constant(0.5f);
  // Clutter is generated here (boxes and cylinders), not taken from the library.
  TriangleMesh clutter_mesh;  // Room frame; only for annotated == false.
  OrientedBox clutter_box;    // Its oriented box (room frame).
  int support_index = -1;     // Object this one stands on (a table, a cabinet), or -1.
};

struct RoomLayout {
  std::string room_type;    // "bedroom", "office", ... (ScanNet sceneType-like).
  std::vector<Eigen::Vector2d> outline;  // Counter-clockwise floor polygon.
  std::vector<Wall> walls;
  double wall_height_m = 2.6;
  bool has_ceiling = false;
  std::vector<PlacedObject> objects;
  Aabb interior;            // Bounding box of the interior.
};

// Lays out one room with furniture drawn from `library` (the models of one split).
RoomLayout GenerateRoomLayout(const std::vector<CadModel>& library, const RoomOptions& options,
                              Rng* rng);

// The layout as one triangle mesh with per-face instance ids and colours (room frame): one
// instance per wall segment ("wall"), the floor ("floor"), the ceiling ("ceiling") and every
// object. Instance i < objects.size() is object i; structure follows.
SceneGeometry BuildSceneGeometry(const RoomLayout& layout, const std::vector<CadModel>& library);

// True when the two objects' (tilt-free) oriented boxes overlap by more than `margin_m`.
bool ObjectsInterpenetrate(const RoomLayout& layout, const std::vector<CadModel>& library, int a,
                           int b, double margin_m = 0.0);

OrientedBox ObjectBox(const PlacedObject& object, const std::vector<CadModel>& library);

}  // namespace caoa
