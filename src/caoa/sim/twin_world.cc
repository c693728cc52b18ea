#include "caoa/sim/twin_world.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <exception>
#include <set>
#include <sstream>

#include <Eigen/Geometry>

#include "caoa/geometry/primitives.h"
#include "caoa/io/json.h"
#include "caoa/io/ply.h"
#include "caoa/sim/world.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"
#include "caoa/util/logging.h"
#include "caoa/util/progress.h"
#include "caoa/util/random.h"
#include "caoa/util/shuffle.h"
#include "caoa/util/timer.h"

namespace caoa {
namespace {

constexpr char kS2cPrefix[] = "s2c_v2_completion_";

std::string RealS2cPath(const std::string& s2c_dir, const std::string& scan_id) {
  return JoinPaths(s2c_dir, kS2cPrefix + scan_id + ".json");
}
std::string OutS2cPath(const std::string& out_dir, const std::string& scan_id) {
  return JoinPaths(out_dir,
                   "s2c_completion/per_scene/" + std::string(kS2cPrefix) + scan_id + ".json");
}
std::string RecordPath(const std::string& out_dir, const std::string& scan_id) {
  return JoinPaths(out_dir, "twin_records/" + scan_id + ".json");
}

std::string MetaDir(const TwinWorldOptions& options) {
  if (!options.scannet_meta_dir.empty()) return options.scannet_meta_dir;
  return JoinPaths(Dirname(Dirname(options.s2c_dir)), "scannet/meta");
}

std::set<std::string> ReadIdList(const std::string& path) {
  CAOA_CHECK_INPUT(FileExists(path), path, "ScanNet split list not found (--scannet-meta)");
  std::istringstream in(ReadFileToString(path));
  std::set<std::string> ids;
  for (std::string line; std::getline(in, line);) {
    while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.pop_back();
    if (!line.empty()) ids.insert(line);
  }
  CAOA_CHECK_INPUT(!ids.empty(), path, "empty ScanNet split list");
  return ids;
}

// The raw ScanNet label of a model's instance: by synset for the kinds of the "other" group (the
// labels the real scene0000_00 gives its sink, microwave and guitar), else by caoa category (as
// the procedural rooms name them), else "object".
std::string LabelOfModel(const std::string& synset, const std::string& category) {
  static const std::map<std::string, std::string> kBySynset = {
      {"02828884", "bench"},    {"02876657", "bottle"},     {"02880940", "bowl"},
      {"02946921", "can"},      {"02954340", "hat"},        {"03046257", "clock"},
      {"03085013", "keyboard"}, {"03207941", "dishwasher"}, {"03325088", "sink"},
      {"03467517", "guitar"},   {"03593526", "vase"},       {"03642806", "laptop"},
      {"03691459", "speaker"},  {"03761084", "microwave"},  {"03790512", "bicycle"},
      {"03928116", "piano"},    {"03938244", "pillow"},     {"03991062", "plant"},
      {"04330267", "stove"},    {"04401088", "telephone"}};
  static const std::map<std::string, std::string> kByCategory = {{"chair", "chair"},
                                                                 {"table", "table"},
                                                                 {"sofa", "couch"},
                                                                 {"cabinet", "cabinet"},
                                                                 {"bookshelf", "bookshelf"},
                                                                 {"display", "tv"},
                                                                 {"trashbin", "trash can"},
                                                                 {"bathtub", "bathtub"},
                                                                 {"bed", "bed"},
                                                                 {"file_cabinet", "file cabinet"},
                                                                 {"lamp", "lamp"},
                                                                 {"box", "box"},
                                                                 {"bag", "bag"},
                                                                 {"printer", "printer"},
                                                                 {"washer", "washing machine"}};
  if (const auto it = kBySynset.find(synset); it != kBySynset.end()) return it->second;
  const auto it = kByCategory.find(category);
  return it == kByCategory.end() ? "object" : it->second;
}

Vector3f PaletteColor(Rng* rng) {
  static const Vector3f kPalette[] = {
      {0.55f, 0.40f, 0.25f}, {0.35f, 0.25f, 0.18f}, {0.70f, 0.60f, 0.45f}, {0.25f, 0.25f, 0.28f},
      {0.60f, 0.60f, 0.62f}, {0.20f, 0.30f, 0.45f}, {0.50f, 0.20f, 0.20f}, {0.85f, 0.85f, 0.80f},
      {0.30f, 0.45f, 0.30f}, {0.10f, 0.10f, 0.10f}};
  return kPalette[rng->UniformInt(0, 9)] * static_cast<float>(rng->Uniform(0.9, 1.1));
}

Eigen::Matrix4d RotationZ4(double yaw) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.topLeftCorner<3, 3>() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return m;
}

// The 8 corners of a CAD model's box mapped by `frame_from_cad`.
std::array<Eigen::Vector3d, 8> BoxCorners(const Eigen::Matrix4d& frame_from_cad,
                                          const Eigen::Vector3d& center,
                                          const Eigen::Vector3d& half) {
  std::array<Eigen::Vector3d, 8> corners;
  for (int k = 0; k < 8; ++k) {
    const Eigen::Vector3d local(k & 1 ? half.x() : -half.x(), k & 2 ? half.y() : -half.y(),
                                k & 4 ? half.z() : -half.z());
    corners[k] = (frame_from_cad * (center + local).homogeneous()).head<3>();
  }
  return corners;
}

// An object's extent in the room frame: footprint as an oriented rectangle and its heights.
struct Footprint {
  Eigen::Vector2d center;
  double yaw = 0;
  Eigen::Vector2d half;
  double z_min = 0, z_max = 0;
  std::array<Eigen::Vector2d, 4> Corners() const {
    const Eigen::Vector2d ax(std::cos(yaw), std::sin(yaw)), ay(-std::sin(yaw), std::cos(yaw));
    return {center - half.x() * ax - half.y() * ay, center + half.x() * ax - half.y() * ay,
            center + half.x() * ax + half.y() * ay, center - half.x() * ax + half.y() * ay};
  }
};

// Separating-axis test of two oriented rectangles (overlap deeper than -margin) whose height
// ranges overlap.
bool Overlap(const Footprint& a, const Footprint& b, double margin) {
  if (a.z_max <= b.z_min || b.z_max <= a.z_min) return false;
  const auto ca = a.Corners(), cb = b.Corners();
  for (const Footprint* f : {&a, &b}) {
    for (double yaw : {f->yaw, f->yaw + M_PI / 2}) {
      const Eigen::Vector2d axis(std::cos(yaw), std::sin(yaw));
      double amin = 1e30, amax = -1e30, bmin = 1e30, bmax = -1e30;
      for (const auto& p : ca)
        amin = std::min(amin, p.dot(axis)), amax = std::max(amax, p.dot(axis));
      for (const auto& p : cb)
        bmin = std::min(bmin, p.dot(axis)), bmax = std::max(bmax, p.dot(axis));
      if (amax + margin <= bmin || bmax + margin <= amin) return false;
    }
  }
  return true;
}

// The footprint of an object from its corners (a model's tilted box: the box of its corners in
// the frame of its own yaw).
Footprint FootprintOfModel(const Eigen::Matrix4d& room_from_cad, const CadModel& model) {
  const auto corners = BoxCorners(room_from_cad, model.bbox_center.cast<double>(),
                                  model.bbox_half_extent.cast<double>());
  const Eigen::Vector3d x_axis = room_from_cad.topLeftCorner<3, 3>().col(0);
  Footprint f;
  f.yaw = std::atan2(x_axis.y(), x_axis.x());
  const Eigen::Vector2d ax(std::cos(f.yaw), std::sin(f.yaw)), ay(-std::sin(f.yaw), std::cos(f.yaw));
  Eigen::Vector2d lo(1e30, 1e30), hi(-1e30, -1e30);
  f.z_min = 1e30;
  f.z_max = -1e30;
  for (const Eigen::Vector3d& c : corners) {
    const Eigen::Vector2d local(c.head<2>().dot(ax), c.head<2>().dot(ay));
    lo = lo.cwiseMin(local);
    hi = hi.cwiseMax(local);
    f.z_min = std::min(f.z_min, c.z());
    f.z_max = std::max(f.z_max, c.z());
  }
  const Eigen::Vector2d mid = 0.5 * (lo + hi);
  f.center = mid.x() * ax + mid.y() * ay;
  f.half = 0.5 * (hi - lo);
  return f;
}

// Parts of [lo, hi] not covered by `blocked` intervals, at least `min_length` long.
std::vector<std::pair<double, double>> FreeIntervals(std::vector<std::pair<double, double>> blocked,
                                                     double lo, double hi, double min_length) {
  std::sort(blocked.begin(), blocked.end());
  std::vector<std::pair<double, double>> free;
  double cursor = lo;
  for (const auto& [a, b] : blocked) {
    if (a - cursor >= min_length) free.emplace_back(cursor, std::min(a, hi));
    cursor = std::max(cursor, b);
    if (cursor >= hi) break;
  }
  if (hi - cursor >= min_length) free.emplace_back(cursor, hi);
  return free;
}

// Along-wall intervals blocked by objects within `reach_m` of the wall (taller than `min_top_m`).
std::vector<std::pair<double, double>> BlockedAlongWall(const Wall& wall,
                                                        const std::vector<Footprint>& objects,
                                                        double reach_m, double min_top_m) {
  const Eigen::Vector2d dir = (wall.to - wall.from).normalized();
  std::vector<std::pair<double, double>> blocked;
  for (const Footprint& f : objects) {
    if (f.z_max < min_top_m) continue;
    double along_lo = 1e30, along_hi = -1e30, distance = 1e30;
    for (const Eigen::Vector2d& c : f.Corners()) {
      along_lo = std::min(along_lo, (c - wall.from).dot(dir));
      along_hi = std::max(along_hi, (c - wall.from).dot(dir));
      distance = std::min(distance, (c - wall.from).dot(wall.inward_normal));
    }
    if (distance < reach_m) blocked.emplace_back(along_lo - 0.05, along_hi + 0.05);
  }
  return blocked;
}

void AddOpenings(const TwinWorldOptions& options, const std::vector<Footprint>& objects, Rng* rng,
                 RoomLayout* room) {
  // One door where no object stands within 0.8 m of the wall, windows above the low furniture.
  std::vector<std::pair<int, std::pair<double, double>>> door_places;
  for (size_t w = 0; w < room->walls.size(); ++w) {
    const Wall& wall = room->walls[w];
    for (const auto& interval : FreeIntervals(BlockedAlongWall(wall, objects, 0.8, -1.0), 0.15,
                                              wall.Length() - 0.15, 1.0)) {
      door_places.emplace_back(static_cast<int>(w), interval);
    }
  }
  int door_wall = -1;
  if (!door_places.empty()) {
    const auto& [w, interval] =
        door_places[rng->UniformInt(0, static_cast<int>(door_places.size()) - 1)];
    const double start = rng->Uniform(interval.first, interval.second - 0.9);
    room->walls[w].openings.push_back({start, start + 0.9, 0.0, 2.05, true});
    door_wall = w;
  }
  for (size_t w = 0; w < room->walls.size(); ++w) {
    if (static_cast<int>(w) == door_wall || !rng->Bernoulli(options.window_probability)) continue;
    Wall& wall = room->walls[w];
    const double bottom = rng->Uniform(0.8, 1.0);
    const auto free =
        FreeIntervals(BlockedAlongWall(wall, objects, 0.5, bottom), 0.3, wall.Length() - 0.3, 1.0);
    if (free.empty()) continue;
    const auto& interval = free[rng->UniformInt(0, static_cast<int>(free.size()) - 1)];
    const double width = rng->Uniform(0.9, std::min(2.0, interval.second - interval.first));
    const double start = rng->Uniform(interval.first, interval.second - width);
    const double top = std::min(rng->Uniform(2.0, 2.2), room->wall_height_m - 0.1);
    if (top > bottom + 0.5) wall.openings.push_back({start, start + width, bottom, top, false});
  }
}

bool InsideRoom(const RoomLayout& room, const Footprint& f) {
  for (const Eigen::Vector2d& c : f.Corners()) {
    if (c.x() < room.interior.min.x() || c.y() < room.interior.min.y() ||
        c.x() > room.interior.max.x() || c.y() > room.interior.max.y()) {
      return false;
    }
  }
  return f.z_max < room.wall_height_m;
}

// Keeps a 0.8 m deep zone in front of each door free.
std::vector<Footprint> DoorZones(const RoomLayout& room) {
  std::vector<Footprint> zones;
  for (const Wall& wall : room.walls) {
    const Eigen::Vector2d dir = (wall.to - wall.from).normalized();
    for (const WallOpening& o : wall.openings) {
      if (!o.is_door) continue;
      const Eigen::Vector2d mid = wall.from + dir * (0.5 * (o.start_m + o.end_m));
      zones.push_back({mid + wall.inward_normal * 0.4, std::atan2(dir.y(), dir.x()),
                       Eigen::Vector2d(0.5 * (o.end_m - o.start_m), 0.4), 0.0, 2.1});
    }
  }
  return zones;
}

const std::set<std::string>& SupportCategories() {
  static const std::set<std::string> kSupports = {"table",        "cabinet", "bookshelf",
                                                  "file_cabinet", "bed",     "sofa"};
  return kSupports;
}

void AddClutter(const TwinWorldOptions& options, int count, std::vector<Footprint>* footprints,
                Rng* rng, TwinLayout* layout) {
  RoomLayout& room = layout->room;
  const std::vector<Footprint> doors = DoorZones(room);
  const auto& shapes = TwinClutterShapes();
  std::vector<int> supports;
  for (int i = 0; i < layout->num_models; ++i) {
    const Footprint& f = (*footprints)[i];
    if (SupportCategories().count(layout->models[i].category) && f.z_max > 0.3 && f.z_max < 1.3 &&
        f.half.minCoeff() > 0.1) {
      supports.push_back(i);
    }
  }
  for (int k = 0; k < count; ++k) {
    const TwinClutterShape* shape = nullptr;
    Eigen::Vector3d size;
    bool small = false, on_support = false;
    for (int attempt = 0; attempt < options.clutter.max_attempts; ++attempt) {
      // A new shape every 10 attempts: a tight room may have no place for the first one.
      if (attempt % 10 == 0) {
        shape = &shapes[rng->UniformInt(0, static_cast<int>(shapes.size()) - 1)];
        const double j = options.clutter.size_jitter;
        size = Eigen::Vector3d(shape->long_m, shape->short_m, shape->height_m) *
               rng->Uniform(1 - j, 1 + j);
        small = size.z() <= 0.6 && size.x() <= 1.0;
        on_support = small && !supports.empty() && rng->Bernoulli(options.clutter.on_support_share);
      }
      Footprint f;
      f.half = 0.5 * size.head<2>();
      int support = -1;
      if (on_support) {
        support = supports[rng->UniformInt(0, static_cast<int>(supports.size()) - 1)];
        const Footprint& s = (*footprints)[support];
        f.yaw = s.yaw + (rng->Bernoulli(0.5) ? 0.0 : M_PI / 2) + rng->Uniform(-0.3, 0.3);
        const Eigen::Vector2d ax(std::cos(s.yaw), std::sin(s.yaw)),
            ay(-std::sin(s.yaw), std::cos(s.yaw));
        const double rx = std::max(0.0, s.half.x() - f.half.norm());
        const double ry = std::max(0.0, s.half.y() - f.half.norm());
        f.center = s.center + rng->Uniform(-rx, rx) * ax + rng->Uniform(-ry, ry) * ay;
        const std::string& category = layout->models[support].category;
        // A sofa's or bed's top is its back or headboard: clutter lies on the seat.
        f.z_min = category == "sofa" || category == "bed" ? s.z_min + 0.55 * (s.z_max - s.z_min)
                                                          : s.z_max + 0.002;
      } else if (!small || rng->Bernoulli(0.5)) {
        // Against a wall, its long side along it.
        double total = 0;
        for (const Wall& w : room.walls) total += w.Length();
        double u = rng->Uniform() * total;
        const Wall* wall = &room.walls.back();
        for (const Wall& w : room.walls) {
          if ((u -= w.Length()) <= 0) {
            wall = &w;
            break;
          }
        }
        const Eigen::Vector2d dir = (wall->to - wall->from).normalized();
        const double t =
            rng->Uniform(f.half.x(), std::max(f.half.x() + 1e-3, wall->Length() - f.half.x()));
        f.yaw = std::atan2(dir.y(), dir.x());
        f.center = wall->from + dir * t + wall->inward_normal * (f.half.y() + 0.02);
        f.z_min = 0.0;
      } else {
        f.yaw = rng->Uniform(0, M_PI);
        f.center = Eigen::Vector2d(rng->Uniform(room.interior.min.x(), room.interior.max.x()),
                                   rng->Uniform(room.interior.min.y(), room.interior.max.y()));
        f.z_min = 0.0;
      }
      f.z_max = f.z_min + size.z();
      if (!InsideRoom(room, f)) continue;
      bool free = true;
      for (size_t i = 0; i < footprints->size() && free; ++i) {
        if (static_cast<int>(i) != support) free = !Overlap(f, (*footprints)[i], 0.01);
      }
      for (const Footprint& door : doors) free = free && !Overlap(f, door, 0.0);
      if (!free) continue;
      PlacedObject object;
      object.annotated = false;
      object.label = shape->label;
      object.color = PaletteColor(rng);
      object.support_index = support;
      const std::string label = shape->label;
      TriangleMesh mesh =
          label == "trashcan" || label == "laundry basket"
              ? MakeCylinderZ(Vector3f::Zero(), static_cast<float>(0.25 * (size.x() + size.y())),
                              static_cast<float>(size.z()), 16)
              : MakeBox(Vector3f(-f.half.x(), -f.half.y(), 0),
                        Vector3f(f.half.x(), f.half.y(), size.z()));
      Eigen::Matrix4d pose = RotationZ4(f.yaw);
      pose.topRightCorner<3, 1>() = Eigen::Vector3d(f.center.x(), f.center.y(), f.z_min);
      TransformMesh(pose, &mesh);
      object.clutter_mesh = std::move(mesh);
      object.clutter_box.center =
          Eigen::Vector3d(f.center.x(), f.center.y(), f.z_min + size.z() / 2);
      object.clutter_box.yaw = f.yaw;
      object.clutter_box.half_extent = 0.5 * size;
      room.objects.push_back(std::move(object));
      footprints->push_back(f);
      break;
    }
  }
}

// The scanned object's placement, deviated from the annotated one about the bottom centre of its
// box: turned about the vertical, shifted horizontally, scaled per CAD axis.
Eigen::Matrix4d DeviatedPlacement(const Eigen::Matrix4d& room_from_cad, const CadModel& model,
                                  const TwinDeviationOptions& deviation, Rng* rng) {
  const Eigen::Vector3d bottom_cad =
      model.bbox_center.cast<double>() - Eigen::Vector3d(0, model.bbox_half_extent.y(), 0);
  Eigen::Matrix4d scale = Eigen::Matrix4d::Identity();
  for (int axis = 0; axis < 3; ++axis) {
    scale(axis, axis) = std::exp(rng->Normal(0.0, deviation.scale_sigma));
  }
  Eigen::Matrix4d to_bottom = Eigen::Matrix4d::Identity(),
                  from_bottom = Eigen::Matrix4d::Identity();
  to_bottom.topRightCorner<3, 1>() = bottom_cad;
  from_bottom.topRightCorner<3, 1>() = -bottom_cad;
  const Eigen::Vector3d bottom_room = (room_from_cad * bottom_cad.homogeneous()).head<3>();
  Eigen::Matrix4d about = Eigen::Matrix4d::Identity(), back = Eigen::Matrix4d::Identity();
  about.topRightCorner<3, 1>() = bottom_room;
  back.topRightCorner<3, 1>() = -bottom_room;
  Eigen::Matrix4d shift = RotationZ4(rng->Normal(0.0, deviation.yaw_sigma_deg * M_PI / 180));
  shift(0, 3) = rng->Normal(0.0, deviation.translation_sigma_m);
  shift(1, 3) = rng->Normal(0.0, deviation.translation_sigma_m);
  return about * shift * back * room_from_cad * to_bottom * scale * from_bottom;
}

bool IsStuff(const std::string& label) { return DefaultStuffLabels().count(label) > 0; }

Json RecordJson(const TwinScanSummary& s) {
  Json json = {{"scan_id", s.scan_id}};
  if (!s.skip_reason.empty()) {
    json["skipped"] = s.skip_reason;
    return json;
  }
  json["models"] = s.models;
  json["clutter"] = s.clutter;
  json["clutter_planned"] = s.clutter_planned;
  json["similar_models"] = s.similar_models;
  json["ids_needed"] = s.ids_needed;
  json["vertices"] = s.vertices;
  json["segments"] = s.segments;
  json["groups"] = s.groups;
  json["empty_groups"] = s.empty_groups;
  json["room_width_m"] = s.room_width_m;
  json["room_depth_m"] = s.room_depth_m;
  return json;
}

void WriteTwinScene(const std::string& out_dir, const TwinWorldOptions& options,
                    const TwinScene& scene) {
  const std::string& id = scene.layout.scan_id;
  const std::string dir = JoinPaths(out_dir, "scans/" + id);
  CreateDirectories(dir);
  CreateDirectories(JoinPaths(out_dir, "s2c_completion/per_scene"));
  const ScanNetPaths paths = ScanNetPaths::ForScene(dir, id);
  PlyWriteOptions ply;
  ply.comment = "caoa twin scan of " + id;
  WritePlyMesh(paths.mesh, scene.scan.mesh, {}, ply);
  WriteSegmentation(paths.segs, scene.segmentation);
  WriteAggregation(paths.aggregation, scene.aggregation);
  WriteSceneMeta(paths.meta, scene.meta);
  WriteFileAtomic(OutS2cPath(out_dir, id), ReadFileToString(RealS2cPath(options.s2c_dir, id)));
}

}  // namespace

