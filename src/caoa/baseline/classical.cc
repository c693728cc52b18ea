#include "caoa/baseline/classical.h"

#include <omp.h>
#include <open3d/geometry/KDTreeFlann.h>
#include <open3d/geometry/KDTreeSearchParam.h>
#include <open3d/geometry/PointCloud.h>
#include <open3d/pipelines/registration/CorrespondenceChecker.h>
#include <open3d/pipelines/registration/Feature.h>
#include <open3d/pipelines/registration/Registration.h>
#include <open3d/pipelines/registration/TransformationEstimation.h>
#include <open3d/utility/Random.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "caoa/baseline/classical_shot.h"
#include "caoa/geometry/sampling.h"
#include "caoa/util/check.h"
#include "caoa/util/enum_names.h"
#include "caoa/util/random.h"
#include "caoa/util/timer.h"

namespace caoa {
namespace {

namespace reg = open3d::pipelines::registration;
using Open3dCloud = open3d::geometry::PointCloud;

// The ShapeNet CAD frame is +Y up, the ScanNet scan frame +Z up: +90 degrees about +X maps one
// up axis onto the other.
const Eigen::Matrix3d& ZUpFromYUp() {
  static const Eigen::Matrix3d rotation =
      Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()).toRotationMatrix();
  return rotation;
}

float BoxDiagonal(const Points& points) { return Aabb::FromPoints(points).Extent().norm(); }

void CheckPointSet(const Points& points, const char* name) {
  CAOA_CHECK_INPUT(!points.empty(), "", "classical alignment: the " << name << " set is empty");
  CAOA_CHECK_INPUT(points.size() >= static_cast<size_t>(kMinClassicalPoints), "",
                   "classical alignment: the " << name << " set has " << points.size()
                                               << " points, fewer than " << kMinClassicalPoints);
  for (size_t i = 0; i < points.size(); ++i) {
    CAOA_CHECK_INPUT(points[i].allFinite(), "",
                     "classical alignment: " << name << " point " << i << " is not finite");
  }
  const float diagonal = BoxDiagonal(points);
  CAOA_CHECK_INPUT(std::isfinite(diagonal) && diagonal > 1e-6f, "",
                   "classical alignment: the " << name << " points span no volume (box diagonal "
                                               << diagonal << ")");
}

// RMS distance to the centroid over a voxel-evened copy, so that sets sampled at different
// densities (a scan's vertices, a CAD's surface samples) give comparable values.
double Spread(const Points& points) {
  const Points even = VoxelDownsample(points, BoxDiagonal(points) / 50.0f);
  const Vector3d centroid = Centroid(even).cast<double>();
  double sum = 0;
  for (const Vector3f& p : even) sum += (p.cast<double>() - centroid).squaredNorm();
  return std::sqrt(sum / even.size());
}

double UniformScale(const Points& object, const Points& cad, ClassicalScale method) {
  switch (method) {
    case ClassicalScale::kSpread:
      return Spread(object) / Spread(cad);
    case ClassicalScale::kBoxDiagonal:
      return static_cast<double>(BoxDiagonal(object)) / BoxDiagonal(cad);
  }
  throw Error("unknown ClassicalScale");
}

Open3dCloud ToOpen3d(const Points& points) {
  Open3dCloud cloud;
  cloud.points_.reserve(points.size());
  for (const Vector3f& p : points) cloud.points_.push_back(p.cast<double>());
  return cloud;
}

// Normals over `radius`, flipped to point away from the centroid (see the header, step 3).
void EstimateOutwardNormals(double radius, int max_neighbours, Open3dCloud* cloud) {
  cloud->EstimateNormals(open3d::geometry::KDTreeSearchParamHybrid(radius, max_neighbours));
  const Eigen::Vector3d centroid = cloud->GetCenter();
  for (size_t i = 0; i < cloud->points_.size(); ++i) {
    if (cloud->normals_[i].dot(cloud->points_[i] - centroid) < 0) cloud->normals_[i] *= -1.0;
  }
}

// Descriptors of some points of a cloud: column j describes point point_indices[j].
struct Descriptors {
  reg::Feature feature;
  std::vector<int> point_indices;
};

Descriptors ComputeDescriptors(const Open3dCloud& cloud, double radius,
                               const ClassicalAlignOptions& options) {
  Descriptors out;
  if (options.descriptor == ClassicalDescriptor::kFpfh) {
    out.feature = *reg::ComputeFPFHFeature(
        cloud, open3d::geometry::KDTreeSearchParamHybrid(radius, options.feature_max_neighbours));
    out.point_indices.resize(cloud.points_.size());
    for (size_t i = 0; i < out.point_indices.size(); ++i) out.point_indices[i] = i;
    return out;
  }
  const ShotDescriptors shot = ComputeShotDescriptors(cloud.points_, cloud.normals_, radius);
  const int count = static_cast<int>(shot.point_indices.size());
  out.feature.Resize(ShotDescriptors::kDimension, count);
  for (int j = 0; j < count; ++j) {
    for (int k = 0; k < ShotDescriptors::kDimension; ++k) {
      out.feature.data_(k, j) =
          shot.values[static_cast<size_t>(j) * ShotDescriptors::kDimension + k];
    }
  }
  out.point_indices = shot.point_indices;
  return out;
}

// For each column of `queries`, the column of `tree`'s feature nearest in descriptor space.
std::vector<int> NearestDescriptors(const reg::Feature& queries,
                                    const open3d::geometry::KDTreeFlann& tree) {
  const int count = static_cast<int>(queries.Num());
  std::vector<int> nearest(count, -1);
#pragma omp parallel for schedule(static)
  for (int j = 0; j < count; ++j) {
    std::vector<int> index;
    std::vector<double> distance2;
    const Eigen::VectorXd query = queries.data_.col(j);
    if (tree.SearchKNN(query, 1, index, distance2) > 0) nearest[j] = index[0];
  }
  return nearest;
}

// Nearest-neighbour matches in descriptor space, as (source point, target point) pairs.
reg::CorrespondenceSet MatchDescriptors(const Descriptors& source, const Descriptors& target,
                                        bool mutual) {
  reg::CorrespondenceSet matches;
  if (source.feature.Num() == 0 || target.feature.Num() == 0) return matches;
  const open3d::geometry::KDTreeFlann target_tree(target.feature);
  const std::vector<int> source_to_target = NearestDescriptors(source.feature, target_tree);
  std::vector<int> target_to_source;
  if (mutual) {
    const open3d::geometry::KDTreeFlann source_tree(source.feature);
    target_to_source = NearestDescriptors(target.feature, source_tree);
  }
  for (size_t j = 0; j < source_to_target.size(); ++j) {
    const int t = source_to_target[j];
    if (t < 0 || (mutual && target_to_source[t] != static_cast<int>(j))) continue;
    matches.emplace_back(source.point_indices[j], target.point_indices[t]);
  }
  return matches;
}

// Rejects hypotheses whose rotation moves +Z further than a given angle (the gravity prior).
class UprightChecker : public reg::CorrespondenceChecker {
 public:
  explicit UprightChecker(double max_tilt_degrees)
      : reg::CorrespondenceChecker(true), min_cosine_(std::cos(max_tilt_degrees * M_PI / 180.0)) {}
  bool Check(const Open3dCloud&, const Open3dCloud&, const reg::CorrespondenceSet&,
             const Eigen::Matrix4d& transformation) const override {
    return transformation(2, 2) >= min_cosine_;  // z component of R * e_z.
  }

