// The sparse engine against LibTorch's dense Conv3d / ConvTranspose3d on the same occupied voxels
// (forward and gradients), batches, determinism, pooling, voxelisation and bad inputs.
#include "caoa/nn/sparse/sparse_conv.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <iostream>
#include <string>

#include "caoa/util/check.h"

namespace caoa {
namespace sparse {
namespace {

constexpr double kTolerance = 1e-5;

std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

// Largest |a - b| relative to max(1, max |b|).
double RelativeError(const torch::Tensor& a, const torch::Tensor& b) {
  const double scale = std::max(1.0, b.abs().max().item<double>());
  return (a - b).abs().max().item<double>() / scale;
}

// Occupied voxels of a batch of grids^3 grids (each cell with probability `occupancy`, at least
// one per item) with N(0, 1) features; rows in a random order.
SparseTensor RandomInput(int batch, int grid, double occupancy, int channels, uint64_t seed) {
  torch::manual_seed(seed);
  torch::Tensor mask = torch::rand({batch, grid, grid, grid}) < occupancy;
  mask.index_put_({torch::indexing::Slice(), 0, 0, 0}, true);
  torch::Tensor coordinates = mask.nonzero().to(torch::kInt32);
  coordinates = coordinates.index_select(0, torch::randperm(coordinates.size(0)));
  return MakeSparseTensor(coordinates, torch::randn({coordinates.size(0), channels}));
}

// Dense [B, C, G, G, G] grid with the features at coordinates / step, zeros elsewhere.
torch::Tensor ToDense(const SparseTensor& x, int batch, int grid, int step) {
  torch::Tensor dense = torch::zeros({batch, grid, grid, grid, x.channels()});
  const torch::Tensor c = x.Coordinates().to(torch::kInt64);
  dense.index_put_({c.select(1, 0), c.select(1, 1).div(step, "floor"),
                    c.select(1, 2).div(step, "floor"), c.select(1, 3).div(step, "floor")},
                   x.features.detach());
  return dense.permute({0, 4, 1, 2, 3}).contiguous();
}

// Rows of a dense [B, C, G, G, G] output at the sparse tensor's coordinates / step.
torch::Tensor SampleDense(const torch::Tensor& dense, const SparseTensor& at, int step) {
  const torch::Tensor c = at.Coordinates().to(torch::kInt64);
  return dense.permute({0, 2, 3, 4, 1})
      .index({c.select(1, 0), c.select(1, 1).div(step, "floor"), c.select(1, 2).div(step, "floor"),
              c.select(1, 3).div(step, "floor")});
}

struct ConvCase {
  int kernel_size;
  int stride;
  int dilation;
  bool transposed;
  SparseConvAlgorithm algorithm;
};

std::string CaseName(const ConvCase& c) {
  return StrCat(
      c.transposed ? "transposed" : "conv", " k", c.kernel_size, " s", c.stride, " d", c.dilation,
      c.algorithm == SparseConvAlgorithm::kSingleGemm ? " single-gemm" : " gather-scatter");
}

// Forward, input-feature gradient and weight gradient of the sparse convolution against the dense
// one, with a random output gradient. Returns the largest of the three errors.
double ExpectMatchesDense(const ConvCase& c) {
  SCOPED_TRACE(CaseName(c));
  const int batch = 2, grid = 8, c_in = 4, c_out = 5;
  const int k = c.kernel_size, volume = k * k * k;
  SparseTensor fine = RandomInput(batch, grid, 0.25, c_in, 11);
  SparseTensor x = fine;
  int in_step = 1, out_step = c.stride;
  if (c.transposed) {
    // The input lives on the coarse coordinates a strided convolution made.
    SparseConv3d down(SparseConv3dOptions(c_in, c_in, k).stride(c.stride));
    const SparseTensor coarse = down->forward(fine);
    x = coarse.WithFeatures(torch::randn({coarse.size(), c_in}));
    in_step = c.stride;
    out_step = 1;
  }
  x.features.requires_grad_(true);
  SparseConv3d conv(SparseConv3dOptions(c_in, c_out, k)
                        .stride(c.stride)
                        .dilation(c.dilation)
                        .transposed(c.transposed)
                        .algorithm(c.algorithm));
  const int in_grid = grid / in_step;
  torch::Tensor dense_in = ToDense(x, batch, in_grid, in_step).requires_grad_(true);
  torch::Tensor dense_weight;
  torch::Tensor dense_out;
  const int padding = k % 2 == 1 ? c.dilation * (k - 1) / 2 : 0;
  if (c.transposed) {
    torch::nn::ConvTranspose3d dense(torch::nn::ConvTranspose3dOptions(c_in, c_out, k)
                                         .stride(c.stride)
                                         .padding(padding)
                                         .output_padding(k % 2 == 1 ? c.stride - 1 : 0)
                                         .bias(false));
    torch::NoGradGuard no_grad;
    conv->weight.copy_(dense->weight.permute({2, 3, 4, 0, 1}).reshape({volume, c_in, c_out}));
    dense_weight = dense->weight;
  } else {
    torch::nn::Conv3d dense(torch::nn::Conv3dOptions(c_in, c_out, k)
                                .stride(c.stride)
                                .padding(padding)
                                .dilation(c.dilation)
                                .bias(false));
    torch::NoGradGuard no_grad;
    conv->weight.copy_(dense->weight.permute({2, 3, 4, 1, 0}).reshape({volume, c_in, c_out}));
    dense_weight = dense->weight;
  }
  if (c.transposed) {
    dense_out = torch::conv_transpose3d(dense_in, dense_weight, {}, c.stride, padding,
                                        k % 2 == 1 ? c.stride - 1 : 0);
  } else {
    dense_out = torch::conv3d(dense_in, dense_weight, {}, c.stride, padding, c.dilation);
  }
  const SparseTensor y = conv->forward(x);
  EXPECT_EQ(y.tensor_stride, c.transposed ? 1 : c.stride);
  EXPECT_GT(y.size(), 0);
  if (y.size() == 0) return 1.0;
  const torch::Tensor expected = SampleDense(dense_out, y, out_step);
  const double forward_error = RelativeError(y.features, expected);
  EXPECT_LT(forward_error, kTolerance);

  const torch::Tensor grad = torch::randn({y.size(), c_out});
  (y.features * grad).sum().backward();
  (expected * grad).sum().backward();
  const torch::Tensor dense_grad_in = SampleDense(dense_in.grad(), x, in_step);
  const double input_error = RelativeError(x.features.grad(), dense_grad_in);
  EXPECT_LT(input_error, kTolerance);
  const torch::Tensor dense_grad_w =
      c.transposed ? dense_weight.grad().permute({2, 3, 4, 0, 1}).reshape({volume, c_in, c_out})
                   : dense_weight.grad().permute({2, 3, 4, 1, 0}).reshape({volume, c_in, c_out});
  const double weight_error = RelativeError(conv->weight.grad(), dense_grad_w);
  EXPECT_LT(weight_error, kTolerance);
  // The sums were not trivially zero.
  EXPECT_GT(y.features.abs().max().item<double>(), 0.1);
  EXPECT_GT(x.features.grad().abs().max().item<double>(), 0.1);
  return std::max({forward_error, input_error, weight_error});
}

TEST(SparseConv3d, EqualsDenseConv3dOnTheOccupiedVoxels) {
  double largest = 0.0;
  for (SparseConvAlgorithm a : {SparseConvAlgorithm::kGatherScatter,
                                SparseConvAlgorithm::kSingleGemm, SparseConvAlgorithm::kAuto}) {
    for (const ConvCase& c :
         std::vector<ConvCase>{{3, 1, 1, false, a},  // Submanifold.
                               {3, 1, 2, false, a},  // Dilated submanifold.
                               {1, 1, 1, false, a},  // A linear layer per voxel.
                               {2, 2, 1, false, a},
                               {3, 2, 1, false, a},
                               {2, 2, 1, true, a},
                               {3, 2, 1, true, a}}) {
      largest = std::max(largest, ExpectMatchesDense(c));
    }
  }
  // docs/networks.md quotes this line.
  std::cout << "largest error against the dense convolutions (relative to max(1, |value|)): "
            << largest << std::endl;
}

TEST(SparseConv3d, StridesAndTransposedStridesRoundTripCoordinates) {
  const SparseTensor x = RandomInput(3, 16, 0.1, 2, 5);
  SparseConv3d down1(SparseConv3dOptions(2, 4, 2).stride(2));
  SparseConv3d down2(SparseConv3dOptions(4, 8, 3).stride(2));
  SparseConv3d up2(SparseConv3dOptions(8, 4, 3).stride(2).transposed(true));
  SparseConv3d up1(SparseConv3dOptions(4, 2, 2).stride(2).transposed(true));
  const SparseTensor a = down1->forward(x);
  const SparseTensor b = down2->forward(a);
  EXPECT_EQ(b.tensor_stride, 4);
  // The coarse coordinates are floor(c / 4) * 4 of the input ones, unique, in key order.
  const CoordinateMap direct = x.Map().Strided(4);
  EXPECT_EQ(b.Map().coordinates(), direct.coordinates());
  const SparseTensor c = up2->forward(b);
  const SparseTensor d = up1->forward(c);
  EXPECT_EQ(c.tensor_stride, 2);
  EXPECT_EQ(d.tensor_stride, 1);
  EXPECT_TRUE(torch::equal(c.Coordinates(), a.Coordinates()));
  EXPECT_TRUE(torch::equal(d.Coordinates(), x.Coordinates()));  // Same rows, same order.
  EXPECT_EQ(d.channels(), 2);
}

TEST(SparseConv3d, BatchesKeepExamplesApart) {
  const int items = 3;
  const SparseTensor batched = RandomInput(items, 8, 0.2, 3, 21);
  torch::manual_seed(4);
  SparseConv3d sub(SparseConv3dOptions(3, 6, 3));
  SparseConv3d down(SparseConv3dOptions(6, 6, 3).stride(2));
  const auto net = [&](const SparseTensor& x) { return down->forward(Relu(sub->forward(x))); };
  const SparseTensor all = net(batched);
  const torch::Tensor coordinates = batched.Coordinates();
  int64_t matched = 0;
  for (int b = 0; b < items; ++b) {
    const torch::Tensor rows = (coordinates.select(1, 0) == b).nonzero().squeeze(1);
    torch::Tensor alone_coordinates = coordinates.index_select(0, rows).clone();
    alone_coordinates.select(1, 0).fill_(0);
    const SparseTensor alone =
        net(MakeSparseTensor(alone_coordinates, batched.features.index_select(0, rows)));
    EXPECT_EQ(alone.batch_size(), 1);
    for (int64_t i = 0; i < alone.size(); ++i) {
      Coordinate c = alone.Map().coordinates()[i];
      c[0] = b;
      const int64_t row = all.Map().Find(c);
      ASSERT_GE(row, 0);
      EXPECT_LT(RelativeError(all.features[row], alone.features[i]), 1e-6);
      ++matched;
    }
  }
  EXPECT_EQ(matched, all.size());
}

TEST(SparseConv3d, IsDeterministicAndIndependentOfTheRowOrder) {
  for (SparseConvAlgorithm a :
       {SparseConvAlgorithm::kGatherScatter, SparseConvAlgorithm::kSingleGemm}) {
    torch::manual_seed(8);
    SparseConv3d sub(SparseConv3dOptions(4, 8, 3).algorithm(a));
    SparseConv3d down(SparseConv3dOptions(8, 8, 3).stride(2).algorithm(a));
    const auto run = [&](const SparseTensor& input) {
      SparseTensor x = input.WithFeatures(input.features.detach().clone().requires_grad_(true));
      const SparseTensor y = down->forward(sub->forward(x));
      sub->zero_grad();
      GlobalMaxPool(y).sum().backward();
      return std::make_tuple(y.features.detach(), x.features.grad(), sub->weight.grad().clone());
    };
    const SparseTensor x = RandomInput(2, 10, 0.2, 4, 31);
    const auto [y1, gx1, gw1] = run(x);
    const auto [y2, gx2, gw2] = run(x);
    EXPECT_TRUE(torch::equal(y1, y2));
    EXPECT_TRUE(torch::equal(gx1, gx2));
    EXPECT_TRUE(torch::equal(gw1, gw2));
    // The rows in reverse order: the same output per coordinate (the strided map is in key order,
    // whatever the input order).
    const torch::Tensor reverse = torch::arange(x.size() - 1, -1, -1);
    const SparseTensor reversed = MakeSparseTensor(x.Coordinates().index_select(0, reverse),
                                                   x.features.index_select(0, reverse));
    const auto [y3, gx3, gw3] = run(reversed);
    EXPECT_LT(RelativeError(y3, y1), 1e-6);
    EXPECT_LT(RelativeError(gx3.index_select(0, reverse), gx1), 1e-6);
    EXPECT_LT(RelativeError(gw3, gw1), 1e-6);
  }
}

TEST(SparseConv3d, BuildsEachKernelMapOncePerInput) {
  const SparseTensor x = RandomInput(2, 8, 0.2, 2, 41);
  SparseConv3d a(SparseConv3dOptions(2, 4, 3)), b(SparseConv3dOptions(4, 4, 3));
  SparseConv3d down(SparseConv3dOptions(4, 4, 2).stride(2));
  SparseConv3d c(SparseConv3dOptions(4, 4, 3));
  const SparseTensor y = c->forward(down->forward(b->forward(a->forward(x))));
  // Submanifold at stride 1 (shared by a and b), strided 1 -> 2, submanifold at stride 2.
  EXPECT_EQ(x.manager->kernel_maps_built(), 3);
  (y.features.sum()).backward();
  EXPECT_EQ(x.manager->kernel_maps_built(), 3);
  EXPECT_GT(a->last_multiply_adds(), 0);
}

TEST(SparseConv3d, BadInputsThrowClearly) {
  const torch::Tensor coordinates =
      torch::tensor({0, 1, 2, 3, 0, 1, 2, 4}, torch::kInt32).reshape({2, 4});
  EXPECT_NE(ErrorOf([&] {
              MakeSparseTensor(coordinates.to(torch::kFloat32), torch::ones({2, 1}));
            }).find("coordinates must be int32, got Float"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] {
              MakeSparseTensor(coordinates, torch::ones({3, 1}));
            }).find("3 feature rows for 2 coordinates"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] {
              MakeSparseTensor(coordinates.reshape({4, 2}), torch::ones({4, 1}));
            }).find("[N, 4]"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] {
              MakeSparseTensor(coordinates, torch::ones({2, 1}, torch::kFloat64));
            }).find("float32"),
            std::string::npos);
  const SparseTensor x = MakeSparseTensor(coordinates, torch::ones({2, 3}));
  SparseConv3d conv(SparseConv3dOptions(4, 2, 3));
  EXPECT_NE(ErrorOf([&] { conv->forward(x); }).find("features have 3 channels, expected 4"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] {
              x.WithFeatures(torch::ones({5, 3}));
            }).find("5 feature rows"),
            std::string::npos);
  SparseConv3d up(SparseConv3dOptions(3, 2, 2).stride(2).transposed(true));
  EXPECT_NE(ErrorOf([&] { up->forward(x); }).find("transposed stride 2 from tensor stride 1"),
            std::string::npos);
  EXPECT_NE(ErrorOf([] {
              SparseConv3d(SparseConv3dOptions(1, 1, 3).transposed(true));
            }).find("needs stride > 1"),
            std::string::npos);
}