const std::vector<TwinClutterShape>& TwinClutterShapes() {
  // scene0000_00's 21 segGroups without an S2C model, other than door and window
  // (scripts/twin_clutter_rate.py, docs/twin-world.md).
  static const std::vector<TwinClutterShape> kShapes = {
      {"counter", 2.53, 0.51, 1.21},      {"counter", 1.84, 0.62, 0.29},
      {"shower", 1.18, 0.94, 1.82},       {"curtain", 3.86, 0.44, 2.16},
      {"curtain", 1.99, 0.20, 1.28},      {"desk", 1.28, 0.67, 1.04},
      {"bookshelf", 4.47, 1.32, 2.34},    {"scale", 0.37, 0.34, 0.04},
      {"trashcan", 0.52, 0.20, 0.27},     {"pillow", 0.92, 0.41, 0.40},
      {"clock", 0.33, 0.03, 0.41},        {"backpack", 0.46, 0.31, 0.46},
      {"table", 0.93, 0.49, 0.08},        {"cabinet", 0.95, 0.12, 0.66},
      {"cabinet", 1.69, 0.11, 1.02},      {"towel", 1.53, 1.28, 1.20},
      {"toaster oven", 0.72, 0.46, 0.60}, {"laundry basket", 0.51, 0.43, 0.54},
      {"tissue box", 0.45, 0.35, 0.41},   {"dishrack", 0.64, 0.39, 0.47},
      {"toaster", 0.27, 0.19, 0.17}};
  return kShapes;
}

