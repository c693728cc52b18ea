// Speed of the whole CAOA alignment of one scene and of its refinement stage, in one process
// after a warm-up (the figures of docs/end-to-end.md "Runtime" and the benchmark's Table 3 are
// in-process too; a fresh `caoa align` process adds LibTorch's first-call costs).
//   ./build/benchmarks/caoa_bench_pipeline
//   CAOA_BENCH_WORLD=out/benchmark/runtime_world_20 ./build/benchmarks/caoa_bench_pipeline
// BM_AlignScene needs a world written by `caoa benchmark` (its runtime scenes) or `caoa simulate`
// and the shipped weights; it is skipped with a message when they are missing.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <memory>

#include "caoa/align/point_prep.h"
#include "caoa/io/scan2cad.h"
#include "caoa/io/scannet.h"
#include "caoa/nn/runtime.h"
#include "caoa/pipeline/align_job.h"
#include "caoa/pipeline/aligner.h"
#include "caoa/pipeline/pose_refinement.h"
#include "caoa/pipeline/scan_objects.h"
#include "caoa/sim/cad_generator.h"
#include "caoa/util/file.h"

namespace caoa {
namespace {

std::string EnvOr(const char* name, const std::string& fallback) {
  const char* value = std::getenv(name);
  return value != nullptr && *value != '\0' ? value : fallback;
}

// One chair seen from one side (observed) and completed (all around), posed 0.5 rad off the
// heading the refinement starts from.
void BM_RefinePoseUpright(benchmark::State& state) {
  const CadModel model = GenerateCadModel("chair", 7);
  const Points cad = SampleMeshPoints(model.mesh, 2048, 1);
  Pose9 truth;
  truth.translation = Eigen::Vector3d(1.0, 2.0, 0.45);
  truth.rotation = Eigen::Quaterniond(UprightRotation(0.9));
  truth.scale = Eigen::Vector3d(0.6, 0.9, 0.55);
  const Points completed = TransformedPoints(truth.Matrix(), SampleMeshPoints(model.mesh, 2048, 2));
  Points observed;
  for (const Vector3f& p : completed) {
    if (p.x() < 1.05f) observed.push_back(p);
  }
  Pose9 start = truth;
  start.rotation = Eigen::Quaterniond(UprightRotation(0.4));
  for (auto _ : state) benchmark::DoNotOptimize(RefinePoseUpright(observed, completed, cad, start));
}
BENCHMARK(BM_RefinePoseUpright)->Unit(benchmark::kMicrosecond);

struct SceneInputs {
  std::string error;
  std::string scan_id;
  Points points;
  ScanObjects objects;
  std::vector<std::string> candidates;
  std::unique_ptr<SceneAligner> aligner;
};

SceneInputs& Scene() {
  static SceneInputs inputs = [] {
    SceneInputs in;
    const std::string world =
        EnvOr("CAOA_BENCH_WORLD", JoinPaths(CAOA_SOURCE_DIR, "out/benchmark/runtime_world_20"));
    const std::string models =
        EnvOr("CAOA_BENCH_MODELS", JoinPaths(CAOA_SOURCE_DIR, "models/caoa"));
    const std::string scans = JoinPaths(world, "scans");
    if (!DirectoryExists(scans) || !FileExists(JoinPaths(models, "ocam.pt"))) {
      in.error = "no world at " + world + " or no weights in " + models +
                 " (run caoa benchmark, or set CAOA_BENCH_WORLD / CAOA_BENCH_MODELS)";
      return in;
    }
    const std::vector<std::string> folders = ListScanFolders(scans);
    if (folders.empty()) {
      in.error = "no scans in " + scans;
      return in;
    }
    const ScanNetScene scene = ReadScanNetScene(folders.front());
    in.scan_id = scene.scene_id;
    in.points = scene.mesh.vertices;
    in.objects = ObjectsFromAggregation(scene.instances);
    const std::string appearances_path = JoinPaths(world, "scan2cad/cad_appearances.json");
    if (FileExists(appearances_path)) {
      const CadAppearances appearances = ReadCadAppearances(appearances_path);
      in.candidates = CandidateModels(&appearances, in.scan_id);
    }
    AlignerOptions options;
    options.num_threads = std::atoi(EnvOr("CAOA_BENCH_THREADS", "0").c_str());
    in.aligner = std::make_unique<SceneAligner>(JoinPaths(world, "shapenet"), models, options);
    in.aligner->Align(in.scan_id, in.points, in.objects, in.candidates);  // Warm-up.
    return in;
  }();
  return inputs;
}

void BM_AlignScene(benchmark::State& state) {
  SceneInputs& in = Scene();
  if (!in.error.empty()) {
    state.SkipWithError(in.error.c_str());
    return;
  }
  StageSeconds sum;
  size_t aligned = 0;
  for (auto _ : state) {
    const SceneAlignment result =
        in.aligner->Align(in.scan_id, in.points, in.objects, in.candidates);
    aligned = result.objects.size();
    sum.completion += result.seconds.completion;
    sum.retrieval += result.seconds.retrieval;
    sum.alignment += result.seconds.alignment;
    sum.refinement += result.seconds.refinement;
  }
  const auto average = [&](double total) {
    return benchmark::Counter(total, benchmark::Counter::kAvgIterations);
  };
  state.counters["objects"] = static_cast<double>(aligned);
  state.counters["capcm_s"] = average(sum.completion);
  state.counters["retrieval_s"] = average(sum.retrieval);
  state.counters["ocam_s"] = average(sum.alignment);
  state.counters["refine_s"] = average(sum.refinement);
}
BENCHMARK(BM_AlignScene)->Unit(benchmark::kMillisecond)->MinTime(3.0);

}  // namespace
}  // namespace caoa
