#include "caoa/geometry/pose.h"

#include <gtest/gtest.h>

#include "caoa/util/check.h"
#include "caoa/util/random.h"

namespace caoa {
namespace {

Pose9 RandomPose(Rng* rng) {
  const Eigen::Quaterniond q(rng->Normal(), rng->Normal(), rng->Normal(), rng->Normal());
  return Pose9(Eigen::Vector3d(rng->Uniform(-3, 3), rng->Uniform(-3, 3), rng->Uniform(-3, 3)), q,
               Eigen::Vector3d(rng->Uniform(0.2, 2), rng->Uniform(0.2, 2), rng->Uniform(0.2, 2)));
}

TEST(Pose9, MatrixIsTranslationRotationScale) {
  const Pose9 pose(Eigen::Vector3d(1, 2, 3), Eigen::Quaterniond(RotationAboutY(M_PI / 2)),
                   Eigen::Vector3d(2, 3, 4));
  // S first: (1,0,0) -> (2,0,0); R about Y by 90 deg: (2,0,0) -> (0,0,-2); then T.
  const Eigen::Vector4d p = pose.Matrix() * Eigen::Vector4d(1, 0, 0, 1);
  EXPECT_NEAR(p.x(), 1, 1e-12);
  EXPECT_NEAR(p.y(), 2, 1e-12);
  EXPECT_NEAR(p.z(), 1, 1e-12);
  EXPECT_TRUE(pose.Apply(Eigen::Vector3d(1, 0, 0)).isApprox(p.head<3>()));
}

TEST(Pose9, DecomposeInvertsCompose) {
  Rng rng(3);
  for (int i = 0; i < 100; ++i) {
    const Pose9 pose = RandomPose(&rng);
    const Pose9 back = Pose9::FromMatrix(pose.Matrix());
    EXPECT_TRUE(back.translation.isApprox(pose.translation, 1e-10));
    EXPECT_TRUE(back.scale.isApprox(pose.scale, 1e-10));
    EXPECT_LT(RotationErrorDegrees(back.rotation, pose.rotation), 1e-4);  // acos near 1.
    EXPECT_TRUE(back.Matrix().isApprox(pose.Matrix(), 1e-10));
  }
}

TEST(Pose9, WxyzOrderAndNormalisation) {
  const Pose9 pose = Pose9::FromWxyz(Eigen::Vector3d::Zero(), {2, 0, 0, 0}, Eigen::Vector3d::Ones());
  const auto q = pose.RotationWxyz();
  EXPECT_DOUBLE_EQ(q[0], 1.0);
  EXPECT_THROW(Pose9::FromWxyz(Eigen::Vector3d::Zero(), {0, 0, 0, 0}, Eigen::Vector3d::Ones()),
               Error);
  // [qw, qx, qy, qz] = [cos 45, 0, sin 45, 0] is 90 degrees about +Y.
  const Pose9 y90 = Pose9::FromWxyz(Eigen::Vector3d::Zero(), {M_SQRT1_2, 0, M_SQRT1_2, 0},
                                    Eigen::Vector3d::Ones());
  EXPECT_TRUE(y90.Apply(Eigen::Vector3d(1, 0, 0)).isApprox(Eigen::Vector3d(0, 0, -1), 1e-12));
}

TEST(Pose9, InverseAndNamedComposition) {
  Rng rng(5);
  const Pose9 world_from_scan = RandomPose(&rng);
  const Pose9 world_from_cad = RandomPose(&rng);
  EXPECT_TRUE((world_from_scan.InverseMatrix() * world_from_scan.Matrix())
                  .isApprox(Eigen::Matrix4d::Identity(), 1e-10));
  const Eigen::Matrix4d scan_from_world = world_from_scan.InverseMatrix();
  const Eigen::Matrix4d scan_from_cad = scan_from_world * world_from_cad.Matrix();
  const Eigen::Vector3d cad_point(0.1, 0.2, 0.3);
  const Eigen::Vector3d in_world = world_from_cad.Apply(cad_point);
  const Eigen::Vector4d in_scan = scan_from_cad * cad_point.homogeneous();
  EXPECT_TRUE(world_from_scan.Apply(in_scan.head<3>()).isApprox(in_world, 1e-9));
}

TEST(Pose9, UniformScaleCompositionIsExact) {
  const Pose9 a(Eigen::Vector3d(1, 0, 0), Eigen::Quaterniond(RotationAboutY(0.3)),
                Eigen::Vector3d::Constant(2));
  const Pose9 b(Eigen::Vector3d(0, 1, 0), Eigen::Quaterniond(Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitX())),
                Eigen::Vector3d::Constant(0.5));
  const Pose9 ab = Compose(a.Matrix(), b.Matrix());
  EXPECT_TRUE(ab.Matrix().isApprox(a.Matrix() * b.Matrix(), 1e-12));
  EXPECT_TRUE(ab.scale.isApprox(Eigen::Vector3d::Ones(), 1e-12));
}

TEST(Pose9, CenteredMatrixShiftsByMinusCenter) {
  const Pose9 pose(Eigen::Vector3d(1, 2, 3), Eigen::Quaterniond(RotationAboutY(0.7)),
                   Eigen::Vector3d(1, 2, 3));
  const Eigen::Vector3d center(0.1, -0.2, 0.05);
  const Pose9 centered = Pose9::FromMatrix(pose.MatrixCentered(center));
  // t = t0 - R0 S0 center.
  const Eigen::Vector3d expected = pose.translation - pose.RotationMatrix() * pose.scale.cwiseProduct(center);
  EXPECT_TRUE(centered.translation.isApprox(expected, 1e-12));
  EXPECT_TRUE(centered.scale.isApprox(pose.scale, 1e-12));
}

TEST(Pose9, ReflectionKeptInScaleSign) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m(0, 0) = -2;
  const Pose9 pose = Pose9::FromMatrix(m);
  EXPECT_TRUE(pose.Matrix().isApprox(m));
  EXPECT_LT(pose.scale.x(), 0);
}