void TwinClutterOptions::Check() const {
  CAOA_CHECK_INPUT(per_model >= 0 && per_model <= 10, "clutter.per_model", "must be in [0, 10]");
  CAOA_CHECK_INPUT(on_support_share >= 0 && on_support_share <= 1, "clutter.on_support_share",
                   "must be in [0, 1]");
  CAOA_CHECK_INPUT(size_jitter >= 0 && size_jitter < 1, "clutter.size_jitter", "must be in [0, 1)");
  CAOA_CHECK_INPUT(max_attempts >= 1, "clutter.max_attempts", "must be >= 1");
}

TwinDeviationOptions TwinDeviationOptions::Off() {
  TwinDeviationOptions off;
  off.similar_model_share = 0.0;
  off.surface_sigma_m = 0.0;
  return off;
}

void TwinDeviationOptions::Check() const {
  CAOA_CHECK_INPUT(translation_sigma_m >= 0 && translation_sigma_m < 1, "deviation.translation",
                   "must be in [0, 1) m");
  CAOA_CHECK_INPUT(yaw_sigma_deg >= 0 && yaw_sigma_deg < 90, "deviation.yaw",
                   "must be in [0, 90) deg");
  CAOA_CHECK_INPUT(scale_sigma >= 0 && scale_sigma < 1, "deviation.scale", "must be in [0, 1)");
  CAOA_CHECK_INPUT(similar_model_share >= 0 && similar_model_share <= 1,
                   "deviation.similar-model-share", "must be in [0, 1]");
  CAOA_CHECK_INPUT(similar_model_candidates >= 1, "deviation.similar-model-candidates",
                   "must be >= 1");
  CAOA_CHECK_INPUT(surface_sigma_m >= 0 && surface_sigma_m < 0.5, "deviation.surface-sigma",
                   "must be in [0, 0.5) m");
  CAOA_CHECK_INPUT(surface_wavelength_m > 0 && surface_waves >= 1, "deviation.surface-wavelength",
                   "wavelength must be > 0 and waves >= 1");
}

