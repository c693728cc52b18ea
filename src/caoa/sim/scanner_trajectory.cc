// The hand-held camera walk through the room and the pose drift of its estimated trajectory.

#include <algorithm>
#include <cmath>
#include <optional>

#include <Eigen/Geometry>

#include "caoa/sim/scanner.h"
#include "caoa/geometry/pose.h"
#include "caoa/sim/scanner_internal.h"
#include "caoa/util/check.h"

namespace caoa {
namespace scanner_internal {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDegToRad = kPi / 180.0;

// The loop keeps this distance from the walls where the room allows, so that a camera looking
// out sees a couple of metres of wall and the furniture before it; in small rooms it shrinks to
// kMinLoopFraction of the half extent.
constexpr double kLoopWallDistanceM = 1.7;
constexpr double kMinLoopFraction = 0.3;
// Where a camera may stand: this far from every surface and from the walls, below the ceiling.
constexpr double kMinClearanceM = 0.3;
constexpr double kWallMarginM = 0.25;
constexpr double kCeilingMarginM = 0.15;
constexpr double kFloorContactM = 0.01;
// Shares of the frames: views aimed at objects and views across the room; the rest look out
// from the loop.
constexpr double kObjectViewShare = 0.35;
constexpr double kAcrossViewShare = 0.15;
constexpr int kMaxViewAttempts = 16;
// Share of the views from the loop that look level or up (the upper walls).
constexpr double kUpperWallViewShare = 0.3;
// Loop closure pulls the drift back each frame by this factor (1 = a free random walk).
constexpr double kDriftRetention = 0.9;

struct LoopLayout {
  Eigen::Vector2d center;
  Eigen::Vector2d loop_semi_axes;
  double floor_z = 0.0;
};

// An object (a non-structure instance) that the camera aims at, by its box.
struct ViewTarget {
  int instance = -1;
  Aabb box;
};

struct View {
  Eigen::Vector3d eye;
  Eigen::Vector3d target;
  double roll = 0.0;
};

LoopLayout MakeLoopLayout(const Aabb& room) {
  LoopLayout layout;
  const Eigen::Vector3d min = room.min.cast<double>();
  const Eigen::Vector3d max = room.max.cast<double>();
  layout.center = 0.5 * (min + max).head<2>();
  const Eigen::Vector2d half = 0.5 * (max - min).head<2>();
  for (int axis = 0; axis < 2; ++axis) {
    layout.loop_semi_axes[axis] =
        std::max(kMinLoopFraction * half[axis], half[axis] - kLoopWallDistanceM);
  }
  layout.floor_z = min.z();
  return layout;
}

std::vector<ViewTarget> ViewTargets(const SceneGeometry& scene) {
  std::vector<Aabb> boxes(scene.instance_labels.size());
  for (size_t f = 0; f < scene.mesh.NumFaces(); ++f) {
    const int instance = scene.face_instance[f];
    if (scene.instance_is_structure[instance]) continue;
    for (int k = 0; k < 3; ++k) boxes[instance].Extend(scene.mesh.vertices[scene.mesh.faces[f][k]]);
  }
  std::vector<ViewTarget> objects;
  for (size_t i = 0; i < boxes.size(); ++i) {
    if (!boxes[i].IsEmpty()) objects.push_back({static_cast<int>(i), boxes[i]});
  }
  return objects;
}

// Decides where a hand-held camera can be: over the floor, clear of every surface, not inside
// an object.
class ViewpointValidator {
 public:
  ViewpointValidator(const SceneGeometry& scene, SurfaceQuery* surfaces)
      : scene_(scene), surfaces_(surfaces) {}

  bool IsFree(const Eigen::Vector3d& eye) {
    const Eigen::Vector3d min = scene_.room_box.min.cast<double>();
    const Eigen::Vector3d max = scene_.room_box.max.cast<double>();
    for (int axis = 0; axis < 2; ++axis) {
      if (eye[axis] < min[axis] + kWallMarginM || eye[axis] > max[axis] - kWallMarginM) {
        return false;
      }
    }
    if (eye.z() < min.z() + kMinClearanceM || eye.z() > max.z() - kCeilingMarginM) return false;
    // The eye, and its foot on the floor: outside the floor outline (the cut-away corner of an
    // L-shaped room's box) the foot is off every surface.
    const Vector3f point = eye.cast<float>();
    const Vector3f foot(point.x(), point.y(), static_cast<float>(min.z()));
    const ClosestSurface closest = surfaces_->Closest({point, foot});
    if (closest.distance[0] < kMinClearanceM || closest.distance[1] > kFloorContactM) return false;
    // Behind the closest face of an object (its faces point outwards) is inside it.
    const int instance = scene_.face_instance[closest.face[0]];
    if (scene_.instance_is_structure[instance]) return true;
    return (point - closest.point[0]).dot(closest.normal[0]) >= 0.0f;
  }

