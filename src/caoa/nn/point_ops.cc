#include "caoa/nn/point_ops.h"

#include <ATen/Parallel.h>

#include <algorithm>
#include <limits>
#include <vector>

#include "caoa/nn/tensor_util.h"
#include "caoa/util/check.h"

namespace caoa {
namespace {

// References are scanned in chunks: the distances of one chunk are computed into a small buffer
// together with their minimum (a loop the compiler vectorises: no data-dependent branch), and
// the buffer is searched for the argmin only when the chunk beats the best so far, which after
// the first chunks is rare.
constexpr int64_t kChunk = 256;
// Queries per parallel task.
constexpr int64_t kQueryBlock = 64;

// Squared distances from (qx, qy, qz) to `count` references stored as separate x / y / z arrays;
// returns their minimum. The x86-64 build carries an AVX2 clone chosen at run time.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define CAOA_VECTOR_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define CAOA_VECTOR_CLONES
#endif

template <typename T>
inline T ChunkSquaredDistancesImpl(const T* x, const T* y, const T* z, int64_t count, T qx, T qy,
                                   T qz, T* out) {
  T chunk_min = std::numeric_limits<T>::infinity();
#pragma omp simd reduction(min : chunk_min)
  for (int64_t j = 0; j < count; ++j) {
    const T dx = qx - x[j];
    const T dy = qy - y[j];
    const T dz = qz - z[j];
    const T d = dx * dx + dy * dy + dz * dz;
    out[j] = d;
    chunk_min = std::min(chunk_min, d);
  }
  return chunk_min;
}

CAOA_VECTOR_CLONES float ChunkSquaredDistances(const float* x, const float* y, const float* z,
                                               int64_t count, float qx, float qy, float qz,
                                               float* out) {
  return ChunkSquaredDistancesImpl(x, y, z, count, qx, qy, qz, out);
}

CAOA_VECTOR_CLONES double ChunkSquaredDistances(const double* x, const double* y, const double* z,
                                                int64_t count, double qx, double qy, double qz,
                                                double* out) {
  return ChunkSquaredDistancesImpl(x, y, z, count, qx, qy, qz, out);
}

// One batch row's references as three coordinate arrays (structure of arrays).
template <typename T>
struct CoordinateArrays {
  std::vector<T> x, y, z;
  CoordinateArrays(const T* rows, int64_t count) : x(count), y(count), z(count) {
    for (int64_t j = 0; j < count; ++j) {
      x[j] = rows[3 * j];
      y[j] = rows[3 * j + 1];
      z[j] = rows[3 * j + 2];
    }
  }
};

template <typename T>
void NearestKernel(const T* queries, int64_t batch, int64_t num_queries, const T* references,
                   int64_t num_references, T* out_distances, int64_t* out_indices) {
  std::vector<CoordinateArrays<T>> soa;
  soa.reserve(batch);
  for (int64_t b = 0; b < batch; ++b) {
    soa.emplace_back(references + b * num_references * 3, num_references);
  }
  const int64_t blocks_per_row = (num_queries + kQueryBlock - 1) / kQueryBlock;
  at::parallel_for(0, batch * blocks_per_row, 1, [&](int64_t begin, int64_t end) {
    std::vector<T> buffer(kChunk);
    for (int64_t task = begin; task < end; ++task) {
      const int64_t b = task / blocks_per_row;
      const int64_t first = (task % blocks_per_row) * kQueryBlock;
      const int64_t last = std::min(num_queries, first + kQueryBlock);
      const CoordinateArrays<T>& ref = soa[b];
      for (int64_t i = first; i < last; ++i) {
        const T* q = queries + (b * num_queries + i) * 3;
        T best = std::numeric_limits<T>::infinity();
        int64_t best_index = 0;
        for (int64_t start = 0; start < num_references; start += kChunk) {
          const int64_t count = std::min(kChunk, num_references - start);
          const T chunk_min =
              ChunkSquaredDistances(ref.x.data() + start, ref.y.data() + start,
                                    ref.z.data() + start, count, q[0], q[1], q[2], buffer.data());
          if (chunk_min < best) {
            best = chunk_min;
            best_index = start + (std::find(buffer.begin(), buffer.begin() + count, chunk_min) -
                                  buffer.begin());
          }
        }
        out_distances[b * num_queries + i] = best;
        out_indices[b * num_queries + i] = best_index;
      }
    }
  });
}

template <typename T>
void KNearestKernel(const T* queries, int64_t batch, int64_t num_queries, const T* references,
                    int64_t num_references, int64_t k, int64_t* out_indices) {
  std::vector<CoordinateArrays<T>> soa;
  soa.reserve(batch);
  for (int64_t b = 0; b < batch; ++b) {
    soa.emplace_back(references + b * num_references * 3, num_references);
  }
  at::parallel_for(0, batch * num_queries, 16, [&](int64_t begin, int64_t end) {
    std::vector<T> distances(num_references);
    std::vector<int64_t> order(num_references);
    for (int64_t task = begin; task < end; ++task) {
      const int64_t b = task / num_queries;
      const T* q = queries + task * 3;
      const CoordinateArrays<T>& ref = soa[b];
      ChunkSquaredDistances(ref.x.data(), ref.y.data(), ref.z.data(), num_references, q[0], q[1],
                            q[2], distances.data());
      for (int64_t j = 0; j < num_references; ++j) order[j] = j;
      // Ties by index, so the result does not depend on the sort's internals.
      const auto closer = [&](int64_t l, int64_t r) {
        return distances[l] < distances[r] || (distances[l] == distances[r] && l < r);
      };
      std::partial_sort(order.begin(), order.begin() + k, order.end(), closer);
      std::copy(order.begin(), order.begin() + k, out_indices + task * k);
    }
  });
}

template <typename T>
void FarthestPointKernel(const T* points, const bool* candidates, int64_t batch, int64_t n,
                         int64_t count, int64_t* out_indices) {
  at::parallel_for(0, batch, 1, [&](int64_t begin, int64_t end) {
    std::vector<T> distance(n);
    for (int64_t b = begin; b < end; ++b) {
      const T* rows = points + b * n * 3;
      const bool* allowed = candidates ? candidates + b * n : nullptr;
      int64_t current = -1;
      for (int64_t j = 0; j < n; ++j) {
        // Non-candidates get -1 so they are never the farthest (distances are >= 0).
        const bool ok = allowed == nullptr || allowed[j];
        distance[j] = ok ? std::numeric_limits<T>::infinity() : T(-1);
        if (ok && current < 0) current = j;
      }
      CAOA_CHECK(current >= 0) << "FarthestPointSampleIndices: batch row " << b
                               << " has no candidate point";
      for (int64_t s = 0; s < count; ++s) {
        out_indices[b * count + s] = current;
        const T* c = rows + current * 3;
        int64_t farthest = current;
        T farthest_distance = T(-1);
        for (int64_t j = 0; j < n; ++j) {
          if (distance[j] < 0) continue;
          const T dx = rows[3 * j] - c[0];
          const T dy = rows[3 * j + 1] - c[1];
          const T dz = rows[3 * j + 2] - c[2];
          distance[j] = std::min(distance[j], dx * dx + dy * dy + dz * dz);
          if (distance[j] > farthest_distance) {
            farthest_distance = distance[j];
            farthest = j;
          }
        }
        current = farthest;
      }
    }
  });
}

// Gradient of d_i = |x_i - y_idx(i)|^2: adds 2 g_i (x_i - y) to x_i and subtracts it from y.
// Runs serially within each batch row (rows in parallel), so the accumulation order, and thus
// the result, is deterministic.
template <typename T>
void ScatterNearestGradient(const T* x, const T* y, const int64_t* nearest, const T* grad,
                            int64_t batch, int64_t n, int64_t m, T* grad_x, T* grad_y) {
  at::parallel_for(0, batch, 1, [&](int64_t begin, int64_t end) {
    for (int64_t b = begin; b < end; ++b) {
      for (int64_t i = 0; i < n; ++i) {
        const int64_t row = b * n + i;
        const int64_t j = b * m + nearest[row];
        const T g = T(2) * grad[row];
        for (int c = 0; c < 3; ++c) {
          const T delta = g * (x[3 * row + c] - y[3 * j + c]);
          grad_x[3 * row + c] += delta;
          grad_y[3 * j + c] -= delta;
        }
      }
    }
  });
}

void CheckSameBatchAndType(const torch::Tensor& a, const std::string& a_name,
                           const torch::Tensor& b, const std::string& b_name) {
  CAOA_CHECK(a.size(0) == b.size(0))
      << a_name << " and " << b_name << " must have the same batch size, got " << a.sizes()
      << " and " << b.sizes();
  CAOA_CHECK(a.scalar_type() == b.scalar_type())
      << a_name << " and " << b_name << " must have the same dtype, got " << a.scalar_type()
      << " and " << b.scalar_type();
}

// The autograd function behind ChamferSquaredDistances.
class ChamferFunction : public torch::autograd::Function<ChamferFunction> {
 public:
  static torch::autograd::variable_list forward(torch::autograd::AutogradContext* context,
                                                const torch::Tensor& a, const torch::Tensor& b) {
    const NearestNeighborResult a_to_b = NearestNeighbors(a, b);
    const NearestNeighborResult b_to_a = NearestNeighbors(b, a);
    context->save_for_backward({a, b, a_to_b.indices, b_to_a.indices});
    return {a_to_b.squared_distances, b_to_a.squared_distances};
  }