TEST(SparsePooling, MatchesPerItemReductionsWithGradients) {
  SparseTensor x = RandomInput(3, 6, 0.3, 5, 51);
  x.features.requires_grad_(true);
  const torch::Tensor max = GlobalMaxPool(x);
  const torch::Tensor avg = GlobalAvgPool(x);
  ASSERT_EQ(max.sizes(), (std::vector<int64_t>{3, 5}));
  const torch::Tensor batch = x.BatchIndices();
  const torch::Tensor weights = torch::randn({3, 5});
  (max * weights + avg * weights * 2).sum().backward();
  // Reference: each item's rows on their own.
  const torch::Tensor leaf = x.features.detach().clone().requires_grad_(true);
  torch::Tensor reference_loss = torch::zeros({});
  for (int b = 0; b < 3; ++b) {
    const torch::Tensor rows = (batch == b).nonzero().squeeze(1);
    const torch::Tensor item = leaf.index_select(0, rows);
    EXPECT_LT(RelativeError(max[b], std::get<0>(item.max(0))), 1e-7);
    EXPECT_LT(RelativeError(avg[b], item.mean(0)), 1e-6);
    reference_loss = reference_loss + (std::get<0>(item.max(0)) * weights[b]).sum() +
                     (item.mean(0) * weights[b] * 2).sum();
  }
  reference_loss.backward();
  EXPECT_LT(RelativeError(x.features.grad(), leaf.grad()), 1e-6);
}

