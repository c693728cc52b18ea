// Speed of the alignment networks on the CPU: OCAM per object (target <= 3.5 ms) and retrieval
// of the nearest CAD among 1,000 cached library embeddings (target <= 2 ms per object).
//   ./build/benchmarks/caoa_bench_align   (CAOA_THREADS=1: one LibTorch thread)
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdlib>

#include "caoa/align/ocam.h"
#include "caoa/align/point_prep.h"
#include "caoa/align/retrieval.h"
#include "caoa/align/sem.h"
#include "caoa/nn/runtime.h"
#include "caoa/sim/cad_generator.h"
#include "caoa/util/random.h"

namespace caoa {
namespace {

struct Inputs {
  Points object, cad;
  std::vector<float> sem;
};

const Inputs& BenchInputs() {
  static const Inputs inputs = [] {
    // CAOA_THREADS=1 for the one-thread figures of docs/networks.md (default: all cores).
    const char* threads = std::getenv("CAOA_THREADS");
    ConfigureTorchThreads(threads ? std::atoi(threads) : 0);
    const CadModel model = GenerateCadModel("chair", 7);
    Inputs in;
    in.cad = SampleMeshPoints(model.mesh, 2048, 1);
    const Pose9 pose(Eigen::Vector3d(1, 0.5, 2), RotationAboutY(0.6),
                     Eigen::Vector3d(0.7, 0.9, 0.6));
    in.object = TransformedPoints(pose.Matrix(), SampleMeshPoints(model.mesh, 2048, 2));
    in.sem.assign(128, 0.1f);
    return in;
  }();
  return inputs;
}

// Args: {objects per batch, backbone: 0 dense stand-in, 1 sparse compact, 2 sparse paper}.
void BM_OcamPredict(benchmark::State& state) {
  const Inputs& in = BenchInputs();
  const int batch = static_cast<int>(state.range(0));
  OcamOptions options;
  if (state.range(1) > 0) {
    options.backbone = "sparse";
    options.backbone_config = state.range(1) == 1 ? "compact" : "paper";
  }
  const AlignmentNet net(options);
  std::vector<OcamInput> inputs(batch, OcamInput{&in.object, &in.cad, &in.sem});
  for (auto _ : state) benchmark::DoNotOptimize(net.PredictBatch(inputs));
  state.counters["s_per_object"] = benchmark::Counter(
      batch, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  state.counters["params"] = static_cast<double>(net.NumParameters());
  state.counters["MMAC/object"] = static_cast<double>(net.LastMultiplyAddsPerObject()) / 1e6;
}
BENCHMARK(BM_OcamPredict)->ArgsProduct({{1, 16}, {0, 1, 2}})->Unit(benchmark::kMillisecond);

void BM_SemEmbed(benchmark::State& state) {
  const Inputs& in = BenchInputs();
  const SymmetryEncoder encoder;
  for (auto _ : state) benchmark::DoNotOptimize(encoder.Embed(in.cad));
}
BENCHMARK(BM_SemEmbed)->Unit(benchmark::kMillisecond);

// 1,000 cached library embeddings (unit vectors; their values do not change the cost).
RetrievalIndex ThousandModelIndex(int dimension) {
  RetrievalIndex index(dimension);
  Rng rng(3);
  for (int i = 0; i < 1000; ++i) {
    std::vector<float> e(dimension);
    double norm = 0;
    for (float& v : e) {
      v = static_cast<float>(rng.Normal());
      norm += v * v;
    }
    for (float& v : e) v /= static_cast<float>(std::sqrt(norm));
    index.Add("model" + std::to_string(i), i % 2 ? "chair" : "table", e);
  }
  return index;
}

// Per object: embed the completed object, then rank the 1,000 cached models.
void BM_RetrievalQuery1000(benchmark::State& state) {
  const Inputs& in = BenchInputs();
  const DescriptorNet net;
  const RetrievalIndex index = ThousandModelIndex(net.options().embedding_dim);
  for (auto _ : state) benchmark::DoNotOptimize(index.Query(net.Embed(in.object), 5));
}
BENCHMARK(BM_RetrievalQuery1000)->Unit(benchmark::kMillisecond);

void BM_RetrievalRankOnly1000(benchmark::State& state) {
  const DescriptorNet net;
  const RetrievalIndex index = ThousandModelIndex(net.options().embedding_dim);
  const std::vector<float> query = net.Embed(BenchInputs().object);
  for (auto _ : state) benchmark::DoNotOptimize(index.Query(query, 5));
}
BENCHMARK(BM_RetrievalRankOnly1000)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace caoa
