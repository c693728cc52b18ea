#include "caoa/segment/structure.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Eigenvalues>

#include "caoa/util/check.h"
#include "caoa/util/random.h"

namespace caoa {
namespace {

constexpr double kDegree = M_PI / 180.0;

// Least-squares plane through the points (centroid + smallest principal direction).
bool FitPlane(const Points& points, const std::vector<int>& indices, Plane* plane) {
  if (indices.size() < 3) return false;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (int i : indices) mean += points[i].cast<double>();
  mean /= static_cast<double>(indices.size());
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  for (int i : indices) {
    const Eigen::Vector3d d = points[i].cast<double>() - mean;
    covariance += d * d.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(covariance);
  if (solver.info() != Eigen::Success) return false;
  plane->normal = solver.eigenvectors().col(0).normalized();
  plane->offset = -plane->normal.dot(mean);
  return true;
}

// Value at quantile q in [0, 1] (nearest rank) of a copy of `values`.
double Quantile(std::vector<double> values, double q) {
  CAOA_CHECK(!values.empty());
  const size_t k =
      std::min(values.size() - 1, static_cast<size_t>(std::llround(q * (values.size() - 1))));
  std::nth_element(values.begin(), values.begin() + k, values.end());
  return values[k];
}

// A seeded random subset of at most `count` of `indices` (all of them when fewer).
std::vector<int> Subsample(const std::vector<int>& indices, int count, Rng* rng) {
  std::vector<int> out = indices;
  if (static_cast<int>(out.size()) <= count) return out;
  for (int i = 0; i < count; ++i) {
    const int j = rng->UniformInt(i, static_cast<int>(out.size()) - 1);
    std::swap(out[i], out[j]);
  }
  out.resize(count);
  return out;
}

class PlaneSearch {
 public:
  PlaneSearch(const Points& points, const Points& normals, const StructureOptions& options)
      : points_(points),
        normals_(normals),
        options_(options),
        cos_normal_(std::cos(options.normal_tolerance_deg * kDegree)) {}

  bool Supports(int i, const Plane& plane) const {
    return std::abs(plane.SignedDistance(points_[i])) <= options_.plane_distance_m &&
           std::abs(normals_[i].cast<double>().dot(plane.normal)) >= cos_normal_;
  }

  std::vector<int> Inliers(const std::vector<int>& candidates, const Plane& plane) const {
    std::vector<int> out;
    for (int i : candidates) {
      if (Supports(i, plane)) out.push_back(i);
    }
    return out;
  }

  int Count(const std::vector<int>& candidates, const Plane& plane) const {
    int count = 0;
    for (int i : candidates) count += Supports(i, plane) ? 1 : 0;
    return count;
  }

  // The best plane accepted by `valid` among RANSAC hypotheses made by `make` from random
  // candidates, refined by least squares on its inliers (kept only when still valid). Returns
  // false when no hypothesis was valid.
  template <typename MakeFn, typename ValidFn>
  bool Find(const std::vector<int>& candidates, Rng* rng, MakeFn make, ValidFn valid,
            Plane* best_plane, std::vector<int>* inliers) const {
    if (candidates.size() < 3) return false;
    const std::vector<int> sample = Subsample(candidates, options_.ransac_sample_points, rng);
    int best_count = -1;
    for (int iteration = 0; iteration < options_.ransac_iterations; ++iteration) {
      Plane plane;
      if (!make(sample, rng, &plane) || !valid(plane)) continue;
      const int count = Count(sample, plane);
      if (count > best_count) {
        best_count = count;
        *best_plane = plane;
      }
    }
    if (best_count < 0) return false;
    *inliers = Inliers(candidates, *best_plane);
    Plane refined;
    if (FitPlane(points_, *inliers, &refined)) {
      if (refined.normal.dot(best_plane->normal) < 0) {
        refined.normal = -refined.normal;
        refined.offset = -refined.offset;
      }
      if (valid(refined)) {
        std::vector<int> refined_inliers = Inliers(candidates, refined);
        if (refined_inliers.size() >= inliers->size()) {
          *best_plane = refined;
          *inliers = std::move(refined_inliers);
        }
      }
    }
    return true;
  }

 private:
  const Points& points_;
  const Points& normals_;
  const StructureOptions& options_;
  double cos_normal_;
};

std::vector<int> Without(const std::vector<int>& indices, const std::vector<bool>& removed) {
  std::vector<int> out;
  out.reserve(indices.size());
  for (int i : indices) {
    if (!removed[i]) out.push_back(i);
  }
  return out;
}

}  // namespace

void StructureOptions::Check() const {
  auto require = [](bool condition, const char* what) {
    if (!condition) throw InputError("structure options", what);
  };
  require(plane_distance_m > 0 && plane_distance_m < 0.5, "plane_distance_m must be in (0, 0.5)");
  require(margin_m >= 0 && margin_m < 0.5, "margin_m must be in [0, 0.5)");
  require(max_floor_tilt_deg > 0 && max_floor_tilt_deg < 45, "max_floor_tilt_deg in (0, 45)");
  require(max_wall_tilt_deg > 0 && max_wall_tilt_deg < 45, "max_wall_tilt_deg in (0, 45)");
  require(normal_tolerance_deg > 0 && normal_tolerance_deg < 90, "normal_tolerance_deg in (0, 90)");
  require(ransac_iterations > 0 && ransac_sample_points >= 3, "ransac iterations / sample points");
  require(max_horizontal_planes >= 0 && max_vertical_planes >= 0, "plane counts must be >= 0");
  require(min_plane_points >= 3, "min_plane_points must be >= 3");
  require(floor_min_share > 0 && floor_min_share <= 1, "floor_min_share must be in (0, 1]");
  require(min_wall_height_m > 0 && min_wall_points >= 3, "wall height / points");
  require(min_wall_bin_height_m >= 0 && max_wall_gap_m >= 0, "wall bins");
  require(max_behind_share >= 0 && max_behind_share <= 1, "max_behind_share must be in [0, 1]");
  require(min_room_depth_m >= 0, "min_room_depth_m must be >= 0");
  require(wall_end_trim_m >= 0 && wall_end_trim_m <= 1.0, "wall_end_trim_m must be in [0, 1]");
  require(min_ceiling_height_m > 0 && min_ceiling_points >= 3, "ceiling height / points");
}

double StructureResult::HeightAboveFloor(const Vector3f& p) const {
  return has_floor ? floor.SignedDistance(p) : static_cast<double>(p.z()) - fallback_floor_z;
}

int StructureResult::CountObjectPoints() const {
  return static_cast<int>(std::count(point_class.begin(), point_class.end(), PointClass::kObject));
}

StructureResult RemoveStructure(const Points& points, const Points& normals,
                                const StructureOptions& options) {
  options.Check();
  CAOA_CHECK_EQ(points.size(), normals.size());
  StructureResult result;
  const int n = static_cast<int>(points.size());
  result.point_class.assign(n, PointClass::kObject);
  if (n == 0) return result;
  {
    std::vector<double> z(n);
    for (int i = 0; i < n; ++i) z[i] = points[i].z();
    result.fallback_floor_z = Quantile(std::move(z), 0.01);
  }
  Rng rng(options.seed);
  const PlaneSearch search(points, normals, options);
  const double cos_tolerance = std::cos(options.normal_tolerance_deg * kDegree);
  const double sin_tolerance = std::sin(options.normal_tolerance_deg * kDegree);

  // --- Floor and ceiling: horizontal planes, largest first. ---
  struct HorizontalPlane {
    Plane plane;
    int count = 0;
    double mean_z = 0;
  };
  std::vector<HorizontalPlane> horizontal;
  {
    std::vector<int> candidates;
    for (int i = 0; i < n; ++i) {
      if (std::abs(normals[i].z()) >= cos_tolerance) candidates.push_back(i);
    }
    const double cos_tilt = std::cos(options.max_floor_tilt_deg * kDegree);
    auto make = [&points](const std::vector<int>& sample, Rng* r, Plane* plane) {
      const int last = static_cast<int>(sample.size()) - 1;
      const Eigen::Vector3d a = points[sample[r->UniformInt(0, last)]].cast<double>();
      const Eigen::Vector3d b = points[sample[r->UniformInt(0, last)]].cast<double>();
      const Eigen::Vector3d c = points[sample[r->UniformInt(0, last)]].cast<double>();
      Eigen::Vector3d normal = (b - a).cross(c - a);
      if (normal.norm() < 1e-6) return false;
      normal.normalize();
      if (normal.z() < 0) normal = -normal;
      plane->normal = normal;
      plane->offset = -normal.dot(a);
      return true;
    };
    auto valid = [cos_tilt](const Plane& plane) { return std::abs(plane.normal.z()) >= cos_tilt; };
    std::vector<bool> removed(n, false);
    for (int k = 0; k < options.max_horizontal_planes; ++k) {
      if (static_cast<int>(candidates.size()) < options.min_plane_points) break;
      Plane plane;
      std::vector<int> inliers;
      if (!search.Find(candidates, &rng, make, valid, &plane, &inliers)) break;
      if (static_cast<int>(inliers.size()) < options.min_plane_points) break;
      if (plane.normal.z() < 0) {
        plane.normal = -plane.normal;
        plane.offset = -plane.offset;
      }
      HorizontalPlane h;
      h.plane = plane;
      h.count = static_cast<int>(inliers.size());
      for (int i : inliers) h.mean_z += points[i].z();
      h.mean_z /= h.count;
      horizontal.push_back(h);
      for (int i : inliers) removed[i] = true;
      candidates = Without(candidates, removed);
    }
  }
  if (!horizontal.empty()) {
    int largest = 0;
    for (const HorizontalPlane& h : horizontal) largest = std::max(largest, h.count);
    const HorizontalPlane* floor = nullptr;
    for (const HorizontalPlane& h : horizontal) {
      if (h.count < options.floor_min_share * largest) continue;
      if (floor == nullptr || h.mean_z < floor->mean_z) floor = &h;
    }
    result.has_floor = true;
    result.floor = floor->plane;
    const HorizontalPlane* ceiling = nullptr;
    for (const HorizontalPlane& h : horizontal) {
      if (h.count < options.min_ceiling_points) continue;
      if (h.mean_z - floor->mean_z < options.min_ceiling_height_m) continue;
      if (ceiling == nullptr || h.mean_z > ceiling->mean_z) ceiling = &h;
    }
    if (ceiling != nullptr) {
      result.has_ceiling = true;
      result.ceiling = ceiling->plane;
    }
  }
  for (int i = 0; i < n; ++i) {
    if (result.has_floor && result.floor.SignedDistance(points[i]) < options.margin_m) {
      result.point_class[i] = PointClass::kFloor;
    } else if (result.has_ceiling && result.ceiling.SignedDistance(points[i]) > -options.margin_m) {
      result.point_class[i] = PointClass::kCeiling;
    }
  }

  // --- Walls: vertical planes supported by points with horizontal normals. ---
  std::vector<int> candidates;
  for (int i = 0; i < n; ++i) {
    if (result.point_class[i] == PointClass::kObject && std::abs(normals[i].z()) <= sin_tolerance) {
      candidates.push_back(i);
    }
  }
  const double sin_wall_tilt = std::sin(options.max_wall_tilt_deg * kDegree);
  auto make_vertical = [&points, &normals, cos_tolerance](const std::vector<int>& sample, Rng* r,
                                                          Plane* plane) {
    const int last = static_cast<int>(sample.size()) - 1;
    const int ia = sample[r->UniformInt(0, last)];
    const int ib = sample[r->UniformInt(0, last)];
    const Eigen::Vector2d d = (points[ib] - points[ia]).head<2>().cast<double>();
    if (d.norm() < 0.1) return false;
    plane->normal = Eigen::Vector3d(-d.y(), d.x(), 0.0).normalized();
    plane->offset = -plane->normal.dot(points[ia].cast<double>());
    return std::abs(normals[ia].cast<double>().dot(plane->normal)) >= cos_tolerance &&
           std::abs(normals[ib].cast<double>().dot(plane->normal)) >= cos_tolerance;
  };
  auto valid_vertical = [sin_wall_tilt](const Plane& plane) {
    return std::abs(plane.normal.z()) <= sin_wall_tilt;
  };
  std::vector<bool> excluded(n, false);
  for (int attempt = 0; attempt < options.max_vertical_planes; ++attempt) {
    if (static_cast<int>(candidates.size()) < options.min_plane_points) break;
    Plane plane;
    std::vector<int> inliers;
    if (!search.Find(candidates, &rng, make_vertical, valid_vertical, &plane, &inliers)) break;
    if (static_cast<int>(inliers.size()) < options.min_plane_points) break;
    std::vector<double> heights;
    heights.reserve(inliers.size());
    for (int i : inliers) heights.push_back(result.HeightAboveFloor(points[i]));
    const double span = Quantile(heights, 0.95) - Quantile(heights, 0.05);
    const bool is_wall = span >= options.min_wall_height_m &&
                         static_cast<int>(inliers.size()) >= options.min_wall_points;
    if (!is_wall) {
      for (int i : inliers) excluded[i] = true;
      candidates = Without(candidates, excluded);
      continue;
    }
    // The wall's extent along its horizontal axis: 10 cm bins whose inliers span enough height,
    // gaps up to max_wall_gap_m closed, 5 cm added at both ends.
    const Eigen::Vector3d axis(-plane.normal.y(), plane.normal.x(), 0.0);
    auto along = [&](int i) { return axis.dot(points[i].cast<double>()); };
    double s_min = 1e30, s_max = -1e30;
    for (int i : inliers) {
      s_min = std::min(s_min, along(i));
      s_max = std::max(s_max, along(i));
    }
    constexpr double kBin = 0.1;
    const int bins = std::max(1, static_cast<int>(std::ceil((s_max - s_min) / kBin)) + 1);
    std::vector<double> low(bins, 1e30), high(bins, -1e30);
    for (size_t k = 0; k < inliers.size(); ++k) {
      const int b = std::clamp(static_cast<int>((along(inliers[k]) - s_min) / kBin), 0, bins - 1);
      low[b] = std::min(low[b], heights[k]);
      high[b] = std::max(high[b], heights[k]);
    }
    std::vector<std::pair<double, double>> intervals;
    for (int b = 0; b < bins; ++b) {
      if (high[b] - low[b] < options.min_wall_bin_height_m) continue;
      const double start = s_min + b * kBin, end = start + kBin;
      if (!intervals.empty() && start - intervals.back().second <= options.max_wall_gap_m) {
        intervals.back().second = end;
      } else {
        intervals.emplace_back(start, end);
      }
    }
    // Whether point i lies within the extent less `trim` at both ends.
    auto in_extent = [&](int i, double trim = 0.0) {
      const double s = along(i);
      for (const auto& [start, end] : intervals) {
        if (s >= start - 0.05 + trim && s <= end + 0.05 - trim) return true;
      }
      return false;
    };
    // The room is on the side with more points (of any class: the floor spans the room). Only
    // the extent less wall_end_trim_m at both ends counts here: at a reflex corner of an L-shaped
    // room the adjoining wall and the other wing's floor lie behind the plane past the wall's end.
    std::vector<double> front, back;
    for (int i = 0; i < n; ++i) {
      if (!in_extent(i, options.wall_end_trim_m)) continue;
      const double d = plane.SignedDistance(points[i]);
      if (d > options.margin_m) front.push_back(d);
      if (d < -options.margin_m) back.push_back(-d);
    }
    if (back.size() > front.size()) std::swap(front, back);
    // A wall bounds the room: within its extent almost nothing lies behind it, and the room in
    // front is deep. The front of a tall cabinet or bookshelf has the rest of the object (and
    // the wall) behind it; seen from inside, its room side is the object's own depth.
    if (back.size() > options.max_behind_share * front.size() || front.empty() ||
        Quantile(front, 0.9) < options.min_room_depth_m) {
      for (int i : inliers) excluded[i] = true;
      candidates = Without(candidates, excluded);
      continue;
    }
    int front_count = 0, back_count = 0;
    for (int i = 0; i < n; ++i) {
      if (!in_extent(i)) continue;
      const double d = plane.SignedDistance(points[i]);
      front_count += d > options.margin_m ? 1 : 0;
      back_count += d < -options.margin_m ? 1 : 0;
    }
    if (back_count > front_count) {
      plane.normal = -plane.normal;
      plane.offset = -plane.offset;
    }
    for (int i = 0; i < n; ++i) {
      if (result.point_class[i] != PointClass::kObject || !in_extent(i)) continue;
      const double d = plane.SignedDistance(points[i]);
      if (std::abs(d) <= options.margin_m) {
        result.point_class[i] = PointClass::kWall;
      } else if (d < -options.margin_m) {
        result.point_class[i] = PointClass::kOutside;
      }
    }
    result.walls.push_back(plane);
    std::vector<int> remaining;
    for (int i : candidates) {
      if (result.point_class[i] == PointClass::kObject && !excluded[i]) remaining.push_back(i);
    }
    candidates = std::move(remaining);
  }
  return result;
}

}  // namespace caoa
