// SEM per object: the stand-in transformer against Point Transformer V3 (compact and paper
// configurations), embedding a batch of CAD models in evaluation mode (what the embedding cache
// does once per library model), 1,024 points each.
//   CAOA_POOL=/path/to/out/real/pool CAOA_THREADS=1 ./build/benchmarks/caoa_bench_sem
// Without CAOA_POOL the objects are procedural CAD models (sim/). Counters: parameters,
// multiply-adds per object (MMAC), wall and CPU ms per object, GFLOP/s achieved per CPU second
// (2 flops per multiply-add).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <string>

#include "caoa/align/point_prep.h"
#include "caoa/align/sem.h"
#include "caoa/io/obj.h"
#include "caoa/nn/runtime.h"
#include "caoa/sim/cad_generator.h"
#include "caoa/util/random.h"

namespace caoa {
namespace {

namespace fs = std::filesystem;
constexpr int kObjects = 16;

// 2,048 surface samples of kObjects models: the first models (sorted by id) of four Scan2CAD
// categories of the real pool, or procedural models.
const std::vector<Points>& Objects() {
  static const std::vector<Points> objects = [] {
    std::vector<TriangleMesh> meshes;
    if (const char* pool = std::getenv("CAOA_POOL")) {
      for (const char* synset : {"03001627", "04379243", "04256520", "02933112"}) {
        std::vector<fs::path> models;
        for (const auto& entry : fs::directory_iterator(fs::path(pool) / synset)) {
          models.push_back(entry.path());
        }
        std::sort(models.begin(), models.end());
        for (int i = 0; i < kObjects / 4; ++i) {
          meshes.push_back(ReadObj((models[i] / "models" / "model_normalized.obj").string()));
        }
      }
    } else {
      const auto& categories = AllCadCategories();
      for (int i = 0; i < kObjects; ++i) {
        meshes.push_back(GenerateCadModel(categories[i % categories.size()].name, 100 + i).mesh);
      }
    }
    std::vector<Points> points;
    for (size_t i = 0; i < meshes.size(); ++i) {
      points.push_back(SampleMeshPoints(meshes[i], 2048, DeriveSeed(7, "bench_sem", i)));
    }
    return points;
  }();
  return objects;
}

void Run(benchmark::State& state, const SemOptions& options) {
  const char* threads = std::getenv("CAOA_THREADS");
  ConfigureTorchThreads(threads ? std::atoi(threads) : 1);
  const SymmetryEncoder encoder(options, 1);
  const std::vector<Points>& objects = Objects();
  encoder.EmbedBatch(objects);  // Warm-up.
  // CPU seconds of this thread (with one LibTorch thread every operator runs on it): on a
  // machine shared with other jobs the wall time also counts the waits for a core.
  const auto thread_seconds = [] {
    timespec t{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return t.tv_sec + 1e-9 * t.tv_nsec;
  };
  double seconds = 0.0, cpu_seconds = 0.0;
  int64_t batches = 0;
  for (auto _ : state) {
    const auto start = std::chrono::steady_clock::now();
    const double cpu_start = thread_seconds();
    benchmark::DoNotOptimize(encoder.EmbedBatch(objects));
    cpu_seconds += thread_seconds() - cpu_start;
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    ++batches;
  }
  const double macs = encoder.MultiplyAddsPerObject(objects);
  const double ms = 1e3 * seconds / (batches * objects.size());
  const double cpu_ms = 1e3 * cpu_seconds / (batches * objects.size());
  state.counters["params"] = static_cast<double>(encoder.ParameterCount());
  state.counters["MMAC"] = macs / 1e6;
  state.counters["ms_per_object"] = ms;
  state.counters["cpu_ms_per_object"] = cpu_ms;
  state.counters["GFLOPs_cpu"] = 2 * macs / (cpu_ms * 1e6);
}

BENCHMARK_CAPTURE(Run, standin, SemOptions())->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK_CAPTURE(Run, ptv3_compact, SemOptions::Ptv3Compact())
    ->Unit(benchmark::kMillisecond)
    ->MinTime(2.0);
BENCHMARK_CAPTURE(Run, ptv3_paper, SemOptions::Ptv3Paper())
    ->Unit(benchmark::kMillisecond)
    ->MinTime(2.0);

}  // namespace
}  // namespace caoa
