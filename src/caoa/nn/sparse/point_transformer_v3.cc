#include "caoa/nn/sparse/point_transformer_v3.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <string>

#include "caoa/util/check.h"
#include "caoa/util/random.h"

namespace caoa {
namespace sparse {

namespace {

torch::Tensor Int64Tensor(const std::vector<int64_t>& values) {
  return torch::tensor(values, torch::kInt64);
}

// The stage's voxels as non-negative grid cells: (coordinate - minimum) / tensor stride.
std::vector<Coordinate> GridCells(const CoordinateMap& map) {
  const std::vector<Coordinate>& c = map.coordinates();
  Coordinate low = {0, std::numeric_limits<int32_t>::max(), std::numeric_limits<int32_t>::max(),
                    std::numeric_limits<int32_t>::max()};
  for (const Coordinate& v : c) {
    for (int d = 1; d < 4; ++d) low[d] = std::min(low[d], v[d]);
  }
  const int32_t ts = map.tensor_stride();
  std::vector<Coordinate> grid(c.size());
  for (size_t i = 0; i < c.size(); ++i) {
    grid[i][0] = c[i][0];
    for (int d = 1; d < 4; ++d) grid[i][d] = (c[i][d] - low[d]) / ts;
  }
  return grid;
}

}  // namespace

PatchLayout MakePatchLayout(const std::vector<int64_t>& order,
                            const std::vector<Coordinate>& coordinates, int patch_size) {
  CAOA_CHECK(patch_size >= 1) << "PTv3: patch size " << patch_size;
  CAOA_CHECK(order.size() == coordinates.size() && !order.empty())
      << "PTv3: " << order.size() << " serialised rows for " << coordinates.size() << " voxels";
  // Runs of one batch item along the order.
  std::vector<std::pair<size_t, size_t>> runs;  // [begin, end) positions.
  for (size_t i = 0; i < order.size(); ++i) {
    if (i == 0 || coordinates[order[i]][0] != coordinates[order[i - 1]][0]) {
      runs.push_back({i, i});
    }
    runs.back().second = i + 1;
  }
  int64_t patch = patch_size;
  for (const auto& [begin, end] : runs) patch = std::min<int64_t>(patch, end - begin);
  std::vector<int64_t> gather;
  std::vector<int64_t> scatter(order.size(), -1);
  for (const auto& [begin, end] : runs) {
    const int64_t n = static_cast<int64_t>(end - begin);
    const int64_t padded = (n + patch - 1) / patch * patch;
    const int64_t base = static_cast<int64_t>(gather.size());
    for (int64_t j = 0; j < padded; ++j) {
      if (j < n) {
        const int64_t row = order[begin + j];
        CAOA_CHECK(scatter[row] < 0) << "PTv3: row " << row << " twice in a serialised order";
        scatter[row] = base + j;
        gather.push_back(row);
      } else {
        gather.push_back(gather[base + j - patch]);  // The slot one patch earlier.
      }
    }
  }
  return {Int64Tensor(gather), Int64Tensor(scatter), patch};
}

SerializedAttentionImpl::SerializedAttentionImpl(int64_t channels, int64_t num_heads)
    : channels(channels), num_heads(num_heads) {
  reset();
}

void SerializedAttentionImpl::reset() {
  CAOA_CHECK(channels >= 1 && num_heads >= 1 && channels % num_heads == 0)
      << "SerializedAttention: " << channels << " channels, " << num_heads << " heads";
  qkv = register_module("qkv", torch::nn::Linear(channels, 3 * channels));
  proj = register_module("proj", torch::nn::Linear(channels, channels));
}

torch::Tensor SerializedAttentionImpl::forward(const torch::Tensor& features,
                                               const PatchLayout& layout) {
  CAOA_CHECK(features.dim() == 2 && features.size(1) == channels &&
             features.scalar_type() == torch::kFloat32)
      << "SerializedAttention: features must be float32 [N, " << channels << "], got "
      << features.sizes();
  CAOA_CHECK(layout.scatter.defined() && layout.scatter.size(0) == features.size(0))
      << "SerializedAttention: a layout for " << features.size(0) << " rows expected";
  const int64_t m = layout.gather.size(0), k = layout.patch, h = num_heads;
  const int64_t d = channels / h, patches = m / k;
  const torch::Tensor x = features.index_select(0, layout.gather);
  const torch::Tensor qkv_out =
      qkv->forward(x).view({patches, k, 3, h, d}).permute({2, 0, 3, 1, 4});  // [3, P, H, K, D]
  const torch::Tensor q = qkv_out[0] * (1.0 / std::sqrt(static_cast<double>(d)));
  const torch::Tensor attention = torch::softmax(q.matmul(qkv_out[1].transpose(-2, -1)), -1);
  const torch::Tensor mixed =
      attention.matmul(qkv_out[2]).permute({0, 2, 1, 3}).reshape({m, channels});
  last_multiply_adds_ =
      m * channels * 3 * channels + 2 * patches * h * k * k * d + m * channels * channels;
  return proj->forward(mixed).index_select(0, layout.scatter);
}

SparseTensor MeanGridPool(const SparseTensor& x) {
  CheckSparseTensor(x, -1, "MeanGridPool");
  const int ts = x.tensor_stride;
  const std::shared_ptr<const KernelMap> map = x.manager->GetKernelMap(ts, 2 * ts, 2, 1);
  const torch::Tensor in_rows = Int64Tensor(map->in_rows);
  const torch::Tensor out_rows = Int64Tensor(map->out_rows);
  torch::Tensor sum = torch::zeros({map->num_outputs, x.channels()}, x.features.options())
                          .index_add(0, out_rows, x.features.index_select(0, in_rows));
  const torch::Tensor count =
      torch::zeros({map->num_outputs}, x.features.options())
          .index_add(0, out_rows, torch::ones({map->num_pairs()}, x.features.options()));
  SparseTensor out;
  out.manager = x.manager;
  out.tensor_stride = 2 * ts;
  out.features = sum / count.unsqueeze(1);
  return out;
}

PointTransformerV3Impl::PointTransformerV3Impl(const PointTransformerV3Options& options)
    : options(options) {
  reset();
}

void PointTransformerV3Impl::reset() {
  options.Check();
  const std::vector<int>& c = options.channels;
  stem_conv = register_module("stem_conv", SparseConv3d(SparseConv3dOptions(
                                               options.in_channels, c[0], options.stem_kernel)));
  stem_norm = register_module("stem_norm", SparseBatchNorm(c[0]));
  poolings_.clear();
  blocks_.clear();
  int total_blocks = 0;
  for (int depth : options.depths) total_blocks += depth;
  int block_index = 0;
  for (int s = 0; s < options.num_stages(); ++s) {
    const std::string stage = "stage" + std::to_string(s);
    if (s > 0) {
      Pooling pool;
      pool.proj = register_module(stage + "_pool_proj", torch::nn::Linear(c[s - 1], c[s]));
      pool.norm = register_module(stage + "_pool_norm", SparseBatchNorm(c[s]));
      poolings_.push_back(pool);
    }
    blocks_.emplace_back();
    for (int b = 0; b < options.depths[s]; ++b, ++block_index) {
      const std::string name = stage + "_block" + std::to_string(b) + "_";
      const int64_t hidden = std::max<int64_t>(1, std::llround(c[s] * options.mlp_ratio));
      Block block;
      block.cpe_conv = register_module(
          name + "cpe_conv",
          SparseConv3d(SparseConv3dOptions(c[s], c[s], options.cpe_kernel).bias(true)));
      block.cpe_linear = register_module(name + "cpe_linear", torch::nn::Linear(c[s], c[s]));
      block.cpe_norm = register_module(name + "cpe_norm",
                                       torch::nn::LayerNorm(torch::nn::LayerNormOptions({c[s]})));
      block.norm1 = register_module(name + "norm1",
                                    torch::nn::LayerNorm(torch::nn::LayerNormOptions({c[s]})));
      block.attention =
          register_module(name + "attention", SerializedAttention(c[s], options.num_heads[s]));
      block.norm2 = register_module(name + "norm2",
                                    torch::nn::LayerNorm(torch::nn::LayerNormOptions({c[s]})));
      block.mlp = register_module(
          name + "mlp", torch::nn::Sequential(torch::nn::Linear(c[s], hidden), torch::nn::GELU(),
                                              torch::nn::Linear(hidden, c[s])));
      // Stochastic depth rises linearly from 0 (first block) to drop_path (last block).
      block.drop_path =
          total_blocks > 1 ? options.drop_path * block_index / (total_blocks - 1) : 0.0;
      blocks_.back().push_back(block);
    }
  }
}

torch::Tensor PointTransformerV3Impl::DropPath(const torch::Tensor& branch, double p,
                                               const torch::Tensor& row_batch, int batch_size) {
  if (!is_training() || p <= 0.0) return branch;
  // One keep / drop draw per batch item (per sample), kept branches scaled by 1 / (1 - p).
  const torch::Tensor keep =
      torch::bernoulli(torch::full({batch_size}, 1.0 - p, branch.options())) / (1.0 - p);
  return branch * keep.index_select(0, row_batch).unsqueeze(1);
}

SparseTensor PointTransformerV3Impl::RunBlock(Block& block, const SparseTensor& x,
                                              const PatchLayout& layout,
                                              const torch::Tensor& row_batch) {
  const int64_t n = x.size(), c = x.channels();
  const SparseTensor conv = block.cpe_conv->forward(x);
  torch::Tensor feat =
      x.features + block.cpe_norm->forward(block.cpe_linear->forward(conv.features));
  const torch::Tensor attended = block.attention->forward(block.norm1->forward(feat), layout);
  feat = feat + DropPath(attended, block.drop_path, row_batch, x.batch_size());
  const int64_t hidden = block.mlp->ptr<torch::nn::LinearImpl>(0)->options.out_features();
  feat = feat + DropPath(block.mlp->forward(block.norm2->forward(feat)), block.drop_path, row_batch,
                         x.batch_size());
  last_multiply_adds_ += block.cpe_conv->last_multiply_adds() + n * c * c +
                         block.attention->last_multiply_adds() + 2 * n * c * hidden;
  return x.WithFeatures(feat);
}

SparseTensor PointTransformerV3Impl::forward(const torch::Tensor& points,
                                             const torch::Tensor& batch,
                                             const torch::Tensor& features, uint64_t order_seed) {
  CAOA_CHECK(features.defined() || options.in_channels == 3)
      << "PTv3: without features the points are the features, in_channels must be 3, not "
      << options.in_channels;
  const torch::Tensor input = features.defined() ? features : points;
  CAOA_CHECK(input.dim() == 2 && input.size(1) == options.in_channels)
      << "PTv3: features must be [P, " << options.in_channels << "], got " << input.sizes();
  const Voxelization voxels = Voxelize(points, batch, static_cast<float>(options.grid_size), input);
  last_multiply_adds_ = 0;
  last_voxels_ = voxels.tensor.size();
  last_orders_.clear();
  SparseTensor x = stem_conv->forward(voxels.tensor);
  last_multiply_adds_ += stem_conv->last_multiply_adds();
  x = stem_norm->forward(x);
  x = x.WithFeatures(torch::gelu(x.features));
  for (int s = 0; s < options.num_stages(); ++s) {
    if (s > 0) {
      Pooling& pool = poolings_[s - 1];
      last_multiply_adds_ += x.size() * x.channels() * options.channels[s];
      const SparseTensor projected = x.WithFeatures(pool.proj->forward(x.features));
      x = options.pool_reduce == "mean" ? MeanGridPool(projected) : MaxPool(projected, 2, 2);
      x = pool.norm->forward(x);
      x = x.WithFeatures(torch::gelu(x.features));
    }
    const std::vector<Coordinate> grid = GridCells(x.Map());
    const std::vector<SerializationOrder> orders =
        options.shuffle_orders ? ShuffledOrders(options.orders, DeriveSeed(order_seed, "ptv3", s))
                               : options.orders;
    const torch::Tensor row_batch = x.BatchIndices();
    std::map<SerializationOrder, PatchLayout> layouts;
    last_orders_.emplace_back();
    for (size_t b = 0; b < blocks_[s].size(); ++b) {
      const SerializationOrder order = orders[b % orders.size()];
      last_orders_.back().push_back(order);
      auto it = layouts.find(order);
      if (it == layouts.end()) {
        it = layouts
                 .emplace(order, MakePatchLayout(SerializedOrder(grid, order),
                                                 x.Map().coordinates(), options.patch_sizes[s]))
                 .first;
      }
      x = RunBlock(blocks_[s][b], x, it->second, row_batch);
    }
  }
  return x;
}

}  // namespace sparse
}  // namespace caoa