TEST(Voxelize, AveragesPointsPerVoxelAndMapsThemBack) {
  // Two points in voxel (0, 0, 0), one at negative coordinates, one in batch item 1.
  const torch::Tensor points = torch::tensor({0.01f, 0.02f, 0.03f, 0.04f, 0.01f, 0.00f, -0.01f,
                                              0.12f, 0.0f, 0.01f, 0.02f, 0.03f})
                                   .reshape({4, 3});
  const torch::Tensor batch = torch::tensor({0, 0, 0, 1}, torch::kInt64);
  torch::Tensor features =
      torch::tensor({1.0f, 3.0f, 5.0f, 7.0f}).reshape({4, 1}).requires_grad_(true);
  const Voxelization v = Voxelize(points, batch, 0.05f, features);
  ASSERT_EQ(v.tensor.size(), 3);
  // Key order: (0, -1, 2, 0), (0, 0, 0, 0), (1, 0, 0, 0).
  EXPECT_EQ(v.tensor.Map().coordinates()[0], (Coordinate{0, -1, 2, 0}));
  EXPECT_EQ(v.tensor.Map().coordinates()[1], (Coordinate{0, 0, 0, 0}));
  EXPECT_EQ(v.tensor.Map().coordinates()[2], (Coordinate{1, 0, 0, 0}));
  EXPECT_TRUE(torch::equal(v.point_to_voxel, torch::tensor({1, 1, 0, 2}, torch::kInt64)));
  EXPECT_FLOAT_EQ(v.tensor.features[1][0].item<float>(), 2.0f);  // (1 + 3) / 2.
  EXPECT_FLOAT_EQ(v.tensor.features[0][0].item<float>(), 5.0f);
  EXPECT_EQ(v.tensor.batch_size(), 2);
  v.tensor.features.sum().backward();
  EXPECT_TRUE(
      torch::allclose(features.grad(), torch::tensor({0.5f, 0.5f, 1.0f, 1.0f}).reshape({4, 1})));
  // Occupancy features without `features`; bad voxel sizes and far points throw.
  EXPECT_TRUE(torch::equal(Voxelize(points, {}, 0.05f).tensor.features, torch::ones({2, 1})));
  EXPECT_NE(ErrorOf([&] { Voxelize(points, batch, 0.0f); }).find("must be positive"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] { Voxelize(points * 1e6, batch, 0.05f); }).find("outside the voxel range"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] { Voxelize(points, batch.slice(0, 0, 2), 0.05f); }).find("batch must be"),
            std::string::npos);
}

TEST(SparseBatchNorm, NormalisesEveryChannelOverAllVoxels) {
  const SparseTensor x = RandomInput(2, 8, 0.3, 3, 61);
  const SparseTensor scaled = x.WithFeatures(x.features * 4 + 2);
  SparseBatchNorm norm(3);
  norm->train();
  const SparseTensor y = norm->forward(scaled);
  EXPECT_LT(y.features.mean(0).abs().max().item<double>(), 1e-5);
  EXPECT_LT((y.features.var(0, false) - 1).abs().max().item<double>(), 1e-3);
  EXPECT_NE(ErrorOf([&] { SparseBatchNorm(4)->forward(x); }).find("expected 4"), std::string::npos);
}

}  // namespace
}  // namespace sparse
}  // namespace caoa