 private:
  const SceneGeometry& scene_;
  SurfaceQuery* surfaces_;
};

Eigen::Vector3d DirectionFromAngles(double yaw, double pitch) {
  return {std::cos(pitch) * std::cos(yaw), std::cos(pitch) * std::sin(yaw), std::sin(pitch)};
}

class TrajectoryPlanner {
 public:
  TrajectoryPlanner(const SceneGeometry& scene, const ScanOptions& options, SurfaceQuery* surfaces,
                    Rng* rng)
      : options_(options),
        layout_(MakeLoopLayout(scene.room_box)),
        objects_(ViewTargets(scene)),
        validator_(scene, surfaces),
        rng_(rng) {}

  std::vector<View> Plan() {
    const int total = options_.num_frames;
    const int num_object =
        objects_.empty() ? 0 : static_cast<int>(std::lround(kObjectViewShare * total));
    const int num_across = static_cast<int>(std::lround(kAcrossViewShare * total));
    const int num_loop = std::max(0, total - num_object - num_across);
    std::vector<View> views;
    AddLoopViews(num_loop, /*across=*/false, &views);
    AddLoopViews(num_across, /*across=*/true, &views);
    for (int k = 0; k < num_object; ++k) {
      std::optional<View> view =
          ObjectView(objects_[k % objects_.size()], static_cast<int>(k / objects_.size()));
      // An object with no free viewpoint near it is still seen from the loop.
      if (!view) view = LoopView(rng_->Uniform(0.0, 2.0 * kPi), /*across=*/false);
      if (view) views.push_back(*view);
    }
    SortAlongLoop(&views);
    return views;
  }

 private:
  double RandomHeight() {
    return layout_.floor_z +
           rng_->Uniform(options_.camera_height_min_m, options_.camera_height_max_m);
  }
  double RandomRoll() { return rng_->Uniform(-3.0, 3.0) * kDegToRad; }

  void AddLoopViews(int count, bool across, std::vector<View>* views) {
    const double phase = rng_->Uniform(0.0, 2.0 * kPi);
    for (int k = 0; k < count; ++k) {
      const double azimuth = phase + 2.0 * kPi * (k + rng_->Uniform(-0.3, 0.3)) / count;
      std::optional<View> view = LoopView(azimuth, across);
      for (int attempt = 0; !view && attempt < kMaxViewAttempts; ++attempt) {
        view = LoopView(rng_->Uniform(0.0, 2.0 * kPi), across);
      }
      if (view) views->push_back(*view);
    }
  }

  // A free eye on the loop at `azimuth`, moved towards the room centre while blocked.
  std::optional<Eigen::Vector3d> LoopEye(double azimuth) {
    const double radial_scale = rng_->Uniform(0.85, 1.1);
    const double height = RandomHeight();
    for (const double shrink : {1.0, 0.8, 0.6, 0.4, 0.2, 0.0}) {
      const Eigen::Vector2d offset(layout_.loop_semi_axes.x() * std::cos(azimuth),
                                   layout_.loop_semi_axes.y() * std::sin(azimuth));
      const Eigen::Vector2d xy = layout_.center + radial_scale * shrink * offset;
      const Eigen::Vector3d eye(xy.x(), xy.y(), height);
      if (validator_.IsFree(eye)) return eye;
    }
    return std::nullopt;
  }

  // Looking out from the loop (at the walls and the furniture along them) or across the room.
  std::optional<View> LoopView(double azimuth, bool across) {
    const double yaw_jitter = rng_->Uniform(-35.0, 35.0) * kDegToRad;
    // Mostly looking down at the furniture and the floor, sometimes up the walls.
    const double pitch = (rng_->Bernoulli(kUpperWallViewShare) ? rng_->Uniform(-5.0, 20.0)
                                                               : rng_->Uniform(-50.0, -10.0)) *
                         kDegToRad;
    const double across_reach = rng_->Uniform(0.3, 0.9);
    const double across_target_height = rng_->Uniform(0.2, 0.9);
    const double roll = RandomRoll();
    const std::optional<Eigen::Vector3d> eye = LoopEye(azimuth);
    if (!eye) return std::nullopt;
    View view;
    view.eye = *eye;
    view.roll = roll;
    // The outward normal of the ellipse at `azimuth`.
    const double outward_yaw = std::atan2(std::sin(azimuth) / layout_.loop_semi_axes.y(),
                                          std::cos(azimuth) / layout_.loop_semi_axes.x());
    const Eigen::Vector2d to_center = layout_.center - eye->head<2>();
    if (across && to_center.norm() > 0.3) {
      const Eigen::Vector2d xy = layout_.center + across_reach * to_center;
      view.target = Eigen::Vector3d(xy.x(), xy.y(), layout_.floor_z + across_target_height);
    } else {
      const double yaw = across ? outward_yaw + kPi : outward_yaw + yaw_jitter;
      view.target = view.eye + DirectionFromAngles(yaw, pitch);
    }
    return view;
  }