TEST(Pose9, FlatAxisOfRealAnnotationsDecomposes) {
  // A display of the real S2C annotations: one scale component near 1e-12.
  const Pose9 pose(Eigen::Vector3d(0.5, -1, 2), Eigen::Quaterniond(0.9, 0.1, -0.3, 0.2),
                   Eigen::Vector3d(0.8, 1e-12, 0.6));
  const Pose9 back = Pose9::FromMatrix(pose.Matrix());
  EXPECT_TRUE(back.translation.isApprox(pose.translation, 1e-12));
  EXPECT_NEAR(back.scale.y(), 1e-12, 1e-20);
  EXPECT_NEAR(RotationErrorDegrees(back.rotation, pose.rotation), 0.0, 1e-4);
  // An exact zero too, and a flat x or z axis.
  for (int axis = 0; axis < 3; ++axis) {
    Eigen::Vector3d scale(0.8, 1.1, 0.6);
    scale[axis] = 0.0;
    const Pose9 flat(pose.translation, pose.rotation, scale);
    const Pose9 decomposed = Pose9::FromMatrix(flat.Matrix());
    EXPECT_EQ(decomposed.scale[axis], 0.0);
    EXPECT_NEAR(RotationErrorDegrees(decomposed.rotation, pose.rotation), 0.0, 1e-4) << axis;
  }
  // Two flat axes leave the rotation undefined; NaN is no pose.
  Eigen::Matrix4d two_flat = Eigen::Matrix4d::Identity();
  two_flat(0, 0) = two_flat(1, 1) = 1e-14;
  EXPECT_THROW(Pose9::FromMatrix(two_flat), Error);
  Eigen::Matrix4d with_nan = Eigen::Matrix4d::Identity();
  with_nan(0, 3) = NAN;
  EXPECT_THROW(Pose9::FromMatrix(with_nan), Error);
}

TEST(RotationError, MatchesAngle) {
  EXPECT_NEAR(RotationErrorDegrees(Eigen::Quaterniond::Identity(), RotationAboutY(M_PI / 6)), 30.0,
              1e-9);
  // q and -q are the same rotation.
  const Eigen::Quaterniond q = RotationAboutY(0.5);
  const Eigen::Quaterniond minus_q(-q.w(), -q.x(), -q.y(), -q.z());
  EXPECT_NEAR(RotationErrorDegrees(q, minus_q), 0.0, 1e-6);
}

}  // namespace
}  // namespace caoa