ScanOptions TwinScanDefaults() {
  ScanOptions scan;
  scan.output_vertex_spacing_m = 0.035;
  scan.camera_height_min_m = 1.35;
  scan.camera_height_max_m = 1.65;
  return scan;
}

TwinWorldOptions::TwinWorldOptions() : scan(TwinScanDefaults()) {}

void TwinWorldOptions::Check() const {
  CAOA_CHECK_INPUT(dry_run || !out_dir.empty(), "--out", "an output folder is required");
  CAOA_CHECK_INPUT(!library_dir.empty(), "--library", "the CAD library of the layouts is required");
  CAOA_CHECK_INPUT(DirectoryExists(library_dir), library_dir, "--library: folder not found");
  CAOA_CHECK_INPUT(!s2c_dir.empty(), "--s2c",
                   "the real S2C-Completion per-scene folder is required");
  CAOA_CHECK_INPUT(DirectoryExists(s2c_dir), s2c_dir, "--s2c: folder not found");
  CAOA_CHECK_INPUT(object_segment_share > 0 && object_segment_share <= 1, "--object-segment-share",
                   "must be in (0, 1]");
  CAOA_CHECK_INPUT(split == "train" || split == "val" || split == "all", "--split",
                   "must be train, val or all");
  CAOA_CHECK_INPUT(wall_padding_m >= 0 && wall_padding_m < 2, "wall_padding_m",
                   "must be in [0, 2)");
  CAOA_CHECK_INPUT(min_room_side_m > 0 && max_room_side_m > min_room_side_m, "max_room_side_m",
                   "must exceed min_room_side_m > 0");
  CAOA_CHECK_INPUT(ceiling_height_m > 1, "ceiling_height_m", "must exceed 1 m");
  CAOA_CHECK_INPUT(ceiling_probability >= 0 && ceiling_probability <= 1, "ceiling_probability",
                   "must be in [0, 1]");
  CAOA_CHECK_INPUT(window_probability >= 0 && window_probability <= 1, "window_probability",
                   "must be in [0, 1]");
  CAOA_CHECK_INPUT(frames_per_m2 > 0 && min_frames >= 1 && max_frames >= min_frames, "frames",
                   "need frames_per_m2 > 0 and 1 <= min_frames <= max_frames");
  clutter.Check();
  deviation.Check();
  scan.Check();
}

