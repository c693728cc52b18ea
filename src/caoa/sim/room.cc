#include "caoa/sim/room.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "caoa/geometry/primitives.h"
#include "caoa/util/check.h"

namespace caoa {
namespace {

constexpr double kDegree = M_PI / 180.0;

// Objects per scene in the real S2C-Completion annotation (1,505 scans): the value at quantiles
// 0, 0.1, ..., 0.9, 0.95, 0.99, 1 (computed with python over shared/data/real/s2c_completion).
const double kObjectCountQuantiles[][2] = {{0.0, 1},  {0.1, 3},   {0.2, 4},   {0.3, 5},  {0.4, 7},
                                           {0.5, 8},  {0.6, 10},  {0.7, 12},  {0.8, 14}, {0.9, 18},
                                           {0.95, 21}, {0.99, 30}, {1.0, 40}};

int SampleObjectCount(Rng* rng) {
  const double u = rng->Uniform();
  const size_t n = sizeof(kObjectCountQuantiles) / sizeof(kObjectCountQuantiles[0]);
  for (size_t i = 1; i < n; ++i) {
    if (u <= kObjectCountQuantiles[i][0]) {
      const double t = (u - kObjectCountQuantiles[i - 1][0]) /
                       (kObjectCountQuantiles[i][0] - kObjectCountQuantiles[i - 1][0]);
      return static_cast<int>(std::lround(kObjectCountQuantiles[i - 1][1] +
                                          t * (kObjectCountQuantiles[i][1] -
                                               kObjectCountQuantiles[i - 1][1])));
    }
  }
  return 40;
}

// Category weights per room type. The mix over room types reproduces the real class shares
// (chair 33%, table 18%, other 13%, cabinet 10%, trash bin 7%, bookshelf 6%, display 5%,
// sofa 4%, bathtub 3%); `caoa simulate` prints the simulated shares beside the real ones.
struct RoomType {
  const char* name;
  double weight;            // Share of rooms.
  int min_count_bias;       // Large rooms (conference) favour large object counts.
  std::vector<std::pair<const char*, double>> categories;
};

const std::vector<RoomType>& RoomTypes() {
  static const std::vector<RoomType> kTypes = {
      {"Bedroom / Hotel", 0.22, 0,
       {{"bed", 1.0}, {"cabinet", 1.2}, {"chair", 1.0}, {"table", 0.8}, {"lamp", 0.5},
        {"trashbin", 0.6}, {"display", 0.5}, {"bookshelf", 0.4}, {"bag", 0.3}, {"box", 0.3},
        {"sofa", 0.2}}},
      {"Office", 0.24, 0,
       {{"chair", 3.2}, {"table", 1.6}, {"display", 1.0}, {"cabinet", 0.8}, {"file_cabinet", 0.5},
        {"trashbin", 0.8}, {"bookshelf", 0.6}, {"printer", 0.3}, {"box", 0.3}, {"bag", 0.2}}},
      {"Living room / Lounge", 0.18, 0,
       {{"sofa", 1.2}, {"table", 1.2}, {"chair", 1.6}, {"display", 0.5}, {"bookshelf", 0.7},
        {"cabinet", 0.6}, {"lamp", 0.4}, {"trashbin", 0.4}, {"box", 0.2}}},
      {"Conference Room", 0.10, 8,
       {{"chair", 6.0}, {"table", 1.2}, {"display", 0.4}, {"trashbin", 0.3}, {"cabinet", 0.3}}},
      {"Bathroom", 0.14, 0,
       {{"bathtub", 1.0}, {"cabinet", 0.8}, {"trashbin", 1.0}, {"box", 0.3}, {"washer", 0.2}}},
      {"Kitchen", 0.12, 0,
       {{"cabinet", 2.0}, {"table", 1.0}, {"chair", 1.6}, {"trashbin", 0.8}, {"washer", 0.3},
        {"display", 0.1}, {"box", 0.2}}},
  };
  return kTypes;
}

const RoomType& SampleRoomType(int object_count, Rng* rng) {
  double total = 0;
  std::vector<double> weights;
  for (const RoomType& type : RoomTypes()) {
    // Conference rooms hold many chairs: make them likely only for large counts.
    const double w = type.min_count_bias > 0 && object_count < type.min_count_bias
                         ? 0.1 * type.weight
                         : type.weight;
    weights.push_back(w);
    total += w;
  }
  double u = rng->Uniform() * total;
  for (size_t i = 0; i < weights.size(); ++i) {
    if ((u -= weights[i]) <= 0) return RoomTypes()[i];
  }
  return RoomTypes().back();
}

std::string SampleLabel(const std::string& category, Rng* rng) {
  static const std::map<std::string, std::vector<const char*>> kLabels = {
      {"chair", {"chair", "chair", "office chair", "armchair"}},
      {"table", {"table", "table", "desk", "coffee table"}},
      {"sofa", {"couch", "sofa"}},
      {"cabinet", {"cabinet", "cabinet", "kitchen cabinet", "dresser", "nightstand"}},
      {"bookshelf", {"bookshelf", "shelf"}},
      {"display", {"tv", "monitor"}},
      {"trashbin", {"trash can", "trash can", "recycling bin"}},
      {"bathtub", {"bathtub"}},
      {"bed", {"bed"}},
      {"file_cabinet", {"file cabinet"}},
      {"lamp", {"lamp"}},
      {"box", {"box"}},
      {"bag", {"bag", "backpack"}},
      {"printer", {"printer"}},
      {"washer", {"washing machine"}},
  };
  const auto it = kLabels.find(category);
  if (it == kLabels.end()) return category;
  return it->second[rng->UniformInt(0, static_cast<int>(it->second.size()) - 1)];
}

Vector3f SampleColor(const std::string& category, Rng* rng) {
  // Muted furniture colours: wood, greys, fabrics.
  static const Vector3f kPalette[] = {{0.55f, 0.40f, 0.25f}, {0.35f, 0.25f, 0.18f},
                                      {0.70f, 0.60f, 0.45f}, {0.25f, 0.25f, 0.28f},
                                      {0.60f, 0.60f, 0.62f}, {0.20f, 0.30f, 0.45f},
                                      {0.50f, 0.20f, 0.20f}, {0.85f, 0.85f, 0.80f},
                                      {0.30f, 0.45f, 0.30f}, {0.10f, 0.10f, 0.10f}};
  Vector3f c = kPalette[rng->UniformInt(0, 9)];
  if (category == "display" || category == "printer") c = Vector3f(0.08f, 0.08f, 0.09f);
  const float jitter = static_cast<float>(rng->Uniform(0.9, 1.1));
  return (c * jitter).cwiseMin(Vector3f::Ones());
}

Eigen::Matrix4d RotationZ4(double yaw) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.topLeftCorner<3, 3>() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return m;
}

// CAD (Y up, front -Z) to room (Z up, front +Y at yaw 0): a +90 degree turn about X.
Eigen::Matrix4d RoomFromCadAxes() {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.topLeftCorner<3, 3>() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()).toRotationMatrix();
  return m;
}

