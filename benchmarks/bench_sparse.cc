// Speed of the sparse convolution engine (src/caoa/nn/sparse) against the dense Conv3d path at the
// object sizes OCAM sees: 2,048 surface points of a CAD model in the normalised object frame
// (unit box diagonal), 5 cm voxels / the 32^3 grid over [-0.8, 0.8]^3 of the dense OCAM.
// The backbone compared is OCAM's: three kernel-3 stride-2 convolutions, 1 -> 16 -> 32 -> 64
// channels, ReLU after each; each timing includes building its input (the dense grid, or the
// voxelisation and the kernel maps).
//   CAOA_POOL=/path/to/out/real/pool CAOA_THREADS=1 ./build/benchmarks/caoa_bench_sparse
// Without CAOA_POOL the objects are procedural CAD models (sim/). Counters: voxels (occupied
// input voxels per object), occupancy (of the 32^3 grid), objects/s, voxels/s.
#include <benchmark/benchmark.h>
#include <torch/torch.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "caoa/align/point_prep.h"
#include "caoa/io/obj.h"
#include "caoa/nn/runtime.h"
#include "caoa/nn/sparse/minkowski_fcnn.h"
#include "caoa/nn/sparse/sparse_conv.h"
#include "caoa/sim/cad_generator.h"