  static torch::autograd::variable_list backward(torch::autograd::AutogradContext* context,
                                                 torch::autograd::variable_list grads) {
    const auto saved = context->get_saved_variables();
    const torch::Tensor a = saved[0].contiguous();
    const torch::Tensor b = saved[1].contiguous();
    const torch::Tensor a_nearest = saved[2].contiguous();
    const torch::Tensor b_nearest = saved[3].contiguous();
    torch::Tensor grad_a = torch::zeros_like(a);
    torch::Tensor grad_b = torch::zeros_like(b);
    const int64_t batch = a.size(0), n = a.size(1), m = b.size(1);
    AT_DISPATCH_FLOATING_TYPES(a.scalar_type(), "ChamferBackward", [&] {
      if (grads[0].defined()) {
        const torch::Tensor g = grads[0].contiguous();
        ScatterNearestGradient(a.data_ptr<scalar_t>(), b.data_ptr<scalar_t>(),
                               a_nearest.data_ptr<int64_t>(), g.data_ptr<scalar_t>(), batch, n, m,
                               grad_a.data_ptr<scalar_t>(), grad_b.data_ptr<scalar_t>());
      }
      if (grads[1].defined()) {
        const torch::Tensor g = grads[1].contiguous();
        ScatterNearestGradient(b.data_ptr<scalar_t>(), a.data_ptr<scalar_t>(),
                               b_nearest.data_ptr<int64_t>(), g.data_ptr<scalar_t>(), batch, m, n,
                               grad_b.data_ptr<scalar_t>(), grad_a.data_ptr<scalar_t>());
      }
    });
    return {grad_a, grad_b};
  }
};

}  // namespace

void CheckPointTensor(const torch::Tensor& points, const std::string& name, int64_t channels) {
  CAOA_CHECK(points.defined()) << name << " is an undefined tensor";
  CAOA_CHECK(points.device().is_cpu()) << name << " must be a CPU tensor, got " << points.device();
  CAOA_CHECK(points.scalar_type() == torch::kFloat || points.scalar_type() == torch::kDouble)
      << name << " must be float32 or float64, got " << points.scalar_type();
  CAOA_CHECK(points.dim() == 3 && (channels < 0 || points.size(2) == channels))
      << name << " must be B x N x " << (channels < 0 ? std::string("C") : std::to_string(channels))
      << ", got " << points.sizes();
  CAOA_CHECK(points.size(0) >= 1 && points.size(1) >= 1)
      << name << " must have at least one batch row and one point, got " << points.sizes();
}

NearestNeighborResult NearestNeighbors(const torch::Tensor& queries,
                                       const torch::Tensor& references) {
  CheckPointTensor(queries, "queries");
  CheckPointTensor(references, "references");
  CheckSameBatchAndType(queries, "queries", references, "references");
  const torch::Tensor q = queries.detach().contiguous();
  const torch::Tensor r = references.detach().contiguous();
  const int64_t batch = q.size(0), n = q.size(1), m = r.size(1);
  NearestNeighborResult result;
  result.squared_distances = torch::empty({batch, n}, q.options());
  result.indices = torch::empty({batch, n}, q.options().dtype(torch::kLong));
  AT_DISPATCH_FLOATING_TYPES(q.scalar_type(), "NearestNeighbors", [&] {
    NearestKernel(q.data_ptr<scalar_t>(), batch, n, r.data_ptr<scalar_t>(), m,
                  result.squared_distances.data_ptr<scalar_t>(),
                  result.indices.data_ptr<int64_t>());
  });
  return result;
}

torch::Tensor KNearestIndices(const torch::Tensor& queries, const torch::Tensor& references,
                              int64_t k) {
  CheckPointTensor(queries, "queries");
  CheckPointTensor(references, "references");
  CheckSameBatchAndType(queries, "queries", references, "references");
  CAOA_CHECK(k >= 1 && k <= references.size(1))
      << "KNearestIndices: k = " << k << " must be in [1, " << references.size(1) << "]";
  const torch::Tensor q = queries.detach().contiguous();
  const torch::Tensor r = references.detach().contiguous();
  torch::Tensor indices = torch::empty({q.size(0), q.size(1), k}, q.options().dtype(torch::kLong));
  AT_DISPATCH_FLOATING_TYPES(q.scalar_type(), "KNearestIndices", [&] {
    KNearestKernel(q.data_ptr<scalar_t>(), q.size(0), q.size(1), r.data_ptr<scalar_t>(), r.size(1),
                   k, indices.data_ptr<int64_t>());
  });
  return indices;
}

torch::Tensor FarthestPointSampleIndices(const torch::Tensor& points, int64_t count,
                                         const torch::Tensor& candidates) {
  CheckPointTensor(points, "points");
  CAOA_CHECK(count >= 1) << "FarthestPointSampleIndices: count must be >= 1, got " << count;
  torch::Tensor mask;
  if (candidates.defined()) {
    CAOA_CHECK(candidates.scalar_type() == torch::kBool && candidates.dim() == 2 &&
               candidates.size(0) == points.size(0) && candidates.size(1) == points.size(1) &&
               candidates.device().is_cpu())
        << "candidates must be a CPU bool tensor of shape " << points.size(0) << " x "
        << points.size(1) << ", got " << candidates.sizes() << " " << candidates.scalar_type();
    mask = candidates.contiguous();
  }
  const torch::Tensor p = points.detach().contiguous();
  torch::Tensor indices = torch::empty({p.size(0), count}, p.options().dtype(torch::kLong));
  AT_DISPATCH_FLOATING_TYPES(p.scalar_type(), "FarthestPointSampleIndices", [&] {
    FarthestPointKernel(p.data_ptr<scalar_t>(), mask.defined() ? mask.data_ptr<bool>() : nullptr,
                        p.size(0), p.size(1), count, indices.data_ptr<int64_t>());
  });
  return indices;
}

torch::Tensor GatherRows(const torch::Tensor& values, const torch::Tensor& indices) {
  CheckPointTensor(values, "values", -1);
  CAOA_CHECK(indices.defined() && indices.scalar_type() == torch::kLong &&
             (indices.dim() == 2 || indices.dim() == 3) && indices.size(0) == values.size(0))
      << "GatherRows: indices must be int64 B x S or B x S x k with B = " << values.size(0)
      << ", got " << (indices.defined() ? indices.sizes() : torch::IntArrayRef{});
  const int64_t batch = values.size(0), channels = values.size(2);
  const torch::Tensor flat = indices.reshape({batch, -1});
  const torch::Tensor gathered =
      values.gather(1, flat.unsqueeze(-1).expand({batch, flat.size(1), channels}));
  std::vector<int64_t> shape(indices.sizes().begin(), indices.sizes().end());
  shape.push_back(channels);
  return gathered.reshape(shape);
}

namespace {

// ChamferKernel::kDistanceMatrix (the checks and arithmetic of OCAM's original loss).
ChamferSquaredTerms DistanceMatrixTerms(const torch::Tensor& a, const torch::Tensor& b) {
  CheckTensor(a, {-1, -1, 3}, "ChamferLoss a");
  CheckTensor(b, {a.size(0), -1, 3}, "ChamferLoss b");
  CAOA_CHECK(a.size(1) > 0 && b.size(1) > 0) << "Chamfer loss of an empty set";
  // |a|^2 + |b|^2 - 2 a.b, clamped at 0 against rounding.
  const torch::Tensor squared = (a.pow(2).sum(-1).unsqueeze(2) + b.pow(2).sum(-1).unsqueeze(1) -
                                 2.0 * torch::bmm(a, b.transpose(1, 2)))
                                    .clamp_min(0.0);
  return {std::get<0>(squared.min(2)), std::get<0>(squared.min(1))};
}

}  // namespace

ChamferSquaredTerms ChamferSquaredDistances(const torch::Tensor& a, const torch::Tensor& b,
                                            ChamferKernel kernel) {
  if (kernel == ChamferKernel::kDistanceMatrix) return DistanceMatrixTerms(a, b);
  CheckPointTensor(a, "a");
  CheckPointTensor(b, "b");
  CheckSameBatchAndType(a, "a", b, "b");
  const torch::autograd::variable_list terms = ChamferFunction::apply(a, b);
  return {terms[0], terms[1]};
}

torch::Tensor ChamferL1PerSample(const torch::Tensor& a, const torch::Tensor& b) {
  const ChamferSquaredTerms terms = ChamferSquaredDistances(a, b);
  // The clamp keeps the gradient of sqrt finite where a point coincides with its neighbour.
  const double epsilon = 1e-12;
  return 0.5 * (terms.a_to_b.clamp_min(epsilon).sqrt().mean(1) +
                terms.b_to_a.clamp_min(epsilon).sqrt().mean(1));
}

torch::Tensor ChamferL2PerSample(const torch::Tensor& a, const torch::Tensor& b,
                                 ChamferKernel kernel) {
  const ChamferSquaredTerms terms = ChamferSquaredDistances(a, b, kernel);
  return terms.a_to_b.mean(1) + terms.b_to_a.mean(1);
}

torch::Tensor ChamferL1Loss(const torch::Tensor& a, const torch::Tensor& b) {
  return ChamferL1PerSample(a, b).mean();
}

torch::Tensor ChamferL2Loss(const torch::Tensor& a, const torch::Tensor& b) {
  return ChamferL2PerSample(a, b).mean();
}

torch::Tensor CdistChamferL1Loss(const torch::Tensor& a, const torch::Tensor& b) {
  CheckPointTensor(a, "a");
  CheckPointTensor(b, "b");
  CheckSameBatchAndType(a, "a", b, "b");
  const torch::Tensor distances = torch::cdist(a, b);  // B x N x M, not squared.
  const torch::Tensor a_to_b = std::get<0>(distances.min(2));
  const torch::Tensor b_to_a = std::get<0>(distances.min(1));
  return (0.5 * (a_to_b.mean(1) + b_to_a.mean(1))).mean();
}

}  // namespace caoa