// --- 2D footprint geometry --------------------------------------------------------------------

struct Footprint {
  Eigen::Vector2d center;
  double yaw;
  Eigen::Vector2d half;  // Half extents along the object's local x and y.
  double z_min, z_max;

  std::array<Eigen::Vector2d, 4> Corners() const {
    const Eigen::Vector2d ax(std::cos(yaw), std::sin(yaw));
    const Eigen::Vector2d ay(-std::sin(yaw), std::cos(yaw));
    return {center + ax * half.x() + ay * half.y(), center - ax * half.x() + ay * half.y(),
            center - ax * half.x() - ay * half.y(), center + ax * half.x() - ay * half.y()};
  }
};

// Separating-axis test of two oriented rectangles shrunk by `margin`, and their height ranges.
bool FootprintsOverlap(const Footprint& a, const Footprint& b, double margin) {
  if (a.z_max <= b.z_min + margin || b.z_max <= a.z_min + margin) return false;
  const auto ca = a.Corners();
  const auto cb = b.Corners();
  for (const Footprint* f : {&a, &b}) {
    for (int k = 0; k < 2; ++k) {
      const Eigen::Vector2d axis = k == 0 ? Eigen::Vector2d(std::cos(f->yaw), std::sin(f->yaw))
                                          : Eigen::Vector2d(-std::sin(f->yaw), std::cos(f->yaw));
      double a_min = 1e9, a_max = -1e9, b_min = 1e9, b_max = -1e9;
      for (const auto& p : ca) {
        a_min = std::min(a_min, p.dot(axis));
        a_max = std::max(a_max, p.dot(axis));
      }
      for (const auto& p : cb) {
        b_min = std::min(b_min, p.dot(axis));
        b_max = std::max(b_max, p.dot(axis));
      }
      if (a_max <= b_min + margin || b_max <= a_min + margin) return false;
    }
  }
  return true;
}