std::vector<std::string> SelectTwinScans(const TwinWorldOptions& options) {
  std::vector<std::string> ids;
  if (!options.scans.empty()) {
    for (const std::string& id : options.scans) {
      CAOA_CHECK_INPUT(FileExists(RealS2cPath(options.s2c_dir, id)),
                       RealS2cPath(options.s2c_dir, id), "--scans: no S2C file for scan " << id);
      ids.push_back(id);
    }
  } else {
    std::set<std::string> wanted;
    if (options.split != "all") {
      wanted = ReadIdList(JoinPaths(MetaDir(options), "scannetv2_" + options.split + ".txt"));
    }
    const std::string prefix = kS2cPrefix;
    for (const std::string& path : ListFiles(options.s2c_dir, ".json")) {
      const std::string name = Basename(path);
      if (name.rfind(prefix, 0) != 0) continue;
      const std::string id = name.substr(prefix.size(), name.size() - prefix.size() - 5);
      if (options.split == "all" || wanted.count(id)) ids.push_back(id);
    }
  }
  std::sort(ids.begin(), ids.end());
  ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
  return ids;
}

// The models scanned in place of the annotated ones (TwinDeviationOptions::similar_model_share):
// its own generator, so that every other draw stays as it is.
void ChooseSimilarModels(const std::map<std::string, CadLibraryEntry>& index,
                         const TwinDeviationOptions& deviation, uint64_t seed, TwinLayout* layout) {
  const size_t n = layout->models.size();
  layout->scanned_obj_paths.assign(n, "");
  layout->scanned_box_half.assign(n, Vector3f::Zero());
  layout->scanned_box_center.assign(n, Vector3f::Zero());
  if (deviation.similar_model_share <= 0.0) return;
  Rng rng(seed);
  for (size_t i = 0; i < n; ++i) {
    if (!rng.Bernoulli(deviation.similar_model_share)) continue;
    const CadModel& model = layout->models[i];
    const Vector3f proportions = model.bbox_half_extent.normalized();
    std::vector<std::pair<float, const CadLibraryEntry*>> ranked;
    for (const auto& [key, entry] : index) {
      if (entry.synset != model.synset || entry.model_id == model.model_id || !entry.has_box ||
          !(entry.bbox_half_extent.minCoeff() > 0.0f)) {
        continue;
      }
      ranked.emplace_back((entry.bbox_half_extent.normalized() - proportions).norm(), &entry);
    }
    if (ranked.empty()) continue;
    const size_t keep = std::min(
        ranked.size(), static_cast<size_t>(std::max(1, deviation.similar_model_candidates)));
    std::partial_sort(
        ranked.begin(), ranked.begin() + keep, ranked.end(), [](const auto& a, const auto& b) {
          return a.first < b.first || (a.first == b.first && a.second->Key() < b.second->Key());
        });
    const CadLibraryEntry& chosen = *ranked[rng.UniformInt(0, static_cast<int>(keep) - 1)].second;
    layout->scanned_obj_paths[i] = chosen.obj_path;
    layout->scanned_box_half[i] = chosen.bbox_half_extent;
    layout->scanned_box_center[i] = chosen.bbox_center;
    ++layout->similar_models;
  }
}

