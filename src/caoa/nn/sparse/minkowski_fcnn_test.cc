#include "caoa/nn/sparse/minkowski_fcnn.h"

#include <gtest/gtest.h>

#include "caoa/util/check.h"

namespace caoa {
namespace sparse {
namespace {

// Two objects of 1,500 points each on the surfaces of boxes of different proportions, in a unit
// diagonal frame.
std::pair<torch::Tensor, torch::Tensor> TwoObjects() {
  torch::manual_seed(3);
  std::vector<torch::Tensor> points;
  for (const auto& half :
       {torch::tensor({0.3f, 0.2f, 0.25f}), torch::tensor({0.15f, 0.4f, 0.2f})}) {
    torch::Tensor p = torch::rand({1500, 3}) * 2 - 1;
    // Push one coordinate of each point onto a face: a box surface.
    const torch::Tensor axis = torch::randint(0, 3, {1500}, torch::kInt64);
    const torch::Tensor sign = torch::randint(0, 2, {1500}).to(torch::kFloat32) * 2 - 1;
    p.index_put_({torch::arange(1500), axis}, sign);
    points.push_back(p * half);
  }
  const torch::Tensor batch =
      torch::cat({torch::zeros({1500}, torch::kInt64), torch::ones({1500}, torch::kInt64)});
  return {torch::cat(points), batch};
}

int64_t ExpectedParameters(const MinkowskiFcnnOptions& o) {
  const auto& c = o.channels;
  const int64_t e = o.embedding_channels;
  int64_t n = o.in_channels * c[0] + 2 * c[0];  // mlp1: Linear without bias, BN weight and bias.
  const std::vector<std::pair<int64_t, int64_t>> convs = {
      {c[0], c[1]},   {c[1], c[2]}, {c[2], c[3]}, {c[3], c[4]}, {c[1] + c[2] + c[3] + c[4], e / 4},
      {e / 4, e / 2}, {e / 2, e}};
  for (const auto& [in, out] : convs) n += 27 * in * out + 2 * out;
  int64_t width = 2 * e;
  for (int hidden : o.head_channels) {
    n += width * hidden + 2 * hidden;
    width = hidden;
  }
  return n + width * o.out_channels + o.out_channels;
}

TEST(MinkowskiFcnn, ForwardAndBackwardShapesForBothConfigurations) {
  const auto [points, batch] = TwoObjects();
  for (const MinkowskiFcnnOptions& options :
       {MinkowskiFcnnOptions::Compact(), MinkowskiFcnnOptions::Paper()}) {
    torch::manual_seed(1);
    MinkowskiFcnn net(options);
    EXPECT_EQ(CountParameters(*net), ExpectedParameters(options));
    net->train();
    const torch::Tensor out = net->forward(points, batch);
    ASSERT_EQ(out.sizes(), (std::vector<int64_t>{2, options.out_channels}));
    EXPECT_TRUE(torch::isfinite(out).all().item<bool>());
    out.pow(2).sum().backward();
    for (const auto& p : net->named_parameters()) {
      ASSERT_TRUE(p.value().grad().defined()) << p.key();
      EXPECT_GT(p.value().grad().abs().sum().item<double>(), 0.0) << p.key();
    }
    EXPECT_GT(net->last_voxels(), 100);
    EXPECT_GT(net->last_multiply_adds(), 0);
  }
  EXPECT_EQ(MinkowskiFcnnOptions::Paper().channels, (std::vector<int>{32, 48, 64, 96, 128}));
  EXPECT_EQ(MinkowskiFcnnOptions::Paper().embedding_channels, 1024);
}

TEST(MinkowskiFcnn, InEvaluationEachItemIsEncodedAsAlone) {
  const auto [points, batch] = TwoObjects();
  torch::manual_seed(2);
  MinkowskiFcnn net(MinkowskiFcnnOptions::Compact());
  net->eval();
  torch::NoGradGuard no_grad;
  const torch::Tensor both = net->forward(points, batch);
  const torch::Tensor second = net->forward(points.slice(0, 1500), {});
  EXPECT_LT((both[1] - second[0]).abs().max().item<double>(), 1e-5);
  EXPECT_GT((both[0] - both[1]).abs().max().item<double>(), 1e-4);  // Different objects differ.
}

TEST(MinkowskiFcnn, RejectsBadOptionsAndInputs) {
  MinkowskiFcnnOptions options = MinkowskiFcnnOptions::Compact();
  options.channels = {16, 24};
  EXPECT_THROW(MinkowskiFcnn{options}, Error);
  MinkowskiFcnn net(MinkowskiFcnnOptions::Compact());
  EXPECT_THROW(net->forward(torch::zeros({10, 2})), Error);
  EXPECT_THROW(net->forward(torch::zeros({10, 3}), {}, torch::zeros({10, 4})), Error);
}

}  // namespace
}  // namespace sparse
}  // namespace caoa