bool PointInPolygon(const std::vector<Eigen::Vector2d>& polygon, const Eigen::Vector2d& p) {
  bool inside = false;
  for (size_t i = 0, j = polygon.size() - 1; i < polygon.size(); j = i++) {
    const Eigen::Vector2d& a = polygon[i];
    const Eigen::Vector2d& b = polygon[j];
    if ((a.y() > p.y()) != (b.y() > p.y()) &&
        p.x() < (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x()) {
      inside = !inside;
    }
  }
  return inside;
}

// Inside the room outline with `margin` to every wall, and no outline corner inside the
// footprint (the reflex corner of an L-shaped room).
bool FootprintInsideRoom(const RoomLayout& room, const Footprint& f, double margin) {
  Footprint grown = f;
  grown.half.array() += margin;
  for (const auto& corner : grown.Corners()) {
    if (!PointInPolygon(room.outline, corner)) return false;
  }
  const Eigen::Vector2d ax(std::cos(f.yaw), std::sin(f.yaw));
  const Eigen::Vector2d ay(-std::sin(f.yaw), std::cos(f.yaw));
  for (const auto& v : room.outline) {
    const Eigen::Vector2d d = v - f.center;
    if (std::abs(d.dot(ax)) < grown.half.x() && std::abs(d.dot(ay)) < grown.half.y()) return false;
  }
  return true;
}

// --- Layout construction ----------------------------------------------------------------------

struct Candidate {
  int library_index;
  Eigen::Vector3d scale;       // CAD -> room per-axis scale.
  Eigen::Vector3d size;        // Scaled extents: width (CAD x), height (CAD y), depth (CAD z).
};

class LayoutBuilder {
 public:
  LayoutBuilder(const std::vector<CadModel>& library, const RoomOptions& options, Rng* rng,
                RoomLayout* room)
      : library_(library), options_(options), rng_(rng), room_(room) {
    for (size_t i = 0; i < library.size(); ++i) by_category_[library[i].category].push_back(i);
  }

  bool HasCategory(const std::string& category) const {
    return by_category_.count(category) > 0;
  }

  // A random model of the category, scaled to a realistic size.
  Candidate Pick(const std::string& category) {
    const std::vector<int>& models = by_category_.at(category);
    Candidate c;
    c.library_index = models[rng_->UniformInt(0, static_cast<int>(models.size()) - 1)];
    const CadModel& model = library_[c.library_index];
    const CadCategory& info = FindCadCategory(category);
    const Eigen::Vector3d extent = 2.0 * model.bbox_half_extent.cast<double>();
    // One shared factor keeps the model's designed proportions: the geometric mean of the ratios
    // to the category's median real extent, jittered.
    double log_ratio = 0;
    for (int k = 0; k < 3; ++k) log_ratio += std::log(info.median_extent_m[k] / extent[k]);
    const double spread = options_.size_jitter * info.extent_spread.mean();
    const double uniform = std::exp(log_ratio / 3 + spread * std::clamp(rng_->Normal(), -2.0, 2.0));
    for (int k = 0; k < 3; ++k) c.scale[k] = uniform * (1.0 + 0.03 * rng_->Normal());
    if (model.symmetry == Symmetry::kRotate4 || model.symmetry == Symmetry::kRotateInf) {
      c.scale.z() = c.scale.x();  // Keep the up-axis symmetry of the shape.
    }
    c.size = c.scale.cwiseProduct(extent);
    return c;
  }

  // Places `c` with its footprint centre at `center` (room frame), yaw, bottom at `base_z`.
  // Returns the object index, or -1 if it collides or leaves the room.
  int TryPlace(const Candidate& c, const std::string& category, const Eigen::Vector2d& center,
               double yaw, double base_z, int support = -1) {
    Footprint f{center, yaw, Eigen::Vector2d(c.size.x() / 2, c.size.z() / 2), base_z,
                base_z + c.size.y()};
    if (!FootprintInsideRoom(*room_, f, 0.01)) return -1;
    if (f.z_max > room_->wall_height_m - 0.05) return -1;
    for (size_t i = 0; i < footprints_.size(); ++i) {
      if (static_cast<int>(i) == support) continue;
      if (FootprintsOverlap(f, footprints_[i], -options_.collision_margin_m)) return -1;
    }
    if (BlocksDoor(f)) return -1;
    PlacedObject object;
    object.library_index = c.library_index;
    object.label = SampleLabel(category, rng_);
    object.color = SampleColor(category, rng_);
    object.support_index = support;
    const CadModel& model = library_[c.library_index];
    // Translation puts the CAD box centre at the footprint centre, at mid height.
    const Eigen::Vector3d box_center = model.bbox_center.cast<double>();
    Eigen::Matrix4d scale = Eigen::Matrix4d::Identity();
    scale.topLeftCorner<3, 3>() = c.scale.asDiagonal();
    const double tilt = options_.max_tilt_deg * kDegree;
    const Eigen::Matrix3d tilt_rotation =
        (Eigen::AngleAxisd(rng_->Uniform(-tilt, tilt), Eigen::Vector3d::UnitX()) *
         Eigen::AngleAxisd(rng_->Uniform(-tilt, tilt), Eigen::Vector3d::UnitY()))
            .toRotationMatrix();
    Eigen::Matrix4d tilt4 = Eigen::Matrix4d::Identity();
    tilt4.topLeftCorner<3, 3>() = tilt_rotation;
    Eigen::Matrix4d rotation = tilt4 * RotationZ4(yaw) * RoomFromCadAxes();
    const Eigen::Vector3d target(center.x(), center.y(), base_z + c.size.y() / 2);
    const Eigen::Vector3d offset = (rotation * scale).topLeftCorner<3, 3>() * box_center;
    Eigen::Matrix4d translation = Eigen::Matrix4d::Identity();
    translation.topRightCorner<3, 1>() = target - offset;
    object.room_from_cad = translation * rotation * scale;
    room_->objects.push_back(object);
    footprints_.push_back(f);
    return static_cast<int>(room_->objects.size()) - 1;
  }

  // Back against a random wall, front facing the room.
  int PlaceAgainstWall(const std::string& category, int attempts = 30) {
    const Candidate c = Pick(category);
    for (int attempt = 0; attempt < attempts; ++attempt) {
      const Wall& wall = SampleWall();
      const double length = wall.Length();
      if (length < c.size.x() + 0.1) continue;
      const double t = rng_->Uniform(c.size.x() / 2 + 0.05, length - c.size.x() / 2 - 0.05);
      const Eigen::Vector2d dir = (wall.to - wall.from) / length;
      const double gap = rng_->Uniform(0.01, 0.06);
      const Eigen::Vector2d center = wall.from + dir * t + wall.inward_normal * (c.size.z() / 2 + gap);
      if (UnderWindow(wall, t, c.size.x(), c.size.y())) continue;
      const double yaw = std::atan2(-wall.inward_normal.x(), wall.inward_normal.y());
      const int index = TryPlace(c, category, center, yaw, 0.0);
      if (index >= 0) return index;
    }
    return -1;
  }

  // Anywhere in the room, axis-aligned to the walls (with jitter) or at a random yaw.
  int PlaceFree(const std::string& category, double random_yaw_probability = 0.2,
                int attempts = 40) {
    const Candidate c = Pick(category);
    const Aabb& box = room_->interior;
    for (int attempt = 0; attempt < attempts; ++attempt) {
      const Eigen::Vector2d center(rng_->Uniform(box.min.x(), box.max.x()),
                                   rng_->Uniform(box.min.y(), box.max.y()));
      const double yaw = rng_->Bernoulli(random_yaw_probability)
                             ? rng_->Uniform(0, 2 * M_PI)
                             : rng_->UniformInt(0, 3) * M_PI / 2 + rng_->Uniform(-0.08, 0.08);
      const int index = TryPlace(c, category, center, yaw, 0.0);
      if (index >= 0) return index;
    }
    return -1;
  }

  // On top of object `support` (a table or cabinet), facing the support's front.
  int PlaceOnTop(const std::string& category, int support, int attempts = 15) {
    const Candidate c = Pick(category);
    const Footprint& s = footprints_[support];
    if (c.size.x() > 2 * s.half.x() || c.size.z() > 2 * s.half.y()) return -1;
    for (int attempt = 0; attempt < attempts; ++attempt) {
      const double u = rng_->Uniform(-(s.half.x() - c.size.x() / 2), s.half.x() - c.size.x() / 2);
      const double v = rng_->Uniform(-(s.half.y() - c.size.z() / 2), s.half.y() - c.size.z() / 2);
      const Eigen::Vector2d ax(std::cos(s.yaw), std::sin(s.yaw));
      const Eigen::Vector2d ay(-std::sin(s.yaw), std::cos(s.yaw));
      const int index = TryPlace(c, category, s.center + u * ax + v * ay,
                                 s.yaw + rng_->Uniform(-0.15, 0.15), s.z_max + 0.002, support);
      if (index >= 0) return index;
    }
    return -1;
  }

  // Up to `count` chairs around table `table`, facing it.
  int PlaceChairsAround(int table, int count) {
    int placed = 0;
    const Footprint t = footprints_[table];
    for (int attempt = 0; attempt < 4 * count && placed < count; ++attempt) {
      const Candidate c = Pick("chair");
      // A side of the table (0..3) and a position along it.
      const int side = rng_->UniformInt(0, 3);
      const bool along_x = side % 2 == 0;
      const double half_along = along_x ? t.half.x() : t.half.y();
      const double half_across = along_x ? t.half.y() : t.half.x();
      if (2 * half_along < c.size.x() * 0.8) continue;
      const double s = rng_->Uniform(-std::max(0.0, half_along - c.size.x() / 2),
                                     std::max(0.0, half_along - c.size.x() / 2));
      const double distance = half_across + c.size.z() / 2 - rng_->Uniform(0.0, 0.05);
      const double sign = side < 2 ? 1.0 : -1.0;
      const Eigen::Vector2d ax(std::cos(t.yaw), std::sin(t.yaw));
      const Eigen::Vector2d ay(-std::sin(t.yaw), std::cos(t.yaw));
      const Eigen::Vector2d outward = (along_x ? ay : ax) * sign;
      const Eigen::Vector2d along = along_x ? ax : ay;
      const Eigen::Vector2d center = t.center + along * s + outward * (distance + 0.04);
      // The chair's front (+Y at yaw 0) faces the table: front direction = -outward.
      const double yaw = std::atan2(outward.x(), -outward.y()) + rng_->Uniform(-0.25, 0.25);
      if (TryPlace(c, "chair", center, yaw, 0.0) >= 0) ++placed;
    }
    return placed;
  }

  std::vector<int> ObjectsOfCategory(const std::string& category) const {
    std::vector<int> out;
    for (size_t i = 0; i < room_->objects.size(); ++i) {
      const PlacedObject& o = room_->objects[i];
      if (o.annotated && library_[o.library_index].category == category) out.push_back(i);
    }
    return out;
  }

  const Footprint& FootprintOf(int index) const { return footprints_[index]; }

  // Small unannotated objects on a support surface or on the floor near a wall.
  void AddClutter(int count) {
    static const char* kLabels[] = {"books", "box", "cup", "bottle", "paper", "basket", "pillow"};
    for (int k = 0; k < count; ++k) {
      const std::string label = kLabels[rng_->UniformInt(0, 6)];
      const bool cylinder = label == "cup" || label == "bottle" || label == "basket";
      const Eigen::Vector3d size = label == "books"    ? Eigen::Vector3d(0.25, 0.18, 0.12)
                                   : label == "cup"    ? Eigen::Vector3d(0.09, 0.09, 0.11)
                                   : label == "bottle" ? Eigen::Vector3d(0.08, 0.08, 0.28)
                                   : label == "paper"  ? Eigen::Vector3d(0.30, 0.22, 0.02)
                                   : label == "pillow" ? Eigen::Vector3d(0.50, 0.35, 0.14)
                                   : label == "basket" ? Eigen::Vector3d(0.40, 0.40, 0.30)
                                                       : Eigen::Vector3d(0.40, 0.30, 0.30);
      const Eigen::Vector3d s = size * rng_->Uniform(0.7, 1.4);
      // Supports: tables, cabinets, beds, sofas; else the floor.
      std::vector<int> supports;
      for (const char* cat : {"table", "cabinet", "bed", "sofa", "bookshelf"}) {
        for (int i : ObjectsOfCategory(cat)) supports.push_back(i);
      }
      for (int attempt = 0; attempt < 10; ++attempt) {
        Eigen::Vector2d center;
        double base_z = 0.0;
        int support = -1;
        double yaw = rng_->Uniform(0, 2 * M_PI);
        if (!supports.empty() && rng_->Bernoulli(0.7)) {
          support = supports[rng_->UniformInt(0, static_cast<int>(supports.size()) - 1)];
          const Footprint& f = footprints_[support];
          const Eigen::Vector2d ax(std::cos(f.yaw), std::sin(f.yaw));
          const Eigen::Vector2d ay(-std::sin(f.yaw), std::cos(f.yaw));
          center = f.center + rng_->Uniform(-0.8, 0.8) * f.half.x() * ax +
                   rng_->Uniform(-0.8, 0.8) * f.half.y() * ay;
          base_z = f.z_max + 0.002;
          // A bed or sofa's top is its highest point (headboard, back): clutter sits lower.
          const std::string& cat = library_[room_->objects[support].library_index].category;
          if (cat == "bed" || cat == "sofa") base_z = f.z_min + 0.55 * (f.z_max - f.z_min);
          if (cat == "bookshelf") continue;
        } else {
          const Wall& wall = SampleWall();
          const double t = rng_->Uniform(0.3, std::max(0.31, wall.Length() - 0.3));
          center = wall.from + (wall.to - wall.from).normalized() * t +
                   wall.inward_normal * (0.05 + s.y());
        }
        Footprint f{center, yaw, Eigen::Vector2d(s.x() / 2, s.y() / 2), base_z, base_z + s.z()};
        if (!FootprintInsideRoom(*room_, f, 0.01)) continue;
        bool free = true;
        for (size_t i = 0; i < footprints_.size() && free; ++i) {
          if (static_cast<int>(i) == support) continue;
          free = !FootprintsOverlap(f, footprints_[i], -0.01);
        }
        if (!free || BlocksDoor(f)) continue;
        PlacedObject object;
        object.annotated = false;
        object.label = label;
        object.color = SampleColor(label, rng_);
        object.support_index = support;
        TriangleMesh mesh = cylinder
            ? MakeCylinderZ(Vector3f::Zero(), static_cast<float>(s.x() / 2), static_cast<float>(s.z()), 12)
            : MakeBox(Vector3f(-s.x() / 2, -s.y() / 2, 0), Vector3f(s.x() / 2, s.y() / 2, s.z()));
        Eigen::Matrix4d pose = RotationZ4(yaw);
        pose.topRightCorner<3, 1>() = Eigen::Vector3d(center.x(), center.y(), base_z);
        TransformMesh(pose, &mesh);
        object.clutter_mesh = std::move(mesh);
        object.clutter_box.center = Eigen::Vector3d(center.x(), center.y(), base_z + s.z() / 2);
        object.clutter_box.yaw = yaw;
        object.clutter_box.half_extent = 0.5 * s;
        room_->objects.push_back(std::move(object));
        footprints_.push_back(f);
        break;
      }
    }
  }

 private:
  const Wall& SampleWall() {
    double total = 0;
    for (const Wall& w : room_->walls) total += w.Length();
    double u = rng_->Uniform() * total;
    for (const Wall& w : room_->walls) {
      if ((u -= w.Length()) <= 0) return w;
    }
    return room_->walls.back();
  }

  // Tall objects may not stand in front of a window; nothing stands in front of a door.
  bool UnderWindow(const Wall& wall, double t, double width, double height) const {
    for (const WallOpening& o : wall.openings) {
      const bool overlaps = t + width / 2 > o.start_m && t - width / 2 < o.end_m;
      if (overlaps && (o.is_door || height > o.bottom_m)) return true;
    }
    return false;
  }

  // Keeps a 0.8 m deep free zone in front of each door.
  bool BlocksDoor(const Footprint& f) const {
    for (const Wall& wall : room_->walls) {
      const Eigen::Vector2d dir = (wall.to - wall.from).normalized();
      for (const WallOpening& o : wall.openings) {
        if (!o.is_door) continue;
        const Eigen::Vector2d mid = wall.from + dir * (0.5 * (o.start_m + o.end_m));
        Footprint zone{mid + wall.inward_normal * 0.4, std::atan2(dir.y(), dir.x()),
                       Eigen::Vector2d(0.5 * (o.end_m - o.start_m), 0.4), 0.0, 2.0};
        if (FootprintsOverlap(f, zone, 0.0)) return true;
      }
    }
    return false;
  }

  const std::vector<CadModel>& library_;
  const RoomOptions& options_;
  Rng* rng_;
  RoomLayout* room_;
  std::map<std::string, std::vector<int>> by_category_;
  std::vector<Footprint> footprints_;
};

void BuildOutline(int object_count, const RoomOptions& options, Rng* rng, RoomLayout* room) {
  // Floor area grows with the furniture: ~10 m^2 plus ~1.1 m^2 per object.
  const double area = (10.0 + 1.1 * object_count) * rng->Uniform(0.85, 1.25);
  const double aspect = rng->Uniform(1.0, 1.7);
  const double width = std::sqrt(area * aspect);
  const double depth = area / width;
  room->wall_height_m = rng->Uniform(options.wall_height_min_m, options.wall_height_max_m);
  room->outline = {{0, 0}, {width, 0}, {width, depth}, {0, depth}};
  if (rng->Bernoulli(options.l_shape_probability)) {
    // Cut the corner at (width, depth): an L-shaped room.
    const double cut_x = width * rng->Uniform(0.3, 0.45);
    const double cut_y = depth * rng->Uniform(0.3, 0.45);
    room->outline = {{0, 0},
                     {width, 0},
                     {width, depth - cut_y},
                     {width - cut_x, depth - cut_y},
                     {width - cut_x, depth},
                     {0, depth}};
  }
  room->interior = Aabb();
  for (const auto& p : room->outline) room->interior.Extend(Vector3f(p.x(), p.y(), 0.0f));
  room->interior.Extend(Vector3f(0, 0, static_cast<float>(room->wall_height_m)));
  room->walls.clear();
  for (size_t i = 0; i < room->outline.size(); ++i) {
    Wall wall;
    wall.from = room->outline[i];
    wall.to = room->outline[(i + 1) % room->outline.size()];
    const Eigen::Vector2d dir = (wall.to - wall.from).normalized();
    wall.inward_normal = Eigen::Vector2d(-dir.y(), dir.x());  // Left of a CCW outline.
    room->walls.push_back(wall);
  }
  // One door, and windows on up to two other walls.
  const int door_wall = rng->UniformInt(0, static_cast<int>(room->walls.size()) - 1);
  for (size_t i = 0; i < room->walls.size(); ++i) {
    Wall& wall = room->walls[i];
    const double length = wall.Length();
    if (static_cast<int>(i) == door_wall && length > 1.4) {
      const double start = rng->Uniform(0.2, length - 1.1);
      wall.openings.push_back({start, start + 0.9, 0.0, 2.05, true});
    } else if (length > 2.0 && rng->Bernoulli(0.45)) {
      const double w = rng->Uniform(0.9, std::min(2.0, length - 0.8));
      const double start = rng->Uniform(0.4, length - w - 0.4);
      wall.openings.push_back({start, start + w, rng->Uniform(0.8, 1.0), rng->Uniform(2.0, 2.2),
                               false});
    }
  }
  room->has_ceiling = rng->Bernoulli(options.ceiling_probability);
}

// Room-type specific anchors, then the remaining objects by the type's category weights.
void Furnish(const RoomType& type, int target, LayoutBuilder* builder, Rng* rng) {
  int placed = 0;
  auto place = [&](const std::string& category) {
    if (!builder->HasCategory(category) || placed >= target) return -1;
    int index = -1;
    if (category == "chair") {
      const std::vector<int> tables = builder->ObjectsOfCategory("table");
      if (!tables.empty() && rng->Bernoulli(0.75)) {
        const int t = tables[rng->UniformInt(0, static_cast<int>(tables.size()) - 1)];
        if (builder->PlaceChairsAround(t, 1) == 1) {
          ++placed;
          return 1;
        }
      }
      index = builder->PlaceFree("chair", 0.5);
    } else if (category == "table") {
      index = rng->Bernoulli(0.35) ? builder->PlaceAgainstWall("table") : builder->PlaceFree("table");
    } else if (category == "display" || category == "printer" || category == "lamp") {
      std::vector<int> supports = builder->ObjectsOfCategory("table");
      for (int c : builder->ObjectsOfCategory("cabinet")) supports.push_back(c);
      if (!supports.empty() && rng->Bernoulli(category == "lamp" ? 0.4 : 0.75)) {
        index = builder->PlaceOnTop(category, supports[rng->UniformInt(
                                                  0, static_cast<int>(supports.size()) - 1)]);
      }
      if (index < 0) index = builder->PlaceAgainstWall(category);
    } else if (category == "trashbin" || category == "box" || category == "bag") {
      index = rng->Bernoulli(0.7) ? builder->PlaceAgainstWall(category)
                                  : builder->PlaceFree(category, 1.0);
    } else {
      index = builder->PlaceAgainstWall(category);
    }
    if (index >= 0) ++placed;
    return index;
  };

  // Anchors first, so that dependent objects (chairs, displays) have something to attach to.
  const std::string name = type.name;
  if (name == "Bedroom / Hotel") {
    place("bed");
  } else if (name == "Living room / Lounge") {
    place("sofa");
    place("table");
  } else if (name == "Conference Room") {
    const int table = place("table");
    if (table >= 0) placed += builder->PlaceChairsAround(table, std::min(target - placed, 12));
  } else if (name == "Bathroom") {
    place("bathtub");
  } else if (name == "Office") {
    place("table");
  }
  double total = 0;
  for (const auto& [category, weight] : type.categories) total += weight;
  for (int attempt = 0; attempt < 4 * target && placed < target; ++attempt) {
    double u = rng->Uniform() * total;
    std::string category = type.categories.back().first;
    for (const auto& [c, weight] : type.categories) {
      if ((u -= weight) <= 0) {
        category = c;
        break;
      }
    }
    place(category);
  }
}

}  // namespace

