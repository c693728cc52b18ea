#include "caoa/nn/sparse/sparse_conv.h"

#include <cmath>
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
  for (int k = 0; k < map->kernel_volume; ++k) {
    const int64_t b = map->begin[k], n = map->begin[k + 1] - b;
    if (n == 0) continue;
    if (map->identity[k]) {
      out.add_(features.mm(weight[k]));
      continue;
    }
    const torch::Tensor in_rows = IndexView(map, map->in_rows.data() + b, n);
    const torch::Tensor out_rows = IndexView(map, map->out_rows.data() + b, n);
    out.index_add_(0, out_rows, features.index_select(0, in_rows).mm(weight[k]));
  }
  return out;
}

torch::Tensor SingleGemm(const torch::Tensor& features, const torch::Tensor& weight,
                         const std::shared_ptr<const KernelMap>& map, int64_t* multiply_adds) {
  const int64_t k = weight.size(0), c_in = weight.size(1), c_out = weight.size(2);
  *multiply_adds = map->num_outputs * k * c_in * c_out;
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
  out.features = options.algorithm() == SparseConvAlgorithm::kSingleGemm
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