 private:
  double min_cosine_;
};

// Sets the OpenMP thread count of the calling thread for a scope.
class ScopedOmpThreads {
 public:
  explicit ScopedOmpThreads(int threads) : previous_(omp_get_max_threads()) {
    omp_set_num_threads(threads);
  }
  ~ScopedOmpThreads() { omp_set_num_threads(previous_); }
  ScopedOmpThreads(const ScopedOmpThreads&) = delete;
  ScopedOmpThreads& operator=(const ScopedOmpThreads&) = delete;

 private:
  int previous_;
};

// A set down-sampled at `voxel`, with outward normals: what descriptors and registration see.
Open3dCloud PrepareCloud(const Points& points, double voxel, const ClassicalAlignOptions& options) {
  Open3dCloud cloud = ToOpen3d(VoxelDownsample(points, static_cast<float>(voxel)));
  EstimateOutwardNormals(options.normal_radius_voxels * voxel, options.normal_max_neighbours,
                         &cloud);
  return cloud;
}

// The registration's target frame: the CAD scaled per axis (in its own frame), then turned from
// +Y up to the scan's +Z up. Registration maps the object into this frame.
Points WorkingCad(const Points& cad, const Eigen::Vector3d& scale) {
  const Eigen::Matrix3f linear = (ZUpFromYUp() * scale.asDiagonal()).cast<float>();
  Points out;
  out.reserve(cad.size());
  for (const Vector3f& p : cad) out.push_back(linear * p);
  return out;
}

// scan_from_cad = inverse(working_from_object) * ZUpFromYUp * S.
Pose9 ScanFromCad(const Eigen::Matrix4d& working_from_object, const Eigen::Vector3d& scale) {
  const Eigen::Matrix3d rotation = working_from_object.topLeftCorner<3, 3>();
  const Eigen::Vector3d translation = working_from_object.topRightCorner<3, 1>();
  const Eigen::Matrix3d scan_rotation = rotation.transpose() * ZUpFromYUp();
  return Pose9(-rotation.transpose() * translation, Eigen::Quaterniond(scan_rotation), scale);
}

// The inverse of ScanFromCad's rigid part.
Eigen::Matrix4d WorkingFromObject(const Pose9& scan_from_cad) {
  const Eigen::Matrix3d rotation = ZUpFromYUp() * scan_from_cad.RotationMatrix().transpose();
  Eigen::Matrix4d working_from_object = Eigen::Matrix4d::Identity();
  working_from_object.topLeftCorner<3, 3>() = rotation;
  working_from_object.topRightCorner<3, 1>() = -rotation * scan_from_cad.translation;
  return working_from_object;
}

// When RANSAC finds nothing: the centroids aligned, no rotation.
Eigen::Matrix4d CentroidAlignment(const Open3dCloud& source, const Open3dCloud& target) {
  Eigen::Matrix4d working_from_object = Eigen::Matrix4d::Identity();
  working_from_object.topRightCorner<3, 1>() = target.GetCenter() - source.GetCenter();
  return working_from_object;
}

reg::RegistrationResult RunRansac(const Open3dCloud& source, const Open3dCloud& target,
                                  const reg::CorrespondenceSet& matches, double voxel,
                                  const ClassicalAlignOptions& options) {
  const double distance = options.ransac_distance_voxels * voxel;
  const reg::CorrespondenceCheckerBasedOnEdgeLength similar_edges(options.edge_length_similarity);
  const reg::CorrespondenceCheckerBasedOnDistance close_pairs(distance);
  const UprightChecker upright(options.max_tilt_degrees);
  std::vector<std::reference_wrapper<const reg::CorrespondenceChecker>> checkers = {similar_edges,
                                                                                    close_pairs};
  if (options.assume_gravity) checkers.push_back(upright);
  open3d::utility::random::Seed(static_cast<int>(MixBits(options.seed) & 0x7fffffff));
  return reg::RegistrationRANSACBasedOnCorrespondence(
      source, target, matches, distance, reg::TransformationEstimationPointToPoint(false), 3,
      checkers,
      reg::RANSACConvergenceCriteria(options.ransac_iterations, options.ransac_confidence));
}

Eigen::Matrix4d RefineIcp(const Open3dCloud& source, const Open3dCloud& target,
                          const Eigen::Matrix4d& initial, double voxel,
                          const ClassicalAlignOptions& options) {
  return reg::RegistrationICP(source, target, options.icp_distance_voxels * voxel, initial,
                              reg::TransformationEstimationPointToPlane(),
                              reg::ICPConvergenceCriteria(1e-6, 1e-6, options.icp_iterations))
      .transformation_;
}

// The box between the kTrim and 1 - kTrim quantiles of each coordinate: extents that stray
// points and noise barely move (min / max would grow by ~3.5 sigma of noise on each side).
struct TrimmedBox {
  Eigen::Vector3d center;
  Eigen::Vector3d extent;
};
TrimmedBox TrimmedBoxOf(const std::vector<Eigen::Vector3d>& points) {
  constexpr double kTrim = 0.01;
  const size_t low = static_cast<size_t>(kTrim * (points.size() - 1));
  const size_t high = points.size() - 1 - low;
  TrimmedBox box;
  std::vector<double> values(points.size());
  for (int axis = 0; axis < 3; ++axis) {
    for (size_t i = 0; i < points.size(); ++i) values[i] = points[i][axis];
    std::nth_element(values.begin(), values.begin() + low, values.end());
    const double min = values[low];
    std::nth_element(values.begin(), values.begin() + high, values.end());
    const double max = values[high];
    box.center[axis] = 0.5 * (min + max);
    box.extent[axis] = max - min;
  }
  return box;
}

// Per-axis scale from the object's trimmed extents along the CAD axes of `pose` over the CAD's;
// the CAD's box centre is moved onto the object's in those axes. Both sets are voxel-evened
// (`object` in the scan frame, `cad` in the CAD frame) so that the trimmed quantiles compare.
// Axes on which the CAD is flat keep their scale.
Pose9 PerAxisScaleFromExtents(const Open3dCloud& object, const std::vector<Eigen::Vector3d>& cad,
                              const Pose9& pose) {
  const Eigen::Matrix3d rotation = pose.RotationMatrix();
  std::vector<Eigen::Vector3d> in_cad_axes;
  in_cad_axes.reserve(object.points_.size());
  for (const Eigen::Vector3d& p : object.points_) {
    in_cad_axes.push_back(rotation.transpose() * (p - pose.translation));
  }
  const TrimmedBox object_box = TrimmedBoxOf(in_cad_axes);
  const TrimmedBox cad_box = TrimmedBoxOf(cad);
  Pose9 fitted = pose;
  for (int axis = 0; axis < 3; ++axis) {
    if (cad_box.extent[axis] > 1e-3 * cad_box.extent.norm()) {
      fitted.scale[axis] = object_box.extent[axis] / cad_box.extent[axis];
    }
  }
  fitted.translation += rotation * (object_box.center - fitted.scale.cwiseProduct(cad_box.center));
  return fitted;
}

// Step 8. A stretched object pulls the uniform-scale registration's rotation off by a few
// degrees, which in turn inflates the extents, so scale and ICP alternate for a few rounds.
// `target` is replaced by the CAD at the final scale.
Pose9 FitPerAxisScale(const Points& cad, const Open3dCloud& source, Pose9 pose, double voxel,
                      const ClassicalAlignOptions& options, Open3dCloud* target) {
  // The CAD evened at the object's resolution: voxel / scale in CAD units.
  const Open3dCloud cad_even =
      ToOpen3d(VoxelDownsample(cad, static_cast<float>(voxel / pose.scale.mean())));
  constexpr int kRounds = 3;
  for (int round = 0; round < kRounds; ++round) {
    pose = PerAxisScaleFromExtents(source, cad_even.points_, pose);
    *target = PrepareCloud(WorkingCad(cad, pose.scale), voxel, options);
    const Eigen::Matrix4d refined =
        RefineIcp(source, *target, WorkingFromObject(pose), voxel, options);
    pose = ScanFromCad(refined, pose.scale);
  }
  return pose;
}

}  // namespace