void RoomOptions::Check() const {
  CAOA_CHECK(l_shape_probability >= 0 && l_shape_probability <= 1) << "l_shape_probability";
  CAOA_CHECK(ceiling_probability >= 0 && ceiling_probability <= 1) << "ceiling_probability";
  CAOA_CHECK(wall_height_min_m >= 2.0 && wall_height_max_m >= wall_height_min_m) << "wall height";
  CAOA_CHECK(max_tilt_deg >= 0 && max_tilt_deg < 20) << "max_tilt_deg";
  CAOA_CHECK(clutter_per_object >= 0 && fixed_object_count >= 0 && fixed_object_count <= 60)
      << "object counts";
}

RoomLayout GenerateRoomLayout(const std::vector<CadModel>& library, const RoomOptions& options,
                              Rng* rng) {
  options.Check();
  CAOA_CHECK(!library.empty()) << "empty CAD library";
  const int target = options.fixed_object_count > 0 ? options.fixed_object_count
                                                    : SampleObjectCount(rng);
  const RoomType& type = SampleRoomType(target, rng);
  RoomLayout room;
  room.room_type = type.name;
  BuildOutline(target, options, rng, &room);
  LayoutBuilder builder(library, options, rng, &room);
  Furnish(type, target, &builder, rng);
  const int annotated = static_cast<int>(room.objects.size());
  builder.AddClutter(static_cast<int>(std::lround(options.clutter_per_object * annotated)));
  return room;
}

