#include "caoa/nn/sparse/minkowski_fcnn.h"

#include <cmath>
#include <string>

#include "caoa/util/check.h"

namespace caoa {
namespace sparse {

namespace {

constexpr double kLeakySlope = 0.01;

// Linear (no bias), BatchNorm1d, LeakyReLU: MinkowskiEngine's get_mlp_block, appended.
void AppendMlpBlock(torch::nn::Sequential& sequential, int in, int out) {
  sequential->push_back(torch::nn::Linear(torch::nn::LinearOptions(in, out).bias(false)));
  sequential->push_back(torch::nn::BatchNorm1d(out));
  sequential->push_back(
      torch::nn::LeakyReLU(torch::nn::LeakyReLUOptions().negative_slope(kLeakySlope)));
}

}  // namespace

MinkowskiFcnnOptions MinkowskiFcnnOptions::Paper() { return MinkowskiFcnnOptions(); }

MinkowskiFcnnOptions MinkowskiFcnnOptions::Compact() {
  MinkowskiFcnnOptions o;
  o.channels = {16, 24, 32, 48, 64};
  o.embedding_channels = 256;
  o.head_channels = {256};
  return o;
}

void MinkowskiFcnnOptions::Check() const {
  CAOA_CHECK(in_channels >= 1) << "MinkowskiFcnn: in_channels " << in_channels;
  CAOA_CHECK(channels.size() == 5)
      << "MinkowskiFcnn: 5 stage widths expected, got " << channels.size();
  for (int c : channels) CAOA_CHECK(c >= 1) << "MinkowskiFcnn: stage width " << c;
  CAOA_CHECK(embedding_channels >= 4 && embedding_channels % 4 == 0)
      << "MinkowskiFcnn: embedding width " << embedding_channels << " must be a multiple of 4";
  CAOA_CHECK(!head_channels.empty()) << "MinkowskiFcnn: the head needs a hidden layer";
  CAOA_CHECK(out_channels >= 1) << "MinkowskiFcnn: out_channels " << out_channels;
  CAOA_CHECK(dropout >= 0.0 && dropout < 1.0) << "MinkowskiFcnn: dropout " << dropout;
  CAOA_CHECK(voxel_size > 0.0f) << "MinkowskiFcnn: voxel size " << voxel_size;
}

MinkowskiFcnnImpl::MinkowskiFcnnImpl(const MinkowskiFcnnOptions& options) : options(options) {
  reset();
}

void MinkowskiFcnnImpl::reset() {
  options.Check();
  const std::vector<int>& c = options.channels;
  const int e = options.embedding_channels;
  mlp1 = register_module("mlp1", torch::nn::Sequential());
  AppendMlpBlock(mlp1, options.in_channels, c[0]);
  // (in, out, stride) of conv1..conv4 and conv5's three.
  const std::vector<std::array<int, 3>> layers = {{c[0], c[1], 1},
                                                  {c[1], c[2], 2},
                                                  {c[2], c[3], 2},
                                                  {c[3], c[4], 2},
                                                  {c[1] + c[2] + c[3] + c[4], e / 4, 2},
                                                  {e / 4, e / 2, 2},
                                                  {e / 2, e, 2}};
  convs.clear();
  norms.clear();
  for (size_t i = 0; i < layers.size(); ++i) {
    const auto [in, out, stride] = layers[i];
    convs.push_back(register_module("conv" + std::to_string(i),
                                    SparseConv3d(SparseConv3dOptions(in, out, 3).stride(stride))));
    norms.push_back(register_module("norm" + std::to_string(i), SparseBatchNorm(out)));
    // Kaiming normal, fan_out (K C_out), for LeakyReLU ~ ReLU: MinkowskiEngine's initialisation.
    torch::NoGradGuard no_grad;
    convs.back()->weight.normal_(0.0, std::sqrt(2.0 / (27.0 * out)));
  }
  head = register_module("head", torch::nn::Sequential());
  int width = 2 * e;
  for (size_t i = 0; i < options.head_channels.size(); ++i) {
    AppendMlpBlock(head, width, options.head_channels[i]);
    if (i == 0 && options.dropout > 0) head->push_back(torch::nn::Dropout(options.dropout));
    width = options.head_channels[i];
  }
  head->push_back(torch::nn::Linear(width, options.out_channels));
}

SparseTensor MinkowskiFcnnImpl::Block(SparseConv3d& conv, SparseBatchNorm& norm,
                                      const SparseTensor& x) {
  const SparseTensor y = norm->forward(conv->forward(x));
  last_multiply_adds_ += conv->last_multiply_adds();
  return y.WithFeatures(torch::leaky_relu(y.features, kLeakySlope));
}

torch::Tensor MinkowskiFcnnImpl::forward(const torch::Tensor& points, const torch::Tensor& batch,
                                         const torch::Tensor& features) {
  CAOA_CHECK(points.defined() && points.dim() == 2 && points.size(1) == 3)
      << "MinkowskiFcnn: points must be [P, 3]";
  const torch::Tensor point_features = features.defined() ? features : points;
  CAOA_CHECK(point_features.dim() == 2 && point_features.size(1) == options.in_channels)
      << "MinkowskiFcnn: point features " << point_features.sizes() << ", expected [P, "
      << options.in_channels << "]";
  last_multiply_adds_ = points.size(0) * options.in_channels * options.channels[0];
  const torch::Tensor lifted = mlp1->forward(point_features);
  const SparseTensor x = Voxelize(points, batch, options.voxel_size, lifted).tensor;
  last_voxels_ = x.size();
  SparseTensor y = Block(convs[0], norms[0], x);
  std::vector<SparseTensor> levels;  // y1..y4 at tensor strides 2, 8, 32, 128.
  for (int stage = 0; stage < 4; ++stage) {
    if (stage > 0) y = Block(convs[stage], norms[stage], y);
    y = MaxPool(y, 3, 2);
    levels.push_back(y);
  }
  std::vector<SparseTensor> sliced;
  for (const SparseTensor& level : levels) sliced.push_back(SliceToStride(level, 1));
  SparseTensor z = CatFeatures(sliced);
  for (int i = 4; i < 7; ++i) z = Block(convs[i], norms[i], z);
  const torch::Tensor pooled = torch::cat({GlobalMaxPool(z), GlobalAvgPool(z)}, 1);
  int width = 2 * options.embedding_channels;
  for (int hidden : options.head_channels) {
    last_multiply_adds_ += pooled.size(0) * width * hidden;
    width = hidden;
  }
  last_multiply_adds_ += pooled.size(0) * width * options.out_channels;
  return head->forward(pooled);
}

int64_t CountParameters(const torch::nn::Module& module) {
  int64_t count = 0;
  for (const torch::Tensor& p : module.parameters()) count += p.numel();
  return count;
}

}  // namespace sparse
}  // namespace caoa
