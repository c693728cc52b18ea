// Tensor-level tests: the SO(3) projection, the Chamfer loss and boundary checks.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include "caoa/align/torch_ops.h"
#include "caoa/nn/point_ops.h"
#include "caoa/util/check.h"

namespace caoa {
namespace {

TEST(ProjectToSO3Test, ReturnsProperRotations) {
  torch::manual_seed(3);
  const torch::Tensor m = torch::randn({64, 3, 3});
  const torch::Tensor r = ProjectToSO3(m);
  const torch::Tensor identity = torch::eye(3).expand({64, 3, 3});
  EXPECT_LT((torch::bmm(r, r.transpose(1, 2)) - identity).abs().max().item<float>(), 1e-5);
  EXPECT_LT((torch::linalg_det(r) - 1.0).abs().max().item<float>(), 1e-5);
}

TEST(ProjectToSO3Test, IsIdentityOnRotations) {
  torch::manual_seed(4);
  const torch::Tensor rotations = ProjectToSO3(torch::randn({16, 3, 3}));
  EXPECT_LT((ProjectToSO3(rotations) - rotations).abs().max().item<float>(), 1e-5);
  // A reflection is mapped to a rotation, not kept.
  const torch::Tensor reflection = torch::diag(torch::tensor({1.0f, 1.0f, -1.0f})).unsqueeze(0);
  EXPECT_NEAR(torch::linalg_det(ProjectToSO3(reflection))[0].item<float>(), 1.0, 1e-5);
}

TEST(ProjectToSO3Test, BackwardMatchesFiniteDifferences) {
  torch::manual_seed(5);
  const torch::Tensor m = torch::randn({1, 3, 3}, torch::kFloat32);
  const torch::Tensor weights = torch::randn({1, 3, 3});
  torch::Tensor input = m.clone().requires_grad_(true);
  (ProjectToSO3(input) * weights).sum().backward();
  const torch::Tensor analytic = input.grad();
  const double h = 1e-3;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      torch::Tensor plus = m.clone(), minus = m.clone();
      plus[0][i][j] += h;
      minus[0][i][j] -= h;
      const double numeric = ((ProjectToSO3(plus) * weights).sum().item<double>() -
                              (ProjectToSO3(minus) * weights).sum().item<double>()) /
                             (2 * h);
      EXPECT_NEAR(analytic[0][i][j].item<double>(), numeric, 2e-2) << i << "," << j;
    }
  }
  // Near the identity (equal singular values) the gradient stays finite.
  torch::Tensor near_identity = (torch::eye(3).unsqueeze(0) + 1e-7 * weights).requires_grad_(true);
  (ProjectToSO3(near_identity) * weights).sum().backward();
  EXPECT_TRUE(torch::isfinite(near_identity.grad()).all().item<bool>());
}

torch::Tensor ChamferLoss(const torch::Tensor& a, const torch::Tensor& b) {
  return ChamferL2PerSample(a, b, ChamferKernel::kDistanceMatrix);  // OCAM's loss.
}

TEST(ChamferLossTest, MatchesBruteForceAndIsZeroOnIdenticalSets) {
  torch::manual_seed(6);
  const torch::Tensor a = torch::rand({2, 30, 3});
  const torch::Tensor b = torch::rand({2, 20, 3});
  EXPECT_LT(ChamferLoss(a, a).abs().max().item<float>(), 1e-6);
  const torch::Tensor loss = ChamferLoss(a, b);
  // Both kernels compute the same CD-L2 (they round differently).
  EXPECT_LT((ChamferL2PerSample(a, b) - loss).abs().max().item<float>(), 1e-5);
  for (int k = 0; k < 2; ++k) {
    double ab = 0, ba = 0;
    for (int i = 0; i < 30; ++i) ab += (b[k] - a[k][i]).pow(2).sum(1).min().item<double>();
    for (int j = 0; j < 20; ++j) ba += (a[k] - b[k][j]).pow(2).sum(1).min().item<double>();
    EXPECT_NEAR(loss[k].item<double>(), ab / 30 + ba / 20, 1e-5);
  }
}

TEST(TensorChecksTest, RejectWrongShapesTypesAndSizes) {
  EXPECT_THROW(ChamferLoss(torch::rand({2, 10, 2}), torch::rand({2, 10, 2})), Error);
  EXPECT_THROW(ChamferLoss(torch::rand({2, 10, 3}), torch::rand({3, 10, 3})), Error);
  EXPECT_THROW(ChamferLoss(torch::rand({2, 10, 3}, torch::kFloat64), torch::rand({2, 10, 3})),
               Error);
  EXPECT_THROW(ProjectToSO3(torch::rand({2, 3, 4})), Error);
  EXPECT_THROW(ProjectToSO3(torch::Tensor()), Error);
  EXPECT_NO_THROW(CheckTensor(torch::rand({4, 7, 3}), {-1, 7, 3}, "x"));
}

}  // namespace
}  // namespace caoa