OrientedBox ObjectBox(const PlacedObject& object, const std::vector<CadModel>& library) {
  OrientedBox box;
  if (object.annotated) {
    const CadModel& model = library.at(object.library_index);
    const Eigen::Matrix3d linear = object.room_from_cad.topLeftCorner<3, 3>();
    // Yaw from where the CAD x axis points; extents from the scaled CAD box.
    const Eigen::Vector3d x_axis = linear.col(0);
    box.yaw = std::atan2(x_axis.y(), x_axis.x());
    const Eigen::Vector3d scale = linear.colwise().norm().transpose();
    const Eigen::Vector3d half = scale.cwiseProduct(model.bbox_half_extent.cast<double>());
    box.half_extent = Eigen::Vector3d(half.x(), half.z(), half.y());
    const Eigen::Vector4d center = object.room_from_cad * model.bbox_center.cast<double>().homogeneous();
    box.center = center.head<3>();
    return box;
  }
  return object.clutter_box;
}

bool ObjectsInterpenetrate(const RoomLayout& layout, const std::vector<CadModel>& library, int a,
                           int b, double margin_m) {
  auto footprint = [&](int i) {
    const OrientedBox box = ObjectBox(layout.objects[i], library);
    return Footprint{box.center.head<2>(), box.yaw, box.half_extent.head<2>(),
                     box.center.z() - box.half_extent.z(), box.center.z() + box.half_extent.z()};
  };
  return FootprintsOverlap(footprint(a), footprint(b), margin_m);
}