namespace {

constexpr EnumName<ClassicalDescriptor> kDescriptorNames[] = {
    {ClassicalDescriptor::kFpfh, "FPFH"},
    {ClassicalDescriptor::kShot, "SHOT"},
};

}  // namespace

const char* ClassicalDescriptorName(ClassicalDescriptor descriptor) {
  return EnumNameOr(kDescriptorNames, descriptor, "?");
}

// Any case: the CLI spells them "fpfh" / "shot", tables and logs "FPFH" / "SHOT".
ClassicalDescriptor ParseClassicalDescriptor(const std::string& name) {
  if (const auto descriptor = FindEnum(kDescriptorNames, name, /*ignore_case=*/true)) {
    return *descriptor;
  }
  throw InputError("", "unknown classical descriptor '" + name + "' (expected fpfh or shot)");
}

void ClassicalAlignOptions::Check() const {
  auto require = [](bool condition, const char* what) {
    CAOA_CHECK_INPUT(condition, "", "classical alignment options: " << what);
  };
  require(descriptor == ClassicalDescriptor::kFpfh || descriptor == ClassicalDescriptor::kShot,
          "unknown descriptor");
  require(
      scale_estimate == ClassicalScale::kSpread || scale_estimate == ClassicalScale::kBoxDiagonal,
      "unknown scale estimate");
  require(max_tilt_degrees > 0 && max_tilt_degrees <= 180, "max_tilt_degrees must be in (0, 180]");
  require(voxel_fraction > 0 && voxel_fraction <= 0.5, "voxel_fraction must be in (0, 0.5]");
  require(normal_radius_voxels > 0, "normal_radius_voxels must be positive");
  require(normal_max_neighbours >= 3, "normal_max_neighbours must be at least 3");
  require(feature_radius_voxels > 0, "feature_radius_voxels must be positive");
  require(feature_max_neighbours >= 3, "feature_max_neighbours must be at least 3");
  require(ransac_distance_voxels > 0, "ransac_distance_voxels must be positive");
  require(ransac_iterations >= 1, "ransac_iterations must be at least 1");
  require(ransac_confidence > 0 && ransac_confidence <= 1, "ransac_confidence must be in (0, 1]");
  require(edge_length_similarity > 0 && edge_length_similarity < 1,
          "edge_length_similarity must be in (0, 1)");
  require(icp_distance_voxels > 0, "icp_distance_voxels must be positive");
  require(icp_iterations >= 1, "icp_iterations must be at least 1");
}