TwinLayout BuildTwinLayout(const std::string& s2c_path,
                           const std::map<std::string, CadLibraryEntry>& index,
                           const TwinWorldOptions& options, uint64_t seed) {
  TwinLayout layout;
  layout.scan_id = Stem(s2c_path).substr(std::string(kS2cPrefix).size());
  try {
    layout.real = ReadS2cScene(s2c_path);
  } catch (const std::exception& e) {
    layout.skip_reason = "unreadable S2C file";
    return layout;
  }
  const ScanAnnotation& real = layout.real;
  if (real.aligned_models.empty()) {
    layout.skip_reason = "no models";
    return layout;
  }
  auto finite_pose = [](const Pose9& p) {
    return p.translation.allFinite() && p.rotation.coeffs().allFinite() && p.scale.allFinite();
  };
  bool finite = finite_pose(real.world_from_scan);
  bool degenerate = real.world_from_scan.scale.cwiseAbs().minCoeff() < 1e-6;
  for (const AlignedModel& m : real.aligned_models) {
    finite = finite && finite_pose(m.world_from_cad) && m.bbox.allFinite() && m.center.allFinite();
    degenerate =
        degenerate || m.world_from_cad.scale.cwiseAbs().maxCoeff() < 1e-3 || m.bbox.maxCoeff() <= 0;
  }
  if (!finite) {
    layout.skip_reason = "non-finite pose";
    return layout;
  }
  if (degenerate) {
    layout.skip_reason = "degenerate scale";
    return layout;
  }
  // The models in the raw scan frame.
  const Eigen::Matrix4d raw_from_world = real.world_from_scan.InverseMatrix();
  std::vector<Eigen::Matrix4d> raw_from_cad;
  for (const AlignedModel& m : real.aligned_models) {
    const auto it = index.find(m.Key());
    if (it == index.end()) {
      layout.skip_reason = "missing library model";
      return layout;
    }
    CadModel model;
    model.synset = it->second.synset;
    model.model_id = it->second.model_id;
    model.category = it->second.category;
    model.variant = it->second.variant;
    layout.model_obj_paths.push_back(it->second.obj_path);
    model.symmetry = m.sym;
    model.split = it->second.split;
    model.bbox_half_extent = m.bbox.cast<float>();
    model.bbox_center = m.center.cast<float>();
    layout.models.push_back(std::move(model));
    raw_from_cad.push_back(raw_from_world * m.world_from_cad.Matrix());
    layout.ids_needed = std::max(layout.ids_needed, m.scannet_instance_id + 1);
  }
  layout.num_models = static_cast<int>(layout.models.size());
  ChooseSimilarModels(index, options.deviation, DeriveSeed(seed, "similar models"), &layout);

  // The room's axes: the dominant horizontal direction of the models' box axes (modulo 90
  // degrees), weighted by footprint size.
  double sum_sin = 0, sum_cos = 0;
  for (size_t i = 0; i < raw_from_cad.size(); ++i) {
    const Eigen::Matrix3d linear = raw_from_cad[i].topLeftCorner<3, 3>();
    const Eigen::Vector3d half = real.aligned_models[i].bbox;
    for (int axis : {0, 2}) {
      const Eigen::Vector3d dir = linear.col(axis);
      const double horizontal = dir.head<2>().norm();
      if (horizontal < 1e-9) continue;
      const double angle = std::atan2(dir.y(), dir.x());
      const double weight =
          horizontal * half.x() * half.z() * linear.col(0).norm() * linear.col(2).norm();
      sum_sin += weight * std::sin(4 * angle);
      sum_cos += weight * std::cos(4 * angle);
    }
  }
  const double theta = std::atan2(sum_sin, sum_cos) / 4;
  const Eigen::Matrix4d rotated_from_raw = RotationZ4(-theta);
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e30), hi = Eigen::Vector3d::Constant(-1e30);
  for (size_t i = 0; i < raw_from_cad.size(); ++i) {
    for (const Eigen::Vector3d& c :
         BoxCorners(rotated_from_raw * raw_from_cad[i], real.aligned_models[i].center,
                    real.aligned_models[i].bbox)) {
      lo = lo.cwiseMin(c);
      hi = hi.cwiseMax(c);
    }
  }
  for (int axis = 0; axis < 2; ++axis) {
    lo[axis] -= options.wall_padding_m;
    hi[axis] += options.wall_padding_m;
    const double grow = 0.5 * std::max(0.0, options.min_room_side_m - (hi[axis] - lo[axis]));
    lo[axis] -= grow;
    hi[axis] += grow;
  }
  const Eigen::Vector3d extent = hi - lo;
  if (extent.head<2>().maxCoeff() > options.max_room_side_m) {
    layout.skip_reason = "room too large";
    return layout;
  }
  // raw = Rz(theta) * (room + lo): the room's corner at the origin, the floor at z = 0.
  Eigen::Matrix4d shift = Eigen::Matrix4d::Identity();
  shift.topRightCorner<3, 1>() = lo;
  layout.raw_from_room = RotationZ4(theta) * shift;
  const Eigen::Matrix4d room_from_raw = layout.raw_from_room.inverse();

  Rng rng(seed);
  RoomLayout& room = layout.room;
  room.room_type = "twin";
  const double width = extent.x(), depth = extent.y();
  room.wall_height_m = std::max(options.ceiling_height_m, extent.z() + 0.1);
  room.outline = {{0, 0}, {width, 0}, {width, depth}, {0, depth}};
  room.interior = Aabb();
  room.interior.Extend(Vector3f(0, 0, 0));
  room.interior.Extend(Vector3f(static_cast<float>(width), static_cast<float>(depth),
                                static_cast<float>(room.wall_height_m)));
  for (size_t i = 0; i < room.outline.size(); ++i) {
    Wall wall;
    wall.from = room.outline[i];
    wall.to = room.outline[(i + 1) % room.outline.size()];
    const Eigen::Vector2d dir = (wall.to - wall.from).normalized();
    wall.inward_normal = Eigen::Vector2d(-dir.y(), dir.x());
    room.walls.push_back(wall);
  }
  room.has_ceiling = rng.Bernoulli(options.ceiling_probability);
  // Its own generator, so that the deviation leaves every other draw as it is.
  Rng deviation_rng(DeriveSeed(seed, "deviation"));
  std::vector<Footprint> footprints;
  for (int i = 0; i < layout.num_models; ++i) {
    PlacedObject object;
    object.library_index = i;
    object.annotated = true;
    object.label = LabelOfModel(layout.models[i].synset, layout.models[i].category);
    object.color = PaletteColor(&rng);
    if (layout.models[i].category == "display") object.color = Vector3f(0.08f, 0.08f, 0.09f);
    object.room_from_cad = room_from_raw * raw_from_cad[i];
    if (options.deviation.MovesPlacement()) {
      object.room_from_cad = DeviatedPlacement(object.room_from_cad, layout.models[i],
                                               options.deviation, &deviation_rng);
    }
    footprints.push_back(FootprintOfModel(object.room_from_cad, layout.models[i]));
    room.objects.push_back(std::move(object));
  }
  AddOpenings(options, footprints, &rng, &room);
  int with_id = 0;
  for (const AlignedModel& m : real.aligned_models) with_id += m.scannet_instance_id >= 0;
  // At the measured rate, and at least as many as the real file's ids skip (instances that
  // precede a model's in the real numbering and have no model).
  layout.clutter_planned =
      std::max(static_cast<int>(std::lround(options.clutter.per_model * layout.num_models)),
               layout.ids_needed - with_id);
  AddClutter(options, layout.clutter_planned, &footprints, &rng, &layout);
  return layout;
}

// Bends the mesh (CAD frame, placed by `room_from_cad`) by a smooth random displacement field of
// `sigma` metres per axis in the room's metric frame (TwinDeviationOptions::surface_sigma_m).
void BendSurface(const Eigen::Matrix4d& room_from_cad, const TwinDeviationOptions& deviation,
                 Rng* rng, TriangleMesh* mesh) {
  const Eigen::Matrix3d linear = room_from_cad.topLeftCorner<3, 3>();
  const Eigen::Vector3d metres_per_unit(linear.col(0).norm(), linear.col(1).norm(),
                                        linear.col(2).norm());
  // A flat model (a real annotation with a zero scale on one axis) stays as it is: bending it
  // would turn its collapsed faces into slivers that closest-point queries cannot handle.
  if (metres_per_unit.minCoeff() < 1e-4) return;
  struct Wave {
    Eigen::Vector3d k, amplitude;
    double phase;
  };
  std::vector<Wave> waves(static_cast<size_t>(deviation.surface_waves));
  // Each wave's amplitude gives the sum the wanted variance: a sine of random phase has variance
  // a^2 / 2 per axis, so a = sigma sqrt(2 / n).
  const double amplitude = deviation.surface_sigma_m * std::sqrt(2.0 / waves.size());
  for (Wave& wave : waves) {
    Eigen::Vector3d direction(rng->Normal(0, 1), rng->Normal(0, 1), rng->Normal(0, 1));
    direction.normalize();
    const double wavelength = deviation.surface_wavelength_m * std::exp(rng->Uniform(-0.5, 0.5));
    wave.k = 2.0 * M_PI / wavelength * direction;
    wave.amplitude =
        Eigen::Vector3d(rng->Normal(0, 1), rng->Normal(0, 1), rng->Normal(0, 1)) * amplitude;
    wave.phase = rng->Uniform(0.0, 2.0 * M_PI);
  }
  for (Vector3f& v : mesh->vertices) {
    const Eigen::Vector3d metric = v.cast<double>().cwiseProduct(metres_per_unit);
    Eigen::Vector3d offset = Eigen::Vector3d::Zero();
    for (const Wave& wave : waves)
      offset += wave.amplitude * std::sin(wave.k.dot(metric) + wave.phase);
    v += offset.cwiseQuotient(metres_per_unit).cast<float>();
  }
}

