// Sparse convolution, batch norm and their modules on SparseTensor (sparse_tensor.h).
//
// A convolution with weight W [K, C_in, C_out] (K = kernel_size^3 offsets in KernelOffsets order)
// computes out[o] = sum over pairs (i, o) of offset k of in[i] W[k] (+ bias), which equals a dense
// Conv3d (weight [C_out, C_in, kx, ky, kz] = W[k]^T; padding (k-1)/2 for odd k, 0 for even k)
// evaluated at the output coordinates, with zeros at the unoccupied inputs:
// - stride 1: submanifold, output coordinates = input coordinates;
// - stride s > 1: output coordinates floor(c / s) * s (tensor stride multiplied by s);
// - transposed, stride s > 1: back to the finer cached coordinates, the strided convolution's
//   pairs reversed; equals a dense ConvTranspose3d (weight [C_in, C_out, kx, ky, kz] = W[k]).
// Two algorithms, one result:
// - kGatherScatter (MinkowskiEngine's and torchsparse's): per offset, gather the input
//   rows (index_select), multiply by W[k] (mm) and scatter-add into the output rows (index_add_).
//   Autograd flows through the three. Deterministic on the CPU: within one offset no output row
//   repeats (coordinate_map.h), so no scatter has two writes to one row, and the offsets are
//   added in a fixed order; the backward's scatters (of index_select) repeat no row either.
// - kSingleGemm: one gather of every output's K neighbours (a zero row for a missing one) into
//   [N_out, K C_in] and one mm with W as [K C_in, C_out]. It multiplies zeros for the missing
//   neighbours but makes three operator calls instead of 3K.
// - kAuto (default): the one a cost model measured on this machine expects to be faster: the
//   single GEMM runs at ~27 G multiply-adds/s over all N_out K slots, the per-offset GEMMs at
//   ~16 G/s over the pairs plus ~4 us of operator calls per offset (caoa_bench_sparse,
//   docs/networks.md). OCAM's backbone (1 -> 16 -> 32 -> 64 channels, a few hundred voxels per
//   object) is bound by operator calls: the single GEMM, 1.6 to 5x faster; a 32 -> 32
//   submanifold layer over 16 objects (13 neighbours per voxel) is bound by arithmetic:
//   per-offset GEMMs, 1.1 to 1.3x faster.
#pragma once

#include <torch/torch.h>

#include "caoa/nn/sparse/sparse_tensor.h"

namespace caoa {
namespace sparse {

enum class SparseConvAlgorithm { kAuto, kGatherScatter, kSingleGemm };

struct SparseConv3dOptions {
  SparseConv3dOptions(int64_t in_channels, int64_t out_channels, int64_t kernel_size)
      : in_channels_(in_channels), out_channels_(out_channels), kernel_size_(kernel_size) {}
  void Check() const;  // Throws caoa::Error.
  TORCH_ARG(int64_t, in_channels);
  TORCH_ARG(int64_t, out_channels);
  TORCH_ARG(int64_t, kernel_size);
  TORCH_ARG(int64_t, stride) = 1;       // 1: submanifold; s > 1: output tensor stride x s.
  TORCH_ARG(int64_t, dilation) = 1;     // Only with stride 1.
  TORCH_ARG(bool, transposed) = false;  // Back to tensor stride / stride (needs stride > 1).
  TORCH_ARG(bool, bias) = false;
  TORCH_ARG(SparseConvAlgorithm, algorithm) = SparseConvAlgorithm::kAuto;
};

// The convolution as a function: weight [K, C_in, C_out], bias [C_out] or undefined.
SparseTensor SparseConvolution(const SparseTensor& x, const torch::Tensor& weight,
                               const torch::Tensor& bias, const SparseConv3dOptions& options);

class SparseConv3dImpl : public torch::nn::Cloneable<SparseConv3dImpl> {
 public:
  explicit SparseConv3dImpl(const SparseConv3dOptions& options);
  void reset() override;
  SparseTensor forward(const SparseTensor& x);
  // Multiply-adds of the last forward: kernel-map pairs x C_in x C_out (the useful work;
  // kSingleGemm also multiplies the zero rows of missing neighbours), for FLOP counts.
  int64_t last_multiply_adds() const { return last_multiply_adds_; }

  SparseConv3dOptions options;
  torch::Tensor weight;  // [K, C_in, C_out]
  torch::Tensor bias;    // [C_out] or undefined.

 private:
  int64_t last_multiply_adds_ = 0;
};
TORCH_MODULE(SparseConv3d);

// Max pooling over the kernel region, to tensor stride x `stride` (the strided convolution's
// output coordinates and kernel map; MinkowskiEngine's MinkowskiMaxPooling). The region must
// reach every input that floors to an output (odd kernels >= 2 stride - 1, even >= stride), so no
// output is empty; throws caoa::Error otherwise.
SparseTensor MaxPool(const SparseTensor& x, int kernel_size, int stride);

// The features of each row's parent on the coarser tensor stride of `coarse`, on the rows of the
// finer map at `fine_stride` (cached in the same manager): MinkowskiEngine's slice of a coarse
// tensor onto finer coordinates.
SparseTensor SliceToStride(const SparseTensor& coarse, int fine_stride);

// BatchNorm1d over the rows of the features (statistics across every voxel of the batch).
class SparseBatchNormImpl : public torch::nn::Cloneable<SparseBatchNormImpl> {
 public:
  explicit SparseBatchNormImpl(int64_t channels, double momentum = 0.1);
  void reset() override;
  SparseTensor forward(const SparseTensor& x);

  int64_t channels;
  double momentum;
  torch::nn::BatchNorm1d norm{nullptr};
};
TORCH_MODULE(SparseBatchNorm);

}  // namespace sparse
}  // namespace caoa