double EstimateUniformScale(const Points& object, const Points& cad, ClassicalScale method) {
  CheckPointSet(object, "object");
  CheckPointSet(cad, "CAD");
  return UniformScale(object, cad, method);
}

ClassicalAlignResult AlignClassical(const Points& object, const Points& cad,
                                    const ClassicalAlignOptions& options) {
  const Timer timer;
  options.Check();
  ClassicalAlignResult result;
  result.initial_scale = EstimateUniformScale(object, cad, options.scale_estimate);
  const Eigen::Vector3d uniform_scale = Eigen::Vector3d::Constant(result.initial_scale);

  const double voxel = options.voxel_fraction * BoxDiagonal(object);
  const Open3dCloud source = PrepareCloud(object, voxel, options);
  Open3dCloud target = PrepareCloud(WorkingCad(cad, uniform_scale), voxel, options);
  const double feature_radius = options.feature_radius_voxels * voxel;
  const reg::CorrespondenceSet matches =
      MatchDescriptors(ComputeDescriptors(source, feature_radius, options),
                       ComputeDescriptors(target, feature_radius, options), options.mutual_filter);
  result.num_correspondences = static_cast<int>(matches.size());

  // Open3D's RANSAC threads share one generator, so the order of the draws (and the result)
  // would depend on scheduling, and its ICP sums per-thread partial normal equations in
  // completion order: one thread makes registration reproducible bit for bit.
  const ScopedOmpThreads one_thread(1);
  const reg::RegistrationResult ransac = RunRansac(source, target, matches, voxel, options);
  result.registered = ransac.fitness_ > 0;
  if (!result.registered) {
    result.scan_from_cad = ScanFromCad(CentroidAlignment(source, target), uniform_scale);
    result.seconds = timer.ElapsedSeconds();
    return result;
  }
  Eigen::Matrix4d working_from_object = ransac.transformation_;
  if (options.refine_icp) {
    working_from_object = RefineIcp(source, target, working_from_object, voxel, options);
  }
  result.scan_from_cad = ScanFromCad(working_from_object, uniform_scale);
  if (options.fit_per_axis_scale) {
    result.scan_from_cad =
        FitPerAxisScale(cad, source, result.scan_from_cad, voxel, options, &target);
  }
  const reg::RegistrationResult fit =
      reg::EvaluateRegistration(source, target, options.ransac_distance_voxels * voxel,
                                WorkingFromObject(result.scan_from_cad));
  result.fitness = fit.fitness_;
  result.inlier_rmse = fit.inlier_rmse_;
  result.seconds = timer.ElapsedSeconds();
  return result;
}

}  // namespace caoa
