// 9-DoF poses (translation, rotation, per-axis scale) in the Scan2CAD conventions.
//
// A pose maps points of a source frame into a target frame as M = T * R * S (scale first, then
// rotation, then translation). Quaternions are stored and serialised as [qw, qx, qy, qz].
// Variables holding transforms are named target_from_source (scan_from_cad, world_from_scan), so
// that compositions read left to right: scan_from_cad = scan_from_world * world_from_cad.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <string>

namespace caoa {

// Real Scan2CAD / S2C-Completion annotations hold models with one scale component nearly zero
// (74 models in 58 of the 1,505 real S2C scans, mostly displays whose thickness is scaled by
// ~1e-12; the next smallest ratio is 0.016). Flat: the smallest |scale| component is at most
// kFlatScaleRatio times the largest. Pose9::FromMatrix rebuilds such an axis; the benchmark
// scores a flat model as it is; the dataset builders skip it (a flat CAD is no training target).
constexpr double kFlatScaleRatio = 1e-6;
bool IsFlatScale(const Eigen::Vector3d& scale);

struct Pose9 {
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();  // Kept normalised.
  Eigen::Vector3d scale = Eigen::Vector3d::Ones();

  Pose9() = default;
  Pose9(const Eigen::Vector3d& t, const Eigen::Quaterniond& q, const Eigen::Vector3d& s);

  // From [qw, qx, qy, qz]; the quaternion is normalised. Throws caoa::Error on a zero quaternion.
  static Pose9 FromWxyz(const Eigen::Vector3d& t, const std::array<double, 4>& wxyz,
                        const Eigen::Vector3d& s);
  std::array<double, 4> RotationWxyz() const;

  Eigen::Matrix3d RotationMatrix() const { return rotation.toRotationMatrix(); }
  // T * R * S.
  Eigen::Matrix4d Matrix() const;
  // T * R * S * T(-center): the Scan2CAD benchmark's model matrix, which places the centre of the
  // CAD model's bounding box (given in the CAD frame) rather than the CAD origin.
  Eigen::Matrix4d MatrixCentered(const Eigen::Vector3d& center) const;

  // Decomposes an affine 4x4 matrix exactly as Scan2CAD's SE3.decompose_mat4: scale = column
  // norms of the linear part, rotation = the normalised columns. A reflection (negative
  // determinant) is kept in the sign of scale.x so that Matrix() reproduces the input.
  static Pose9 FromMatrix(const Eigen::Matrix4d& matrix);

  // Inverse of the transform, as a matrix (a 9-DoF pose with non-uniform scale is not closed
  // under inversion when R is not axis-aligned).
  Eigen::Matrix4d InverseMatrix() const;

  Eigen::Vector3d Apply(const Eigen::Vector3d& point) const;
  bool IsFinite() const;
  std::string ToString() const;
};

// Composition of frames: returns the pose of a_from_c given a_from_b and b_from_c, decomposed from
// the matrix product. Exact for uniform scale; for non-uniform scale with a rotation in between
// the product can hold shear, which the decomposition drops (as Scan2CAD's does).
Pose9 Compose(const Eigen::Matrix4d& a_from_b, const Eigen::Matrix4d& b_from_c);

// Rotation angle between two rotations in degrees: 2 acos(|<q1, q2>|), with the dot product
// clamped to [-1, 1] (Scan2CAD's calc_rotation_diff).
double RotationErrorDegrees(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b);

// Rotation by `angle_rad` about the +Y axis (the up axis of ShapeNet and Scan2CAD CAD frames).
Eigen::Quaterniond RotationAboutY(double angle_rad);

// The pose (target_from_camera, OpenCV axes: +Z forward, +X right, +Y down) of a camera at `eye` looking at `target`, with `up` pointing up in the
// image (towards -Y of the camera), then rolled by `roll_rad` about the optical axis. When the
// view direction is parallel to `up`, another reference axis is used. Throws caoa::Error when
// eye and target coincide.
Eigen::Matrix4d CameraLookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
                             const Eigen::Vector3d& up = Eigen::Vector3d::UnitY(),
                             double roll_rad = 0.0);

}  // namespace caoa
