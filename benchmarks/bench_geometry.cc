// Geometry kernels: nearest neighbours, Chamfer distance, sampling.
#include <benchmark/benchmark.h>

#include "caoa/geometry/chamfer.h"
#include "caoa/geometry/knn.h"
#include "caoa/geometry/sampling.h"
#include "caoa/util/random.h"

namespace caoa {
namespace {

Points RandomPoints(size_t n, uint64_t seed) {
  Rng rng(seed);
  Points points(n);
  for (Vector3f& p : points) p = Vector3f(rng.Uniform(), rng.Uniform(), rng.Uniform());
  return points;
}

void BM_KdTreeBuild(benchmark::State& state) {
  const Points points = RandomPoints(state.range(0), 1);
  for (auto _ : state) benchmark::DoNotOptimize(KdTree(points));
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_KdTreeBuild)->Arg(2048)->Arg(16384)->Arg(100000);

void BM_ChamferDistance(benchmark::State& state) {
  const Points a = RandomPoints(state.range(0), 1);
  const Points b = RandomPoints(state.range(0), 2);
  for (auto _ : state) benchmark::DoNotOptimize(ComputeChamfer(a, b));
}
BENCHMARK(BM_ChamferDistance)->Arg(2048)->Arg(16384)->Unit(benchmark::kMillisecond);

void BM_FarthestPointSampling(benchmark::State& state) {
  const Points points = RandomPoints(16384, 3);
  for (auto _ : state) benchmark::DoNotOptimize(FarthestPointSampleIndices(points, state.range(0)));
}
BENCHMARK(BM_FarthestPointSampling)->Arg(512)->Arg(2048)->Unit(benchmark::kMillisecond);

void BM_SurfaceSampling(benchmark::State& state) {
  TriangleMesh mesh;
  Rng rng(4);
  for (int i = 0; i < 3000; ++i) {
    const int base = static_cast<int>(mesh.vertices.size());
    for (int k = 0; k < 3; ++k) {
      mesh.vertices.emplace_back(rng.Uniform(), rng.Uniform(), rng.Uniform());
    }
    mesh.faces.emplace_back(base, base + 1, base + 2);
  }
  for (auto _ : state) {
    Rng sample_rng(5);
    benchmark::DoNotOptimize(SampleSurfaceUniform(mesh, state.range(0), &sample_rng));
  }
}
BENCHMARK(BM_SurfaceSampling)->Arg(16384)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace caoa