TwinScene SimulateTwinScene(TwinLayout layout, const TwinWorldOptions& options, uint64_t seed) {
  CAOA_CHECK(layout.skip_reason.empty()) << layout.scan_id << ": " << layout.skip_reason;
  for (size_t i = 0; i < layout.models.size(); ++i) {
    CadModel& model = layout.models[i];
    CadLibraryEntry entry;
    entry.synset = model.synset;
    entry.model_id = model.model_id;
    entry.obj_path = layout.model_obj_paths[i];
    const Vector3f half = model.bbox_half_extent, center = model.bbox_center;
    if (i < layout.scanned_obj_paths.size() && !layout.scanned_obj_paths[i].empty()) {
      // A similar model stretched from its box into the annotated one.
      entry.obj_path = layout.scanned_obj_paths[i];
      model.mesh = LoadCadModel(entry).mesh;
      const Vector3f from_half = layout.scanned_box_half[i];
      const Vector3f from_center = layout.scanned_box_center[i];
      for (Vector3f& v : model.mesh.vertices) {
        v = center + (v - from_center).cwiseProduct(half).cwiseQuotient(from_half);
      }
    } else {
      model.mesh = LoadCadModel(entry).mesh;
    }
    if (options.deviation.surface_sigma_m > 0.0) {
      Rng bend_rng(DeriveSeed(seed, "bend", i));
      BendSurface(layout.room.objects[i].room_from_cad, options.deviation, &bend_rng, &model.mesh);
    }
    // The real file's box (the pool meshes share it: docs/real-cad-pool.md).
    model.bbox_half_extent = half;
    model.bbox_center = center;
  }
  TwinScene scene;
  scene.layout = std::move(layout);
  const TwinLayout& twin = scene.layout;
  Rng rng(DeriveSeed(seed, "scan"));
  scene.geometry = BuildSceneGeometry(twin.room, twin.models);
  ScanOptions scan_options = options.scan;
  const double area = twin.room.interior.Extent().x() * twin.room.interior.Extent().y();
  scan_options.num_frames = std::clamp(static_cast<int>(std::lround(options.frames_per_m2 * area)),
                                       options.min_frames, options.max_frames);
  scene.scan = ScanScene(scene.geometry, scan_options, &rng);
  // ScanNet's segments ignore object borders.
  scene.scan.seg_indices = SegmentMesh(scene.scan.mesh, {}, scan_options.segment_threshold,
                                       scan_options.segment_min_vertices);
  TransformMesh(twin.raw_from_room, &scene.scan.mesh);
  for (Eigen::Matrix4d& pose : scene.scan.camera_poses) pose = twin.raw_from_room * pose;
  for (Eigen::Matrix4d& pose : scene.scan.true_camera_poses) pose = twin.raw_from_room * pose;

  // Each segment belongs to the majority ground-truth instance of its vertices (-1: none), or to
  // the object (not structure) holding the most of them when it holds at least
  // object_segment_share: ScanNet's annotators paint an object by clicking the segments that show
  // it, so a segment of floor or wall with a chair leg in it goes with the chair.
  const int num_instances = static_cast<int>(scene.geometry.instance_labels.size());
  std::map<int, std::map<int, int>> votes;
  for (size_t v = 0; v < scene.scan.seg_indices.size(); ++v) {
    ++votes[scene.scan.seg_indices[v]][scene.scan.vertex_instance[v]];
  }
  std::vector<std::vector<int>> segments_of(num_instances);
  for (const auto& [segment, counts] : votes) {
    int best = -1, best_count = -1, best_object = -1, best_object_count = 0, total = 0;
    for (const auto& [instance, count] : counts) {
      total += count;
      if (count > best_count) best = instance, best_count = count;
      if (instance >= 0 && !scene.geometry.instance_is_structure[instance] &&
          count > best_object_count) {
        best_object = instance, best_object_count = count;
      }
    }
    if (best_object >= 0 && options.object_segment_share < 1.0 &&
        best_object_count >= options.object_segment_share * total) {
      best = best_object;
    }
    if (best >= 0) segments_of[best].push_back(segment);
  }
  // The S2C numbering: model m with id k must be the k-th non-stuff group.
  const int num_models = twin.num_models;
  std::vector<int> slot(std::max(twin.ids_needed, 0), -2);  // -2 free, else an instance.
  std::vector<bool> placed(num_instances, false);
  for (int m = 0; m < num_models; ++m) {
    const int k = twin.real.aligned_models[m].scannet_instance_id;
    if (k >= 0 && slot[k] == -2) {
      slot[k] = m;
      placed[m] = true;
    }
  }
  std::vector<int> fillers;  // Observed non-stuff instances without a slot, shuffled.
  for (int i = 0; i < num_instances; ++i) {
    if (!placed[i] && !IsStuff(scene.geometry.instance_labels[i]) && !segments_of[i].empty()) {
      fillers.push_back(i);
    }
  }
  Shuffle(&fillers, &rng);
  size_t next_filler = 0;
  for (int& s : slot) {
    if (s == -2 && next_filler < fillers.size()) s = fillers[next_filler++];
  }
  std::vector<int> sequence = slot;  // Remaining -2: an unlabelled empty group keeps the numbering.
  for (; next_filler < fillers.size(); ++next_filler) sequence.push_back(fillers[next_filler]);
  // Stuff groups (walls, floor) at random places: they do not count in the S2C numbering.
  for (int i = 0; i < num_instances; ++i) {
    if (IsStuff(scene.geometry.instance_labels[i]) && !segments_of[i].empty()) {
      sequence.insert(sequence.begin() + rng.UniformInt(0, static_cast<int>(sequence.size())), i);
    }
  }
  scene.aggregation.scene_id = twin.scan_id;
  scene.model_instance.resize(num_models);
  scene.model_group.assign(num_models, -1);
  std::vector<int> group_of_instance(num_instances, -1);
  for (size_t g = 0; g < sequence.size(); ++g) {
    SegGroup group;
    group.id = group.object_id = static_cast<int>(g);
    const int instance = sequence[g];
    group.label = instance >= 0 ? scene.geometry.instance_labels[instance] : "object";
    if (instance >= 0) {
      group.segments = segments_of[instance];
      group_of_instance[instance] = static_cast<int>(g);
    }
    if (group.segments.empty()) ++scene.empty_groups;
    scene.aggregation.seg_groups.push_back(std::move(group));
  }
  for (int m = 0; m < num_models; ++m) {
    scene.model_instance[m] = m;
    const int k = twin.real.aligned_models[m].scannet_instance_id;
    if (k >= 0) scene.model_group[m] = group_of_instance[slot[k]];
  }
  scene.segmentation.scene_id = twin.scan_id;
  scene.segmentation.seg_indices = scene.scan.seg_indices;
  scene.meta.depth_width = scan_options.intrinsics.width;
  scene.meta.depth_height = scan_options.intrinsics.height;
  scene.meta.fx_depth = scan_options.intrinsics.fx;
  scene.meta.fy_depth = scan_options.intrinsics.fy;
  scene.meta.mx_depth = scan_options.intrinsics.cx;
  scene.meta.my_depth = scan_options.intrinsics.cy;
  scene.meta.scene_type = "twin";
  scene.meta.axis_alignment = twin.raw_from_room.inverse();
  scene.meta.values["numDepthFrames"] = std::to_string(scene.scan.camera_poses.size());
  return scene;
}

