// Point cloud tensor operations of the networks: exact nearest neighbours, k nearest neighbours,
// farthest point sampling, gathers and the one Chamfer kernel (CAPCM's losses and metrics, OCAM's
// alignment loss), with hand-written gradients.
//
// All point tensors are CPU, float32 or float64, contiguous or not, shaped B x N x 3 (or
// B x N x C for features). Every function validates its arguments and throws caoa::Error with the
// argument's name and the expected shape on a mismatch. The kernels are blocked brute force
// (squared distances, argmin) parallelised with at::parallel_for; for the sizes of completion
// (a few thousand points) this beats both a k-d tree and torch::cdist by a wide margin.
#pragma once

#include <torch/torch.h>

#include <cstdint>
#include <string>

namespace caoa {

// Throws caoa::Error unless `points` is a defined CPU float/double tensor of shape
// B x N x channels with N >= 1 (channels < 0 accepts any channel count).
void CheckPointTensor(const torch::Tensor& points, const std::string& name, int64_t channels = 3);

struct NearestNeighborResult {
  torch::Tensor squared_distances;  // B x N, the dtype of the queries.
  torch::Tensor indices;            // B x N, int64, index into the references.
};

// For every query (B x N x 3) its closest reference (B x M x 3, same B and dtype). Ties go to
// the lowest index. No autograd (the result is detached).
NearestNeighborResult NearestNeighbors(const torch::Tensor& queries,
                                       const torch::Tensor& references);

// Indices (B x N x k, int64, closest first) of the k nearest references of every query.
// Throws unless 1 <= k <= M.
torch::Tensor KNearestIndices(const torch::Tensor& queries, const torch::Tensor& references,
                              int64_t k);

// Farthest point sampling: `count` indices (B x count, int64) into `points` (B x N x 3). When
// `candidates` (B x N bool) is given only those points are chosen; the first candidate starts.
// When a row has fewer candidates than `count`, the remaining picks repeat chosen points. Throws
// when a row has no candidate.
torch::Tensor FarthestPointSampleIndices(const torch::Tensor& points, int64_t count,
                                         const torch::Tensor& candidates = {});

// values (B x N x C) gathered at indices (B x S or B x S x k, int64): B x S x C or B x S x k x C.
// Differentiable with respect to `values`.
torch::Tensor GatherRows(const torch::Tensor& values, const torch::Tensor& indices);

struct ChamferSquaredTerms {
  torch::Tensor a_to_b;  // B x N: squared distance from each point of a to its nearest in b.
  torch::Tensor b_to_a;  // B x M.
};

// Two ways to the same squared nearest-neighbour distances, which round differently:
//   kNearestNeighbor: exact differences |a - b|^2 in the blocked kernel, float32 or float64, a
//     custom autograd function (the backward scatters 2 (x - y) through the argmin); CAPCM.
//   kDistanceMatrix: the full B x N x M matrix |a|^2 + |b|^2 - 2 a.b (one bmm, clamped at 0),
//     float32, LibTorch's autograd through min; for N, M up to ~2k. OCAM's loss: its trained
//     weights were made with these numbers, so it keeps them.
enum class ChamferKernel { kNearestNeighbor, kDistanceMatrix };

// Differentiable squared nearest-neighbour distances both ways.
ChamferSquaredTerms ChamferSquaredDistances(const torch::Tensor& a, const torch::Tensor& b,
                                            ChamferKernel kernel = ChamferKernel::kNearestNeighbor);

// Per-sample Chamfer distances (B), in the conventions of geometry/chamfer.h:
//   CD-L1 = (mean_a sqrt(d_ab) + mean_b sqrt(d_ba)) / 2,   CD-L2 = mean_a d_ab + mean_b d_ba.
// (CD-L2 is the paper's Eq. chamfer_loss, OCAM's loss with kDistanceMatrix.)
torch::Tensor ChamferL1PerSample(const torch::Tensor& a, const torch::Tensor& b);
torch::Tensor ChamferL2PerSample(const torch::Tensor& a, const torch::Tensor& b,
                                 ChamferKernel kernel = ChamferKernel::kNearestNeighbor);
// Batch means of the above (scalar tensors), the training losses.
torch::Tensor ChamferL1Loss(const torch::Tensor& a, const torch::Tensor& b);
torch::Tensor ChamferL2Loss(const torch::Tensor& a, const torch::Tensor& b);

// CD-L1 (batch mean) through torch::cdist and min: the straightforward LibTorch formulation,
// kept as the reference for the speed comparison in the tests and benchmarks.
torch::Tensor CdistChamferL1Loss(const torch::Tensor& a, const torch::Tensor& b);

}  // namespace caoa
