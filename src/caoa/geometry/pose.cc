#include "caoa/geometry/pose.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "caoa/util/check.h"

namespace caoa {

Pose9::Pose9(const Eigen::Vector3d& t, const Eigen::Quaterniond& q, const Eigen::Vector3d& s)
    : translation(t), rotation(q.normalized()), scale(s) {}

Pose9 Pose9::FromWxyz(const Eigen::Vector3d& t, const std::array<double, 4>& wxyz,
                      const Eigen::Vector3d& s) {
  const Eigen::Quaterniond q(wxyz[0], wxyz[1], wxyz[2], wxyz[3]);
  CAOA_CHECK(std::isfinite(q.norm()) && q.norm() > 1e-12) << "zero or non-finite quaternion";
  return Pose9(t, q, s);
}

std::array<double, 4> Pose9::RotationWxyz() const {
  return {rotation.w(), rotation.x(), rotation.y(), rotation.z()};
}

Eigen::Matrix4d Pose9::Matrix() const {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.topLeftCorner<3, 3>() = RotationMatrix() * scale.asDiagonal();
  m.topRightCorner<3, 1>() = translation;
  return m;
}

Eigen::Matrix4d Pose9::MatrixCentered(const Eigen::Vector3d& center) const {
  Eigen::Matrix4d shift = Eigen::Matrix4d::Identity();
  shift.topRightCorner<3, 1>() = -center;
  return Matrix() * shift;
}

bool IsFlatScale(const Eigen::Vector3d& scale) {
  const Eigen::Vector3d magnitude = scale.cwiseAbs();
  return magnitude.minCoeff() <= kFlatScaleRatio * magnitude.maxCoeff();
}

Pose9 Pose9::FromMatrix(const Eigen::Matrix4d& matrix) {
  CAOA_CHECK(matrix.allFinite()) << "non-finite matrix";
  const Eigen::Matrix3d linear = matrix.topLeftCorner<3, 3>();
  Eigen::Vector3d scale = linear.colwise().norm().transpose();
  const double largest = scale.maxCoeff();
  // A flat pose (IsFlatScale) is valid (the benchmark scores it); the direction of its nearly
  // zero column is rebuilt from the other two (the cross product of the other normalised
  // columns), which equals the normalised column wherever that is well defined.
  int flat_axis = -1;
  for (int k = 0; k < 3; ++k) {
    if (scale[k] > kFlatScaleRatio * largest) continue;
    CAOA_CHECK(flat_axis < 0 && largest > 0)
        << "degenerate matrix: more than one axis scaled to (nearly) zero, scale "
        << scale.transpose();
    flat_axis = k;
  }
  Eigen::Matrix3d rotation;
  for (int k = 0; k < 3; ++k) {
    if (k != flat_axis) rotation.col(k) = linear.col(k) / scale[k];
  }
  if (flat_axis >= 0) {
    const int a = (flat_axis + 1) % 3, b = (flat_axis + 2) % 3;
    rotation.col(flat_axis) = rotation.col(a).cross(rotation.col(b)).normalized();
  }
  if (rotation.determinant() < 0) {
    scale.x() = -scale.x();
    rotation.col(0) = -rotation.col(0);
  }
  Pose9 pose;
  pose.translation = matrix.topRightCorner<3, 1>();
  pose.rotation = Eigen::Quaterniond(rotation).normalized();
  pose.scale = scale;
  return pose;
}

Eigen::Matrix4d Pose9::InverseMatrix() const {
  Eigen::Matrix4d inverse = Eigen::Matrix4d::Identity();
  const Eigen::Matrix3d linear_inverse = scale.cwiseInverse().asDiagonal() *
                                         RotationMatrix().transpose();
  inverse.topLeftCorner<3, 3>() = linear_inverse;
  inverse.topRightCorner<3, 1>() = -linear_inverse * translation;
  return inverse;
}

Eigen::Vector3d Pose9::Apply(const Eigen::Vector3d& point) const {
  return translation + rotation * scale.cwiseProduct(point);
}

bool Pose9::IsFinite() const {
  return translation.allFinite() && rotation.coeffs().allFinite() && scale.allFinite();
}

std::string Pose9::ToString() const {
  std::ostringstream out;
  out << "t=[" << translation.transpose() << "] q(wxyz)=[" << rotation.w() << " "
      << rotation.x() << " " << rotation.y() << " " << rotation.z() << "] s=["
      << scale.transpose() << "]";
  return out.str();
}

Pose9 Compose(const Eigen::Matrix4d& a_from_b, const Eigen::Matrix4d& b_from_c) {
  return Pose9::FromMatrix(a_from_b * b_from_c);
}

double RotationErrorDegrees(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  const double dot = std::clamp(std::abs(a.normalized().coeffs().dot(b.normalized().coeffs())),
                                -1.0, 1.0);
  return 2.0 * std::acos(dot) * 180.0 / M_PI;
}

Eigen::Quaterniond RotationAboutY(double angle_rad) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(angle_rad, Eigen::Vector3d::UnitY()));
}

Eigen::Matrix4d CameraLookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
                             const Eigen::Vector3d& up, double roll_rad) {
  Eigen::Vector3d forward = target - eye;
  CAOA_CHECK(forward.norm() > 1e-9) << "CameraLookAt: eye and target coincide";
  forward.normalize();
  CAOA_CHECK(up.norm() > 1e-9) << "CameraLookAt: zero up vector";
  Eigen::Vector3d reference = up.normalized();
  // Looking along `up` leaves "up in the image" undefined: take any axis across the view.
  if (std::abs(forward.dot(reference)) > 0.999) {
    reference = std::abs(forward.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitZ();
  }
  // Camera +Y points down in the image: the component of -up across the view direction.
  Eigen::Vector3d down = (-reference + reference.dot(forward) * forward).normalized();
  Eigen::Vector3d right = down.cross(forward);
  const Eigen::AngleAxisd roll(roll_rad, forward);
  right = roll * right;
  down = roll * down;
  Eigen::Matrix4d pose = Eigen::Matrix4d::Identity();
  pose.block<3, 1>(0, 0) = right;
  pose.block<3, 1>(0, 1) = down;
  pose.block<3, 1>(0, 2) = forward;
  pose.block<3, 1>(0, 3) = eye;
  return pose;
}

}  // namespace caoa
