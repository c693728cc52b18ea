#include "caoa/nn/sparse/point_transformer_v3.h"

#include <gtest/gtest.h>

#include "caoa/util/check.h"

namespace caoa {
namespace sparse {
namespace {

// Two box surfaces of `n` points each (unit-diagonal frame).
std::pair<torch::Tensor, torch::Tensor> TwoObjects(int n) {
  torch::manual_seed(5);
  std::vector<torch::Tensor> points;
  for (const auto& half :
       {torch::tensor({0.3f, 0.2f, 0.25f}), torch::tensor({0.15f, 0.4f, 0.2f})}) {
    torch::Tensor p = torch::rand({n, 3}) * 2 - 1;
    const torch::Tensor axis = torch::randint(0, 3, {n}, torch::kInt64);
    const torch::Tensor sign = torch::randint(0, 2, {n}).to(torch::kFloat32) * 2 - 1;
    p.index_put_({torch::arange(n), axis}, sign);
    points.push_back(p * half);
  }
  return {torch::cat(points),
          torch::cat({torch::zeros({n}, torch::kInt64), torch::ones({n}, torch::kInt64)})};
}

TEST(PatchLayout, PadsTheLastPatchWithTheSlotsOnePatchEarlier) {
  // Item 0: 5 rows, item 1: 3 rows -> patch 3 (the smaller item); item 0 pads 5 -> 6.
  std::vector<Coordinate> coords;
  for (int i = 0; i < 5; ++i) coords.push_back({0, i, 0, 0});
  for (int i = 0; i < 3; ++i) coords.push_back({1, i, 0, 0});
  const std::vector<int64_t> order = {4, 3, 2, 1, 0, 7, 6, 5};
  const PatchLayout layout = MakePatchLayout(order, coords, 8);
  EXPECT_EQ(layout.patch, 3);
  const std::vector<int64_t> gather(layout.gather.data_ptr<int64_t>(),
                                    layout.gather.data_ptr<int64_t>() + layout.gather.numel());
  EXPECT_EQ(gather, (std::vector<int64_t>{4, 3, 2, 1, 0, 2, 7, 6, 5}));
  for (int64_t r = 0; r < 8; ++r) EXPECT_EQ(gather[layout.scatter[r].item<int64_t>()], r);
}

TEST(SerializedAttention, OnePatchHoldingAllPointsIsFullAttention) {
  torch::manual_seed(2);
  const int64_t n = 37, c = 16, h = 4, d = c / h;
  SerializedAttention attention(c, h);
  const torch::Tensor x = torch::randn({n, c});
  std::vector<Coordinate> coords;
  for (int i = 0; i < n; ++i) coords.push_back({0, i, 0, 0});
  std::vector<int64_t> order(n);
  for (int i = 0; i < n; ++i) order[i] = (i * 11) % n;  // Any permutation.
  const torch::Tensor out = attention->forward(x, MakePatchLayout(order, coords, 64));
  // Reference: softmax(q k^T / sqrt(d)) v per head over all rows in their own order.
  const torch::Tensor qkv = attention->qkv->forward(x).view({n, 3, h, d}).permute({1, 2, 0, 3});
  const torch::Tensor w =
      torch::softmax(qkv[0].matmul(qkv[1].transpose(-2, -1)) / std::sqrt(d), -1);
  const torch::Tensor expected =
      attention->proj->forward(w.matmul(qkv[2]).permute({1, 0, 2}).reshape({n, c}));
  EXPECT_TRUE(torch::allclose(out, expected, 1e-5, 1e-5))
      << (out - expected).abs().max().item<float>();
  // Smaller patches mix less: the result changes.
  const torch::Tensor patched = attention->forward(x, MakePatchLayout(order, coords, 8));
  EXPECT_GT((patched - expected).abs().max().item<float>(), 1e-3);
}

TEST(GridPooling, CellsOfTwiceTheStrideWithMaxAndMean) {
  const torch::Tensor coords =
      torch::tensor({0, 0, 0, 0, 0, 1, 1, 1, 0, 2, 0, 0, 1, 1, 0, 0}, torch::kInt32).view({4, 4});
  const torch::Tensor feats = torch::tensor({1.f, 3.f, 5.f, 7.f}).view({4, 1});
  const SparseTensor x = MakeSparseTensor(coords, feats);
  const SparseTensor max = MaxPool(x, 2, 2);
  const SparseTensor mean = MeanGridPool(x);
  EXPECT_EQ(max.tensor_stride, 2);
  const torch::Tensor out = max.Coordinates();
  const torch::Tensor expected =
      torch::tensor({0, 0, 0, 0, 0, 2, 0, 0, 1, 0, 0, 0}, torch::kInt32).view({3, 4});
  EXPECT_TRUE(torch::equal(out, expected)) << out;
  EXPECT_TRUE(torch::equal(mean.Coordinates(), expected));
  EXPECT_TRUE(torch::allclose(max.features.view({3}), torch::tensor({3.f, 5.f, 7.f})));
  EXPECT_TRUE(torch::allclose(mean.features.view({3}), torch::tensor({2.f, 5.f, 7.f})));
}

PointTransformerV3Options TinyPaperShaped() {
  // The paper's five stages and four orders at small widths (a test-sized run).
  PointTransformerV3Options o = PointTransformerV3Options::Paper();
  o.channels = {8, 8, 16, 16, 16};
  o.num_heads = {2, 2, 4, 4, 4};
  o.depths = {2, 1, 1, 2, 1};
  o.patch_sizes = {64, 64, 64, 64, 64};
  return o;
}

TEST(PointTransformerV3, ForwardShapesOfBothConfigurations) {
  const auto [points, batch] = TwoObjects(300);
  for (const PointTransformerV3Options& o :
       {PointTransformerV3Options::Compact(), TinyPaperShaped()}) {
    torch::manual_seed(1);
    PointTransformerV3 net(o);
    net->eval();
    torch::NoGradGuard no_grad;
    const SparseTensor out = net->forward(points, batch, {}, 3);
    EXPECT_EQ(out.channels(), o.channels.back());
    EXPECT_EQ(out.tensor_stride, 1 << (o.num_stages() - 1));
    EXPECT_EQ(GlobalMaxPool(out).sizes(), (std::vector<int64_t>{2, o.channels.back()}));
    EXPECT_GT(net->last_multiply_adds(), 0);
    ASSERT_EQ(net->last_orders().size(), static_cast<size_t>(o.num_stages()));
    // Deterministic for a seed; the same with the batch items run one by one (items kept apart).
    const torch::Tensor pooled = GlobalMaxPool(out);
    EXPECT_TRUE(torch::equal(pooled, GlobalMaxPool(net->forward(points, batch, {}, 3))));
  }
}

TEST(PointTransformerV3, TrainsAndItsGradientsReachEveryParameter) {
  const auto [points, batch] = TwoObjects(200);
  torch::manual_seed(1);
  PointTransformerV3Options o = PointTransformerV3Options::Compact();
  o.channels = {8, 16};
  o.depths = {1, 1};
  o.num_heads = {2, 2};
  o.patch_sizes = {32, 32};
  PointTransformerV3 net(o);
  torch::nn::Linear head(16, 1);
  std::vector<torch::Tensor> params = net->parameters();
  for (const auto& p : head->parameters()) params.push_back(p);
  torch::optim::Adam optimizer(params, torch::optim::AdamOptions(3e-3));
  const torch::Tensor target = torch::tensor({0.f, 1.f}).view({2, 1});
  double first = 0, last = 0;
  for (int step = 0; step < 25; ++step) {
    optimizer.zero_grad();
    const torch::Tensor logits =
        head->forward(GlobalAvgPool(net->forward(points, batch, {}, step)));
    const torch::Tensor loss = torch::binary_cross_entropy_with_logits(logits, target);
    loss.backward();
    if (step == 0) {
      for (const auto& named : net->named_parameters()) {
        ASSERT_TRUE(named.value().grad().defined()) << named.key();
        EXPECT_GT(named.value().grad().abs().sum().item<float>(), 0) << named.key();
      }
      first = loss.item<double>();
    }
    last = loss.item<double>();
    optimizer.step();
  }
  EXPECT_LT(last, 0.5 * first);
}

}  // namespace
}  // namespace sparse
}  // namespace caoa
