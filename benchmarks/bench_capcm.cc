// CAPCM speed: Chamfer kernels vs torch::cdist, inference latency and batched throughput,
// training step time. Peak resident memory (getrusage) is reported as a counter.
//   ./build/benchmarks/caoa_bench_capcm --benchmark_filter=Inference
#include <benchmark/benchmark.h>
#include <sys/resource.h>
#include <torch/torch.h>

#include <cstdlib>

#include "caoa/capcm/model.h"
#include "caoa/capcm/model_internal.h"
#include "caoa/capcm/network.h"
#include "caoa/nn/point_ops.h"
#include "caoa/nn/runtime.h"
#include "caoa/util/random.h"

namespace caoa {
namespace {

double PeakRssMb() {
  struct rusage usage {};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss / 1024.0;
}

// LibTorch threads: CAOA_BENCH_THREADS when set (e.g. 1 for single-object latency), else all cores.
void SetUpTorch() {
  static const bool configured = [] {
    const char* threads = std::getenv("CAOA_BENCH_THREADS");
    ConfigureTorchThreads(threads != nullptr ? std::atoi(threads) : 0);
    return true;
  }();
  (void)configured;
}

void BM_ChamferL1ForwardBackwardFast(benchmark::State& state) {
  SetUpTorch();
  torch::manual_seed(1);
  const torch::Tensor a = torch::rand({1, state.range(0), 3}).requires_grad_(true);
  const torch::Tensor b = torch::rand({1, state.range(0), 3}).requires_grad_(true);
  for (auto _ : state) ChamferL1Loss(a, b).backward();
}
BENCHMARK(BM_ChamferL1ForwardBackwardFast)->Arg(2048)->Unit(benchmark::kMillisecond);

void BM_ChamferL1ForwardBackwardCdist(benchmark::State& state) {
  SetUpTorch();
  torch::manual_seed(1);
  const torch::Tensor a = torch::rand({1, state.range(0), 3}).requires_grad_(true);
  const torch::Tensor b = torch::rand({1, state.range(0), 3}).requires_grad_(true);
  for (auto _ : state) CdistChamferL1Loss(a, b).backward();
}
BENCHMARK(BM_ChamferL1ForwardBackwardCdist)->Arg(2048)->Unit(benchmark::kMillisecond);

void BM_ChamferL1ForwardFast(benchmark::State& state) {
  SetUpTorch();
  torch::NoGradGuard no_grad;
  const torch::Tensor a = torch::rand({1, 2048, 3}), b = torch::rand({1, 2048, 3});
  for (auto _ : state) benchmark::DoNotOptimize(ChamferL1Loss(a, b).item<float>());
}
BENCHMARK(BM_ChamferL1ForwardFast)->Unit(benchmark::kMillisecond);

void BM_ChamferL1ForwardCdist(benchmark::State& state) {
  SetUpTorch();
  torch::NoGradGuard no_grad;
  const torch::Tensor a = torch::rand({1, 2048, 3}), b = torch::rand({1, 2048, 3});
  for (auto _ : state) benchmark::DoNotOptimize(CdistChamferL1Loss(a, b).item<float>());
}
BENCHMARK(BM_ChamferL1ForwardCdist)->Unit(benchmark::kMillisecond);

// A partial half-sphere object with a floor as context, in metres.
CompletionInput MakeInput(uint64_t seed) {
  Rng rng(seed);
  CompletionInput input;
  for (int i = 0; i < 3000; ++i) {
    Vector3f d(rng.Normal(), rng.Normal(), rng.Normal());
    d.normalize();
    if (d.x() > -0.2f) input.object.push_back(Vector3f(2, 3, 0.5f) + 0.5f * d);
    input.context.push_back(Vector3f(rng.Uniform(0.5, 3.5), rng.Uniform(1.5, 4.5), 0.0f));
  }
  return input;
}

// decoder: 0 = seed-upsample, 1 = PCN-style. compact: halves every feature width (the
// defaults otherwise): 1024 object + 1024 context rows in, 2,048 points out either way.
CapcmNetworkOptions BenchNetwork(int decoder, bool compact = false) {
  CapcmNetworkOptions options;
  options.decoder = decoder == 0 ? CapcmDecoder::kSeedUpsample : CapcmDecoder::kPcnGlobal;
  if (compact) {
    options.point_feature_dim /= 2;
    options.local_feature_dim /= 2;
    options.center_feature_dim /= 2;
    options.global_feature_dim /= 2;
    options.decoder_hidden /= 2;
  }
  return options;
}

void BM_InferenceOneObject(benchmark::State& state) {
  SetUpTorch();
  const CapcmModel model = CapcmModel::Create(BenchNetwork(state.range(0), state.range(1)), 1);
  const CompletionInput input = MakeInput(7);
  for (auto _ : state) benchmark::DoNotOptimize(model.Complete(input.object, input.context));
  state.counters["peak_rss_MB"] = PeakRssMb();
  state.counters["parameters"] = static_cast<double>(model.NumParameters());
}
BENCHMARK(BM_InferenceOneObject)
    ->ArgNames({"pcn", "compact"})
    ->Args({0, 0})
    ->Args({1, 0})
    ->Args({0, 1})
    ->Args({1, 1})
    ->Unit(benchmark::kMillisecond);

// The architectures side by side, one object per call, batch 1 (CapcmModel::Complete):
// 0 = the stand-in, 1 = ODGNet compact, 2 = ODGNet paper. Counters: parameters, multiply-adds of
// one forward pass (CapcmNetImpl::MultiplyAdds) and the output points.
CapcmNetworkOptions ArchitectureNetwork(int architecture) {
  CapcmNetworkOptions options;
  if (architecture > 0) {
    options.architecture = CapcmArchitecture::kOdgnet;
    options.odgnet = architecture == 1 ? OdgnetOptions::Compact() : OdgnetOptions::Paper();
  }
  return options;
}

void BM_ArchitectureOneObject(benchmark::State& state) {
  SetUpTorch();
  const CapcmModel model = CapcmModel::Create(ArchitectureNetwork(state.range(0)), 1);
  const CompletionInput input = MakeInput(7);
  std::vector<Vector3f> centers;
  const torch::Tensor tensor = MakeInputTensor(model.options(), {input}, &centers);
  CapcmNet net = model.impl().net;
  net->eval();
  const int64_t macs = net->MultiplyAdds(tensor);
  for (auto _ : state) benchmark::DoNotOptimize(model.Complete(input.object, input.context));
  state.counters["parameters"] = static_cast<double>(model.NumParameters());
  state.counters["GMAC"] = static_cast<double>(macs) * 1e-9;
  state.counters["output_points"] = model.options().output_points();
  state.counters["peak_rss_MB"] = PeakRssMb();
}
BENCHMARK(BM_ArchitectureOneObject)
    ->ArgNames({"architecture"})
    ->Arg(0)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond);

// A training batch of `batch` benchmark objects for `net` and random 2,048-point targets.
std::pair<torch::Tensor, torch::Tensor> TrainingBatch(const CapcmNet& net, int64_t batch) {
  std::vector<Vector3f> centers;
  std::vector<CompletionInput> inputs;
  for (int i = 0; i < batch; ++i) inputs.push_back(MakeInput(200 + i));
  return {MakeInputTensor(net->options(), inputs, &centers), torch::rand({batch, 2048, 3}) - 0.5};
}

// One AdamW step of the training loss (CapcmLoss: every level + orthogonality) per architecture.
void BM_ArchitectureTrainingStep(benchmark::State& state) {
  SetUpTorch();
  torch::manual_seed(1);
  CapcmNet net(ArchitectureNetwork(state.range(0)));
  torch::optim::AdamW optimizer(net->parameters(), torch::optim::AdamWOptions(5e-4));
  const int64_t batch = state.range(1);
  const auto [tensor, targets] = TrainingBatch(net, batch);
  for (auto _ : state) {
    optimizer.zero_grad();
    const torch::Tensor loss = CapcmLoss(net->forward(tensor), targets, 1.0);
    loss.backward();
    optimizer.step();
  }
  state.SetItemsProcessed(state.iterations() * batch);
  state.counters["peak_rss_MB"] = PeakRssMb();
}
BENCHMARK(BM_ArchitectureTrainingStep)
    ->ArgNames({"architecture", "batch"})
    ->Args({0, 8})
    ->Args({1, 8})
    ->Args({2, 2})
    ->Unit(benchmark::kMillisecond);

void BM_InferenceBatched(benchmark::State& state) {
  SetUpTorch();
  const CapcmModel model = CapcmModel::Create(BenchNetwork(0), 1);
  std::vector<CompletionInput> inputs;
  for (int i = 0; i < state.range(0); ++i) inputs.push_back(MakeInput(100 + i));
  for (auto _ : state) benchmark::DoNotOptimize(model.CompleteBatch(inputs));
  state.SetItemsProcessed(state.iterations() * state.range(0));  // objects / second
  state.counters["peak_rss_MB"] = PeakRssMb();
}
BENCHMARK(BM_InferenceBatched)->Arg(8)->Arg(32)->Unit(benchmark::kMillisecond);

// One AdamW step on a batch (forward, multi-level CD-L1 backward against 2,048 targets, step).
void BM_TrainingStep(benchmark::State& state) {
  SetUpTorch();
  torch::manual_seed(1);
  CapcmNet net(BenchNetwork(0));
  torch::optim::AdamW optimizer(net->parameters(), torch::optim::AdamWOptions(5e-4));
  const int64_t batch = state.range(0);
  const auto [tensor, targets] = TrainingBatch(net, batch);
  for (auto _ : state) {
    optimizer.zero_grad();
    const CapcmOutput output = net->forward(tensor);
    const torch::Tensor normalised = output.Normalize(targets);
    const torch::Tensor loss =
        ChamferL1Loss(output.coarse, normalised) + ChamferL1Loss(output.fine, normalised);
    loss.backward();
    optimizer.step();
  }
  state.SetItemsProcessed(state.iterations() * batch);
  state.counters["peak_rss_MB"] = PeakRssMb();
}
BENCHMARK(BM_TrainingStep)->Arg(8)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace caoa