  // The `view_index`-th view of `object`: from its room-facing side, alternating left and right.
  std::optional<View> ObjectView(const ViewTarget& object, int view_index) {
    const Eigen::Vector3d center = object.box.Center().cast<double>();
    const Eigen::Vector3d extent = object.box.Extent().cast<double>();
    Eigen::Vector2d to_room = layout_.center - center.head<2>();
    if (to_room.norm() < 1e-3) to_room = Eigen::Vector2d::UnitX();
    const double base_yaw = std::atan2(to_room.y(), to_room.x());
    const double side = view_index % 2 == 0 ? 1.0 : -1.0;
    const double nominal_distance =
        std::clamp(0.9 + 0.8 * std::max(extent.x(), extent.y()), 1.0, 2.6);
    for (int attempt = 0; attempt < kMaxViewAttempts; ++attempt) {
      // The first view faces the object's room side; later ones and retries swing around it.
      const double swing = view_index == 0 && attempt == 0 ? rng_->Uniform(-15.0, 15.0)
                                                           : side * rng_->Uniform(10.0, 75.0);
      const double yaw = base_yaw + swing * kDegToRad;
      const double distance = nominal_distance * rng_->Uniform(0.85, 1.2);
      const double height = RandomHeight();
      const Eigen::Vector3d target_jitter(rng_->Uniform(-0.1, 0.1), rng_->Uniform(-0.1, 0.1),
                                          rng_->Uniform(-0.1, 0.1));
      const double roll = RandomRoll();
      const Eigen::Vector3d eye(center.x() + distance * std::cos(yaw),
                                center.y() + distance * std::sin(yaw), height);
      if (!validator_.IsFree(eye)) continue;
      View view;
      view.eye = eye;
      view.target = center + target_jitter;
      view.roll = roll;
      return view;
    }
    return std::nullopt;
  }

  // Orders the views by the azimuth of their eyes about the room centre, so that the camera walks
  // one loop (and the drift accumulates along it as along a real trajectory).
  void SortAlongLoop(std::vector<View>* views) const {
    auto azimuth = [&](const View& view) {
      const Eigen::Vector2d offset = view.eye.head<2>() - layout_.center;
      return std::atan2(offset.y(), offset.x());
    };
    std::stable_sort(views->begin(), views->end(),
                     [&](const View& a, const View& b) { return azimuth(a) < azimuth(b); });
  }

  const ScanOptions& options_;
  LoopLayout layout_;
  std::vector<ViewTarget> objects_;
  ViewpointValidator validator_;
  Rng* rng_;
};

Eigen::Vector3d RandomVector(double stddev, Rng* rng) {
  return {rng->Normal(0.0, stddev), rng->Normal(0.0, stddev), rng->Normal(0.0, stddev)};
}

}  // namespace

Eigen::Matrix4d LookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target, double roll_rad) {
  return CameraLookAt(eye, target, Eigen::Vector3d::UnitZ(), roll_rad);
}

std::vector<Eigen::Matrix4d> PlanCameraTrajectory(const SceneGeometry& scene,
                                                  const ScanOptions& options,
                                                  SurfaceQuery* surfaces, Rng* rng) {
  TrajectoryPlanner planner(scene, options, surfaces, rng);
  std::vector<Eigen::Matrix4d> poses;
  for (const View& view : planner.Plan()) poses.push_back(LookAt(view.eye, view.target, view.roll));
  return poses;
}

std::vector<Eigen::Matrix4d> ApplyPoseDrift(const std::vector<Eigen::Matrix4d>& true_poses,
                                            const ScanOptions& options, Rng* rng) {
  // Per-axis steps such that the step length has RMS pose_drift_m (pose_drift_deg).
  const double translation_step = options.pose_drift_m / std::sqrt(3.0);
  const double rotation_step = options.pose_drift_deg * kDegToRad / std::sqrt(3.0);
  Eigen::Vector3d translation_drift = Eigen::Vector3d::Zero();
  Eigen::Vector3d rotation_drift = Eigen::Vector3d::Zero();  // Axis-angle.
  std::vector<Eigen::Matrix4d> estimated;
  estimated.reserve(true_poses.size());
  for (size_t k = 0; k < true_poses.size(); ++k) {
    // The first frame defines the reconstruction's frame: no drift there.
    if (k > 0) {
      translation_drift = kDriftRetention * translation_drift + RandomVector(translation_step, rng);
      rotation_drift = kDriftRetention * rotation_drift + RandomVector(rotation_step, rng);
    }
    Eigen::Matrix4d pose = true_poses[k];
    const double angle = rotation_drift.norm();
    if (angle > 0.0) {
      // The orientation error turns the camera about its own centre.
      pose.topLeftCorner<3, 3>() =
          Eigen::AngleAxisd(angle, rotation_drift / angle).toRotationMatrix() *
          pose.topLeftCorner<3, 3>();
    }
    pose.topRightCorner<3, 1>() += translation_drift;
    estimated.push_back(pose);
  }
  return estimated;
}

}  // namespace scanner_internal
}  // namespace caoa