namespace caoa {
namespace {

namespace fs = std::filesystem;
using sparse::SparseConv3d;
using sparse::SparseConv3dOptions;
using sparse::SparseConvAlgorithm;
using sparse::SparseTensor;

constexpr int kGrid = 32;
constexpr float kHalfExtent = 0.8f;
constexpr float kVoxel = 2 * kHalfExtent / kGrid;  // 0.05.
constexpr int kPoints = 2048;

// The first model (sorted by id) of each of four Scan2CAD categories of the real pool.
std::vector<TriangleMesh> PoolMeshes(const std::string& pool) {
  std::vector<TriangleMesh> meshes;
  for (const char* synset : {"03001627", "04379243", "04256520", "02933112"}) {
    std::vector<fs::path> models;
    for (const auto& entry : fs::directory_iterator(fs::path(pool) / synset)) {
      models.push_back(entry.path());
    }
    std::sort(models.begin(), models.end());
    meshes.push_back(ReadObj((models.front() / "models" / "model_normalized.obj").string()));
  }
  return meshes;
}

// Object points in the normalised frame, shifted by the grid's half extent (so that the sparse
// coordinates of [-0.8, 0.8]^3 are the dense grid's cells 0..31).
const std::vector<Points>& Objects() {
  static const std::vector<Points> objects = [] {
    const char* threads = std::getenv("CAOA_THREADS");
    ConfigureTorchThreads(threads ? std::atoi(threads) : 1);
    std::vector<TriangleMesh> meshes;
    if (const char* pool = std::getenv("CAOA_POOL")) {
      meshes = PoolMeshes(pool);
    } else {
      for (const char* category : {"chair", "table", "sofa", "cabinet"}) {
        meshes.push_back(GenerateCadModel(category, 7).mesh);
      }
    }
    std::vector<Points> out;
    for (size_t i = 0; i < meshes.size(); ++i) {
      const Points points = SampleMeshPoints(meshes[i], kPoints, 100 + i);
      Points normalised = ObjectFrame::FromPoints(points).ToFrame(points);
      Points inside;
      for (const Vector3f& p : normalised) {
        if ((p.array().abs() < kHalfExtent).all())
          inside.push_back(p + Vector3f::Constant(kHalfExtent));
      }
      out.push_back(inside);
    }
    return out;
  }();
  return objects;
}

struct DenseBackbone {
  DenseBackbone() {
    torch::manual_seed(1);
    for (int c : {1, 16, 32}) {
      convs.push_back(torch::nn::Conv3d(
          torch::nn::Conv3dOptions(c, c == 1 ? 16 : 2 * c, 3).stride(2).padding(1)));
    }
  }
  torch::Tensor Forward(const torch::Tensor& grids) {
    torch::Tensor x = grids;
    for (auto& conv : convs) x = torch::relu(conv->forward(x));
    return x;
  }
  std::vector<torch::nn::Conv3d> convs;
};

struct SparseBackbone {
  explicit SparseBackbone(SparseConvAlgorithm algorithm) {
    torch::manual_seed(1);
    for (int c : {1, 16, 32}) {
      convs.push_back(SparseConv3d(
          SparseConv3dOptions(c, c == 1 ? 16 : 2 * c, 3).stride(2).algorithm(algorithm)));
    }
  }
  SparseTensor Forward(const SparseTensor& input) {
    SparseTensor x = input;
    for (auto& conv : convs) x = sparse::Relu(conv->forward(x));
    return x;
  }
  std::vector<SparseConv3d> convs;
};

std::vector<const Points*> BatchOf(int batch) {
  std::vector<const Points*> clouds;
  for (int i = 0; i < batch; ++i) clouds.push_back(&Objects()[i % Objects().size()]);
  return clouds;
}

void SetCounters(benchmark::State& state, const std::vector<const Points*>& clouds) {
  const int64_t voxels = sparse::VoxelizeClouds(clouds, kVoxel).tensor.size();
  const double per_object = static_cast<double>(voxels) / clouds.size();
  state.counters["voxels"] = per_object;
  state.counters["occupancy"] = per_object / (kGrid * kGrid * kGrid);
  state.counters["objects/s"] = benchmark::Counter(static_cast<double>(clouds.size()),
                                                   benchmark::Counter::kIsIterationInvariantRate);
  state.counters["voxels/s"] = benchmark::Counter(static_cast<double>(voxels),
                                                  benchmark::Counter::kIsIterationInvariantRate);
}

void BM_DenseBackbone(benchmark::State& state) {
  const auto clouds = BatchOf(static_cast<int>(state.range(0)));
  const bool backward = state.range(1) != 0;
  DenseBackbone net;
  const VoxelGridOptions grid{kGrid, kHalfExtent};
  for (auto _ : state) {
    torch::Tensor grids =
        torch::empty({static_cast<int64_t>(clouds.size()), 1, kGrid, kGrid, kGrid});
    for (size_t i = 0; i < clouds.size(); ++i) {
      // VoxelizeOccupancy spans [-h, h]^3: undo the benchmark's shift.
      Points centred = *clouds[i];
      for (Vector3f& p : centred) p -= Vector3f::Constant(kHalfExtent);
      VoxelizeOccupancy(centred, grid, grids[i].data_ptr<float>());
    }
    if (backward) {
      net.Forward(grids).sum().backward();
    } else {
      torch::NoGradGuard no_grad;
      benchmark::DoNotOptimize(net.Forward(grids));
    }
  }
  SetCounters(state, clouds);
}

void SparseBackboneBenchmark(benchmark::State& state, SparseConvAlgorithm algorithm) {
  const auto clouds = BatchOf(static_cast<int>(state.range(0)));
  const bool backward = state.range(1) != 0;
  SparseBackbone net(algorithm);
  for (auto _ : state) {
    const SparseTensor input = sparse::VoxelizeClouds(clouds, kVoxel).tensor;
    if (backward) {
      sparse::GlobalMaxPool(net.Forward(input)).sum().backward();
    } else {
      torch::NoGradGuard no_grad;
      benchmark::DoNotOptimize(net.Forward(input).features);
    }
  }
  SetCounters(state, clouds);
}

void BM_SparseBackboneGatherScatter(benchmark::State& state) {
  SparseBackboneBenchmark(state, SparseConvAlgorithm::kGatherScatter);
}
void BM_SparseBackboneSingleGemm(benchmark::State& state) {
  SparseBackboneBenchmark(state, SparseConvAlgorithm::kSingleGemm);
}
void BM_SparseBackboneAuto(benchmark::State& state) {
  SparseBackboneBenchmark(state, SparseConvAlgorithm::kAuto);
}

// One submanifold kernel-3 layer (C -> C) on the voxels of the objects: voxels/s of the engine.
void SubmanifoldBenchmark(benchmark::State& state, SparseConvAlgorithm algorithm) {
  const auto clouds = BatchOf(static_cast<int>(state.range(0)));
  const int64_t channels = state.range(1);
  const bool backward = state.range(2) != 0;
  torch::manual_seed(2);
  SparseConv3d conv(SparseConv3dOptions(channels, channels, 3).algorithm(algorithm));
  const SparseTensor voxels = sparse::VoxelizeClouds(clouds, kVoxel).tensor;
  for (auto _ : state) {
    // A fresh manager per iteration: the kernel map is built each time, as in a forward pass.
    SparseTensor input =
        sparse::MakeSparseTensor(voxels.Coordinates(), torch::ones({voxels.size(), channels}));
    if (backward) {
      input.features.requires_grad_(true);
      conv->forward(input).features.sum().backward();
    } else {
      torch::NoGradGuard no_grad;
      benchmark::DoNotOptimize(conv->forward(input).features);
    }
  }
  SetCounters(state, clouds);
  state.counters["pairs/voxel"] = static_cast<double>(conv->last_multiply_adds()) /
                                  (channels * channels) / voxels.size();
}
void BM_SubmanifoldGatherScatter(benchmark::State& state) {
  SubmanifoldBenchmark(state, SparseConvAlgorithm::kGatherScatter);
}
void BM_SubmanifoldSingleGemm(benchmark::State& state) {
  SubmanifoldBenchmark(state, SparseConvAlgorithm::kSingleGemm);
}
void BM_SubmanifoldAuto(benchmark::State& state) {
  SubmanifoldBenchmark(state, SparseConvAlgorithm::kAuto);
}

// The parts of the sparse backbone's time that are not arithmetic: voxelisation, then the three
// strided kernel maps (a fresh manager each iteration).
void BM_SparseVoxelize(benchmark::State& state) {
  const auto clouds = BatchOf(static_cast<int>(state.range(0)));
  for (auto _ : state)
    benchmark::DoNotOptimize(sparse::VoxelizeClouds(clouds, kVoxel).tensor.size());
  SetCounters(state, clouds);
}
void BM_SparseKernelMaps(benchmark::State& state) {
  const auto clouds = BatchOf(static_cast<int>(state.range(0)));
  const SparseTensor voxels = sparse::VoxelizeClouds(clouds, kVoxel).tensor;
  for (auto _ : state) {
    sparse::CoordinateManager manager(
        sparse::CoordinateMap::FromCoordinates(voxels.Map().coordinates(), 1));
    for (int stride : {1, 2, 4}) {
      benchmark::DoNotOptimize(manager.GetKernelMap(stride, 2 * stride, 3, 1)->num_pairs());
    }
  }
  SetCounters(state, clouds);
}
BENCHMARK(BM_SparseVoxelize)->Arg(1)->Arg(16)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SparseKernelMaps)->Arg(1)->Arg(16)->Unit(benchmark::kMillisecond);

// The MinkowskiFCNN backbone (minkowski_fcnn.h) on the same objects at 5 cm in the normalised
// frame, features = the points: per object parameters, multiply-adds (counted from the kernel
// maps) and time. Forward in evaluation mode without autograd; forward + backward in training mode.
void BM_MinkowskiFcnn(benchmark::State& state) {
  const bool paper = state.range(0) != 0;
  const int batch = static_cast<int>(state.range(1));
  const bool backward = state.range(2) != 0;
  const auto clouds = BatchOf(batch);
  int64_t total = 0;
  for (const Points* cloud : clouds) total += static_cast<int64_t>(cloud->size());
  torch::Tensor points = torch::empty({total, 3});
  torch::Tensor items = torch::empty({total}, torch::kInt64);
  int64_t row = 0;
  for (size_t b = 0; b < clouds.size(); ++b) {
    for (const Vector3f& p : *clouds[b]) {
      for (int d = 0; d < 3; ++d)
        points[row][d] = p[d] - kHalfExtent;  // Back to the centred frame.
      items[row++] = static_cast<int64_t>(b);
    }
  }
  torch::manual_seed(3);
  sparse::MinkowskiFcnn net(paper ? sparse::MinkowskiFcnnOptions::Paper()
                                  : sparse::MinkowskiFcnnOptions::Compact());
  for (auto _ : state) {
    if (backward) {
      net->train();
      net->forward(points, items).sum().backward();
    } else {
      net->eval();
      torch::NoGradGuard no_grad;
      benchmark::DoNotOptimize(net->forward(points, items));
    }
  }
  state.counters["params"] = static_cast<double>(sparse::CountParameters(*net));
  state.counters["MMAC/object"] = net->last_multiply_adds() / 1e6 / batch;
  state.counters["voxels"] = static_cast<double>(net->last_voxels()) / batch;
  state.counters["objects/s"] =
      benchmark::Counter(static_cast<double>(batch), benchmark::Counter::kIsIterationInvariantRate);
}
// Args: {paper, objects per batch, backward}; BatchNorm in training needs >= 2 items.
BENCHMARK(BM_MinkowskiFcnn)->ArgsProduct({{0, 1}, {2, 16}, {0, 1}})->Unit(benchmark::kMillisecond);

// Args: {objects per batch, backward}.
BENCHMARK(BM_DenseBackbone)->ArgsProduct({{1, 16}, {0, 1}})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SparseBackboneGatherScatter)
    ->ArgsProduct({{1, 16}, {0, 1}})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SparseBackboneSingleGemm)
    ->ArgsProduct({{1, 16}, {0, 1}})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SparseBackboneAuto)->ArgsProduct({{1, 16}, {0, 1}})->Unit(benchmark::kMillisecond);
// Args: {objects, channels, backward}.
BENCHMARK(BM_SubmanifoldGatherScatter)
    ->ArgsProduct({{16}, {32}, {0, 1}})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SubmanifoldSingleGemm)
    ->ArgsProduct({{16}, {32}, {0, 1}})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SubmanifoldAuto)->ArgsProduct({{16}, {32}, {0, 1}})->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace caoa