SceneGeometry BuildSceneGeometry(const RoomLayout& layout, const std::vector<CadModel>& library) {
  SceneGeometry scene;
  auto add = [&scene](const TriangleMesh& mesh, int instance, const Vector3f& color) {
    const size_t before = scene.mesh.faces.size();
    scene.mesh.Append(mesh);
    scene.face_instance.resize(scene.mesh.faces.size(), instance);
    scene.face_color.resize(scene.mesh.faces.size(), color);
    (void)before;
  };
  for (size_t i = 0; i < layout.objects.size(); ++i) {
    const PlacedObject& object = layout.objects[i];
    TriangleMesh mesh;
    if (object.annotated) {
      mesh = library.at(object.library_index).mesh;
      TransformMesh(object.room_from_cad, &mesh);
    } else {
      mesh = object.clutter_mesh;
    }
    mesh.vertex_colors.clear();
    scene.instance_labels.push_back(object.label);
    scene.instance_is_structure.push_back(false);
    add(mesh, static_cast<int>(i), object.color);
  }
  const float height = static_cast<float>(layout.wall_height_m);
  const float thickness = 0.1f;
  const Vector3f wall_color(0.82f, 0.80f, 0.74f);
  for (const Wall& wall : layout.walls) {
    const int instance = static_cast<int>(scene.instance_labels.size());
    scene.instance_labels.push_back("wall");
    scene.instance_is_structure.push_back(true);
    // Pieces of the wall between and around openings, as boxes in the wall's own frame.
    std::vector<std::array<float, 4>> pieces;  // start, end, bottom, top along the wall.
    std::vector<WallOpening> openings = wall.openings;
    std::sort(openings.begin(), openings.end(),
              [](const WallOpening& a, const WallOpening& b) { return a.start_m < b.start_m; });
    float cursor = -thickness;  // Walls overlap at the corners.
    const float length = static_cast<float>(wall.Length());
    for (const WallOpening& o : openings) {
      pieces.push_back({cursor, static_cast<float>(o.start_m), 0.0f, height});
      if (o.bottom_m > 0) pieces.push_back({static_cast<float>(o.start_m), static_cast<float>(o.end_m), 0.0f, static_cast<float>(o.bottom_m)});
      pieces.push_back({static_cast<float>(o.start_m), static_cast<float>(o.end_m), static_cast<float>(o.top_m), height});
      cursor = static_cast<float>(o.end_m);
    }
    pieces.push_back({cursor, length + thickness, 0.0f, height});
    const Eigen::Vector2d dir = (wall.to - wall.from) / wall.Length();
    Eigen::Matrix4d wall_frame = Eigen::Matrix4d::Identity();
    wall_frame.block<2, 1>(0, 0) = dir;
    wall_frame.block<2, 1>(0, 1) = -wall.inward_normal;  // Local +y points out of the room.
    wall_frame.block<2, 1>(0, 3) = wall.from;
    for (const auto& piece : pieces) {
      if (piece[1] - piece[0] < 1e-3f || piece[3] - piece[2] < 1e-3f) continue;
      TriangleMesh box = MakeBox(Vector3f(piece[0], 0.0f, piece[2]), Vector3f(piece[1], thickness, piece[3]));
      TransformMesh(wall_frame, &box);
      add(box, instance, wall_color);
    }
  }
  // Floor (and ceiling) as slabs covering the outline's bounding box, cut to the outline for
  // L-shaped rooms: the two rectangles of the L.
  std::vector<Aabb> rects;
  const Aabb& all = layout.interior;
  if (layout.outline.size() == 4) {
    rects.push_back(all);
  } else {
    const Eigen::Vector2d notch = layout.outline[3];  // Reflex corner of the L.
    Aabb lower = all, upper = all;
    lower.max.y() = static_cast<float>(notch.y());
    upper.min.y() = static_cast<float>(notch.y());
    upper.max.x() = static_cast<float>(notch.x());
    rects = {lower, upper};
  }
  const int floor_instance = static_cast<int>(scene.instance_labels.size());
  scene.instance_labels.push_back("floor");
  scene.instance_is_structure.push_back(true);
  for (const Aabb& r : rects) {
    add(MakeBox(Vector3f(r.min.x(), r.min.y(), -0.05f), Vector3f(r.max.x(), r.max.y(), 0.0f)),
        floor_instance, Vector3f(0.45f, 0.36f, 0.28f));
  }
  if (layout.has_ceiling) {
    const int ceiling_instance = static_cast<int>(scene.instance_labels.size());
    scene.instance_labels.push_back("ceiling");
    scene.instance_is_structure.push_back(true);
    for (const Aabb& r : rects) {
      add(MakeBox(Vector3f(r.min.x(), r.min.y(), height), Vector3f(r.max.x(), r.max.y(), height + 0.05f)),
          ceiling_instance, Vector3f(0.92f, 0.92f, 0.9f));
    }
  }
  scene.room_box = layout.interior;
  return scene;
}

}  // namespace caoa