TwinWorldReport GenerateTwinWorld(const TwinWorldOptions& options) {
  options.Check();
  const std::vector<std::string> ids = SelectTwinScans(options);
  CAOA_CHECK_INPUT(!ids.empty(), options.s2c_dir,
                   "no S2C scans selected (split " << options.split << ")");
  std::map<std::string, CadLibraryEntry> index;
  for (CadLibraryEntry& entry : ListCadLibrary(options.library_dir)) {
    index.emplace(entry.Key(), std::move(entry));
  }
  CAOA_CHECK_INPUT(!index.empty(), options.library_dir, "--library: no CAD models");
  if (!options.dry_run) {
    CreateDirectories(options.out_dir);
    CreateDirectories(JoinPaths(options.out_dir, "twin_records"));
  }
  std::vector<std::string> mine;
  for (size_t k = 0; k < ids.size(); ++k) {
    if (options.shard.Owns(k)) mine.push_back(ids[k]);
  }
  TwinWorldReport report;
  Json dry = Json::array();
  Progress progress(std::string("twin ") + (options.dry_run ? "layouts " : "") +
                        (options.scans.empty() ? options.split : "scans"),
                    mine.size());
  for (const std::string& id : mine) {
    TwinScanSummary summary;
    summary.scan_id = id;
    if (!options.dry_run && options.resume && FileExists(RecordPath(options.out_dir, id))) {
      const Json record = ReadJsonFile(RecordPath(options.out_dir, id));
      summary.kept = true;
      if (record.contains("skipped")) summary.skip_reason = record["skipped"].get<std::string>();
      if (!summary.skip_reason.empty()) ++report.skip_counts[summary.skip_reason];
      report.scans.push_back(summary);
      progress.Advance(1, id + " (done before, kept)");
      continue;
    }
    Timer timer;
    const std::clock_t cpu_start = std::clock();
    const uint64_t seed = DeriveSeed(options.seed, "twin:" + id);
    TwinLayout layout = BuildTwinLayout(RealS2cPath(options.s2c_dir, id), index, options, seed);
    summary.skip_reason = layout.skip_reason;
    summary.models = layout.num_models;
    summary.clutter = static_cast<int>(layout.room.objects.size()) - layout.num_models;
    summary.clutter_planned = layout.clutter_planned;
    summary.ids_needed = layout.ids_needed;
    summary.similar_models = layout.similar_models;
    summary.room_width_m = layout.room.interior.Extent().x();
    summary.room_depth_m = layout.room.interior.Extent().y();
    if (!options.dry_run) {
      std::remove(RecordPath(options.out_dir, id).c_str());
      std::remove(OutS2cPath(options.out_dir, id).c_str());
      if (summary.skip_reason.empty()) {
        try {
          const TwinScene scene = SimulateTwinScene(std::move(layout), options, seed);
          WriteTwinScene(options.out_dir, options, scene);
          summary.vertices = static_cast<int>(scene.scan.mesh.NumVertices());
          summary.segments = static_cast<int>(
              std::set<int>(scene.scan.seg_indices.begin(), scene.scan.seg_indices.end()).size());
          summary.groups = static_cast<int>(scene.aggregation.seg_groups.size());
          summary.empty_groups = scene.empty_groups;
        } catch (const std::exception& e) {
          LOG(WARNING) << "twin " << id << " skipped: " << e.what();
          summary.skip_reason = "scan failed";
          std::remove(OutS2cPath(options.out_dir, id).c_str());
        }
      }
      WriteJsonFile(RecordPath(options.out_dir, id), RecordJson(summary));
    } else {
      Json row = RecordJson(summary);
      dry.push_back(row);
    }
    summary.seconds = timer.ElapsedSeconds();
    summary.cpu_seconds = static_cast<double>(std::clock() - cpu_start) / CLOCKS_PER_SEC;
    if (!summary.skip_reason.empty()) ++report.skip_counts[summary.skip_reason];
    report.scans.push_back(summary);
    progress.Advance(1, summary.skip_reason.empty()
                            ? StrCat(id, " ", summary.models, " models ", summary.clutter,
                                     " clutter ", summary.vertices, " vertices")
                            : id + " skipped: " + summary.skip_reason);
  }
  progress.Finish();
  if (options.dry_run) {
    if (!options.out_dir.empty()) {
      CreateDirectories(options.out_dir);
      Json counts = Json::object();
      for (const auto& [reason, count] : report.skip_counts) counts[reason] = count;
      WriteJsonFile(JoinPaths(options.out_dir, options.shard.FileName("twin_dry_run", "json")),
                    Json{{"scans", mine.size()}, {"skip_counts", counts}, {"layouts", dry}});
    }
    return report;
  }
  // Finalise once every scan of every shard has its record.
  std::map<std::string, int> all_skips;
  int built = 0;
  for (const std::string& id : ids) {
    if (!FileExists(RecordPath(options.out_dir, id))) return report;
    const Json record = ReadJsonFile(RecordPath(options.out_dir, id));
    if (record.contains("skipped")) {
      ++all_skips[record["skipped"].get<std::string>()];
    } else {
      ++built;
    }
  }
  report.finalized = true;
  if (built > 0) report.finalized_scans = FinalizeWorld(options.out_dir);
  Json counts = Json::object();
  for (const auto& [reason, count] : all_skips) counts[reason] = count;
  WriteJsonFile(JoinPaths(options.out_dir, "world.json"),
                Json{{"name", "twin"},
                     {"split", options.scans.empty() ? options.split : "scans"},
                     {"seed", options.seed},
                     {"library", options.library_dir},
                     {"s2c", options.s2c_dir},
                     {"scans", ids.size()},
                     {"built", built},
                     {"skip_counts", counts},
                     {"clutter_per_model", options.clutter.per_model},
                     {"deviation",
                      {{"translation_sigma_m", options.deviation.translation_sigma_m},
                       {"yaw_sigma_deg", options.deviation.yaw_sigma_deg},
                       {"scale_sigma", options.deviation.scale_sigma},
                       {"similar_model_share", options.deviation.similar_model_share},
                       {"similar_model_candidates", options.deviation.similar_model_candidates}}},
                     {"object_segment_share", options.object_segment_share},
                     {"surface_sigma_m", options.deviation.surface_sigma_m},
                     {"surface_wavelength_m", options.deviation.surface_wavelength_m},
                     {"surface_waves", options.deviation.surface_waves},
                     {"vertex_spacing_m", options.scan.output_vertex_spacing_m},
                     {"tsdf_voxel_m", options.scan.tsdf_voxel_m}});
  return report;
}

}  // namespace caoa
