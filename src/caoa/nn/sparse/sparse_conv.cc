#include "caoa/nn/sparse/sparse_conv.h"

#include <cmath>
#include <limits>
#include <memory>

#include "caoa/util/check.h"

namespace caoa {
namespace sparse {

namespace {

// A non-owning int64 view of `count` rows of `data`, keeping the kernel map alive as long as the
// tensor (autograd keeps index tensors for the backward pass, possibly after the sparse tensors
// are gone).
torch::Tensor IndexView(const std::shared_ptr<const KernelMap>& map, const int64_t* data,
                        int64_t count) {
  std::shared_ptr<const KernelMap> keep = map;
  return torch::from_blob(
      const_cast<int64_t*>(data), {count}, [keep](void*) mutable { keep.reset(); }, torch::kInt64);
}

torch::Tensor GatherScatter(const torch::Tensor& features, const torch::Tensor& weight,
                            const std::shared_ptr<const KernelMap>& map, int64_t* multiply_adds) {
  const int64_t c_in = weight.size(1), c_out = weight.size(2);
  torch::Tensor out = torch::zeros({map->num_outputs, c_out}, features.options());
  *multiply_adds = map->num_pairs() * c_in * c_out;
  // One unbind, not K selects: each select's backward would allocate and zero a gradient of the
  // whole weight (56 MB per offset for a 512 -> 1024 layer), unbind's backward stacks once.
  const std::vector<torch::Tensor> w = weight.unbind(0);
  for (int k = 0; k < map->kernel_volume; ++k) {
    const int64_t b = map->begin[k], n = map->begin[k + 1] - b;
    if (n == 0) continue;
    if (map->identity[k]) {
      out.add_(features.mm(w[k]));
      continue;
    }
    const torch::Tensor in_rows = IndexView(map, map->in_rows.data() + b, n);
    const torch::Tensor out_rows = IndexView(map, map->out_rows.data() + b, n);
    out.index_add_(0, out_rows, features.index_select(0, in_rows).mm(w[k]));
  }
  return out;
}

torch::Tensor SingleGemm(const torch::Tensor& features, const torch::Tensor& weight,
                         const std::shared_ptr<const KernelMap>& map, int64_t* multiply_adds) {
  const int64_t k = weight.size(0), c_in = weight.size(1), c_out = weight.size(2);
  *multiply_adds = map->num_pairs() * c_in * c_out;
  const torch::Tensor padded = torch::cat({features, torch::zeros({1, c_in}, features.options())});
  const torch::Tensor rows = IndexView(map, map->neighbours.data(), map->num_outputs * k);
  return padded.index_select(0, rows)
      .reshape({map->num_outputs, k * c_in})
      .mm(weight.reshape({k * c_in, c_out}));
}

}  // namespace

void SparseConv3dOptions::Check() const {
  CAOA_CHECK(in_channels_ >= 1 && out_channels_ >= 1)
      << "SparseConv3d: channels " << in_channels_ << " -> " << out_channels_ << " must be >= 1";
  CAOA_CHECK(kernel_size_ >= 1 && kernel_size_ <= 7)
      << "SparseConv3d: kernel size " << kernel_size_ << " outside [1, 7]";
  CAOA_CHECK(stride_ >= 1) << "SparseConv3d: stride " << stride_ << " must be >= 1";
  CAOA_CHECK(dilation_ >= 1) << "SparseConv3d: dilation " << dilation_ << " must be >= 1";
  CAOA_CHECK(dilation_ == 1 || stride_ == 1)
      << "SparseConv3d: dilation " << dilation_ << " needs stride 1";
  CAOA_CHECK(!transposed_ || stride_ > 1)
      << "SparseConv3d: a transposed convolution needs stride > 1";
}

SparseTensor SparseConvolution(const SparseTensor& x, const torch::Tensor& weight,
                               const torch::Tensor& bias, const SparseConv3dOptions& options,
                               int64_t* multiply_adds) {
  options.Check();
  CheckSparseTensor(x, options.in_channels(), "SparseConv3d");
  const int64_t volume = options.kernel_size() * options.kernel_size() * options.kernel_size();
  CAOA_CHECK(weight.defined() && weight.dim() == 3 && weight.size(0) == volume &&
             weight.size(1) == options.in_channels() && weight.size(2) == options.out_channels())
      << "SparseConv3d: weight " << weight.sizes() << ", expected [" << volume << ", "
      << options.in_channels() << ", " << options.out_channels() << "]";
  const int ts = x.tensor_stride;
  const int s = static_cast<int>(options.stride());
  const int k = static_cast<int>(options.kernel_size());
  const int d = static_cast<int>(options.dilation());
  SparseTensor out;
  out.manager = x.manager;
  std::shared_ptr<const KernelMap> map;
  if (options.transposed()) {
    CAOA_CHECK(ts % s == 0) << "SparseConv3d: transposed stride " << s << " from tensor stride "
                            << ts;
    out.tensor_stride = ts / s;
    map = x.manager->GetTransposedKernelMap(ts, out.tensor_stride, k, d);
  } else {
    out.tensor_stride = ts * s;
    map = x.manager->GetKernelMap(ts, out.tensor_stride, k, d);
  }
  int64_t macs = 0;
  SparseConvAlgorithm algorithm = options.algorithm();
  if (algorithm == SparseConvAlgorithm::kAuto) {
    // The cost model of sparse_conv.h, in units of per-offset multiply-adds: the single GEMM at
    // 1 / 0.57 of their rate, over every neighbour slot; per offset ~4 us of operator calls
    // (63 k multiply-adds' worth).
    const double channels = static_cast<double>(options.in_channels() * options.out_channels());
    const double single = 0.57 * channels * map->num_outputs * map->kernel_volume;
    const double per_offset = channels * map->num_pairs() + 6.3e4 * map->kernel_volume;
    algorithm = single <= per_offset ? SparseConvAlgorithm::kSingleGemm
                                     : SparseConvAlgorithm::kGatherScatter;
  }
  out.features = algorithm == SparseConvAlgorithm::kSingleGemm
                     ? SingleGemm(x.features, weight, map, &macs)
                     : GatherScatter(x.features, weight, map, &macs);
  if (bias.defined()) out.features = out.features + bias;
  if (multiply_adds != nullptr) *multiply_adds = macs;
  return out;
}

SparseTensor SparseConvolution(const SparseTensor& x, const torch::Tensor& weight,
                               const torch::Tensor& bias, const SparseConv3dOptions& options) {
  return SparseConvolution(x, weight, bias, options, nullptr);
}

SparseConv3dImpl::SparseConv3dImpl(const SparseConv3dOptions& options) : options(options) {
  reset();
}

void SparseConv3dImpl::reset() {
  options.Check();
  const int64_t volume = options.kernel_size() * options.kernel_size() * options.kernel_size();
  // Uniform in +-1 / sqrt(fan_in), fan_in = K C_in: the scale of torch's Conv3d default.
  const double bound = 1.0 / std::sqrt(static_cast<double>(volume * options.in_channels()));
  weight = register_parameter("weight",
                              torch::empty({volume, options.in_channels(), options.out_channels()})
                                  .uniform_(-bound, bound));
  if (options.bias()) {
    bias =
        register_parameter("bias", torch::empty({options.out_channels()}).uniform_(-bound, bound));
  } else {
    bias = torch::Tensor();
  }
}

SparseTensor SparseConv3dImpl::forward(const SparseTensor& x) {
  return SparseConvolution(x, weight, bias, options, &last_multiply_adds_);
}

SparseTensor MaxPool(const SparseTensor& x, int kernel_size, int stride) {
  CheckSparseTensor(x, -1, "MaxPool");
  CAOA_CHECK(kernel_size >= 1 && stride >= 1)
      << "MaxPool: kernel size " << kernel_size << " and stride " << stride << " must be >= 1";
  CAOA_CHECK(kernel_size % 2 == 1 ? kernel_size >= 2 * stride - 1 : kernel_size >= stride)
      << "MaxPool: a kernel of " << kernel_size << " does not cover stride " << stride;
  const int ts = x.tensor_stride;
  const std::shared_ptr<const KernelMap> map =
      x.manager->GetKernelMap(ts, ts * stride, kernel_size, 1);
  const int64_t k = map->kernel_volume, c = x.channels();
  // Missing neighbours read a row of -inf; the floored input itself is always a neighbour.
  const torch::Tensor padded =
      torch::cat({x.features, torch::full({1, c}, -std::numeric_limits<float>::infinity(),
                                          x.features.options())});
  const torch::Tensor rows = IndexView(map, map->neighbours.data(), map->num_outputs * k);
  SparseTensor out;
  out.manager = x.manager;
  out.tensor_stride = ts * stride;
  out.features = std::get<0>(padded.index_select(0, rows).reshape({map->num_outputs, k, c}).max(1));
  return out;
}

SparseTensor SliceToStride(const SparseTensor& coarse, int fine_stride) {
  CheckSparseTensor(coarse, -1, "SliceToStride");
  CAOA_CHECK(fine_stride >= 1 && coarse.tensor_stride % fine_stride == 0)
      << "SliceToStride: tensor stride " << fine_stride << " is not finer than "
      << coarse.tensor_stride;
  const CoordinateMap& fine = coarse.manager->Map(fine_stride);
  const CoordinateMap& map = coarse.Map();
  const int32_t step = coarse.tensor_stride;
  torch::Tensor parents = torch::empty({fine.size()}, torch::kInt64);
  int64_t* parent = parents.data_ptr<int64_t>();
  for (int64_t i = 0; i < fine.size(); ++i) {
    const Coordinate& c = fine.coordinates()[i];
    parent[i] = map.Find({c[0], FloorToMultiple(c[1], step), FloorToMultiple(c[2], step),
                          FloorToMultiple(c[3], step)});
    CAOA_CHECK(parent[i] >= 0) << "SliceToStride: a row at tensor stride " << fine_stride
                               << " has no parent at " << step;
  }
  SparseTensor out;
  out.manager = coarse.manager;
  out.tensor_stride = fine_stride;
  out.features = coarse.features.index_select(0, parents);
  return out;
}

SparseBatchNormImpl::SparseBatchNormImpl(int64_t channels, double momentum)
    : channels(channels), momentum(momentum) {
  reset();
}

void SparseBatchNormImpl::reset() {
  norm = register_module(
      "norm", torch::nn::BatchNorm1d(torch::nn::BatchNorm1dOptions(channels).momentum(momentum)));
}

SparseTensor SparseBatchNormImpl::forward(const SparseTensor& x) {
  CheckSparseTensor(x, channels, "SparseBatchNorm");
  return x.WithFeatures(norm->forward(x.features));
}

}  // namespace sparse
}  // namespace caoa
