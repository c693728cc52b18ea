#include "caoa/exe/align_command.h"

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "caoa/exe/commands.h"
#include "caoa/exe/eval_command.h"
#include "caoa/pipeline/benchmark.h"
#include "caoa/pipeline/box_eval.h"
#include "caoa/segment/segment.h"
#include "caoa/sim/runtime_world.h"
#include "caoa/sim/world.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"
#include "caoa/util/logging.h"
#include "caoa/util/progress.h"
#include "caoa/util/sha256.h"
#include "caoa/util/string.h"
#include "caoa/util/timer.h"

#ifndef CAOA_DEFAULT_MODELS_DIR
#define CAOA_DEFAULT_MODELS_DIR "models/caoa"
#endif
#ifndef CAOA_DEFAULT_SEGMENTER
#define CAOA_DEFAULT_SEGMENTER "models/segmenter/segmenter.json"
#endif

namespace caoa {

std::string DefaultModelsDir() {
  if (const char* env = std::getenv("CAOA_MODELS"); env != nullptr && *env != '\0') return env;
  return CAOA_DEFAULT_MODELS_DIR;
}

std::string DefaultSegmenterPath() {
  if (const char* env = std::getenv("CAOA_SEGMENTER"); env != nullptr && *env != '\0') return env;
  return CAOA_DEFAULT_SEGMENTER;
}

std::string SegmenterSettings(const std::string& path, double runner_up_ratio) {
  return StrCat("segmenter sha256 ", Sha256OfFile(path), ", runner-up ratio ", runner_up_ratio);
}

std::function<ScanObjects(const ScanNetScene&)> LoadSegmenterMasks(const std::string& path,
                                                                   double runner_up_ratio) {
  CategoryRanking rule;
  rule.runner_up_ratio = runner_up_ratio;
  rule.Check();
  auto segmenter = std::make_shared<const InstanceSegmenter>(InstanceSegmenter::Load(path));
  return [segmenter, rule](const ScanNetScene& scene) {
    const std::vector<SegmentedInstance> instances =
        segmenter->Segment(scene.mesh.vertices, OverSegmentationOf(scene));
    ScanObjects objects;
    for (size_t k = 0; k < instances.size(); ++k) {
      const SegmentedInstance& instance = instances[k];
      ScanObject object;
      object.ranking = rule;
      object.ranking.synsets = instance.ranked_synsets;
      double ranked_total = 0.0;
      for (const auto& ranked : instance.ranked_synsets) ranked_total += ranked.second;
      object.ranking.none_probability = std::clamp(1.0 - ranked_total, 0.0, 1.0);
      object.candidate_synsets = object.ranking.Candidates();
      if (object.candidate_synsets.empty()) {
        // No CAD object: a fallback for the scan's unclaimed model slots (aligner.h), with the
        // categories it would have if it were one.
        object.fallback = true;
        object.candidate_synsets = object.ranking.CandidatesAsObject();
        if (object.candidate_synsets.empty()) {
          objects.skipped.push_back(
              {static_cast<int>(k), "segmenter", "classified as no CAD object"});
          continue;
        }
      }
      object.instance_id = static_cast<int>(k);
      object.label = "segmenter:" + object.candidate_synsets.front();
      object.confidence = object.ranking.Probability(object.candidate_synsets.front());
      object.vertices = instance.vertices;
      objects.objects.push_back(std::move(object));
    }
    return objects;
  };
}

namespace {

// Expands each --scans argument: a scene folder or PLY file as it is, a folder of scene folders
// into its scenes; --scan-list adds one path per line (blank lines and # comments ignored).
std::vector<std::string> ExpandScans(const std::vector<std::string>& arguments,
                                     const std::string& list_file) {
  std::vector<std::string> scans = ExpandScanPaths(arguments);
  if (!list_file.empty()) {
    for (const std::string& line : Split(ReadFileToString(list_file), '\n')) {
      const std::string path = Trim(line);
      if (!path.empty() && path[0] != '#') scans.push_back(path);
    }
  }
  return scans;
}

}  // namespace

int RunAlign(int argc, char** argv) {
  AlignJobOptions job;
  job.models_dir = DefaultModelsDir();
  std::vector<std::string> scan_arguments;
  std::string scan_list, masks = "gt", method = "caoa", shard = "0/1", cache_dir;
  bool no_completion = false, no_context = false, no_sem = false, no_render = false;
  bool no_refine = false;
  bool quiet = false;
  CLI::App app("Align CAD models to the objects of scans (CAOA, or the FPFH / SHOT baselines)",
               "caoa align");
  app.add_option("--scans", scan_arguments,
                 "scene folders (ScanNet layout), PLY files, or folders of scene folders");
  app.add_option("--scan-list", scan_list, "file with one scan path per line");
  app.add_option("--library", job.library, "CAD library root (ShapeNet layout)")->required();
  app.add_option("--models", job.models_dir, "weights folder (the shipped models)");
  app.add_option("--out", job.out_dir, "output folder")->required();
  app.add_option("--masks", masks, "instance masks: gt | predicted | segmenter");
  std::string segmenter = DefaultSegmenterPath();
  app.add_option("--segmenter", segmenter, "--masks segmenter: the model (shipped one by default)");
  double runner_up_ratio = kDefaultRunnerUpRatio;
  app.add_option("--runner-up-ratio", runner_up_ratio,
                 "--masks segmenter: also consider a category whose probability is at least this "
                 "times the best one's (above 1: the best category only)");
  app.add_option("--predictions", job.predictions_dir,
                 "--masks predicted: folder of <scan>.txt in the ScanNet instance format");
  app.add_option("--min-confidence", job.min_confidence, "--masks predicted: skip below this");
  app.add_option("--cad-appearances", job.cad_appearances,
                 "retrieve only each scan's models, counted: a Scan2CAD cad_appearances.json, or "
                 "a full_annotations.json or folder of S2C per-scene files to derive it from");
  app.add_option("--method", method, "caoa | fpfh | shot");
  app.add_flag("--no-completion", no_completion, "OCAM on the partial points (ablation)");
  app.add_flag("--no-context", no_context, "CAPCM without context points (ablation)");
  app.add_flag("--no-sem", no_sem, "OCAM without the symmetry vector (ablation)");
  app.add_flag("--no-refine", no_refine, "OCAM's pose without the upright heading refinement");
  app.add_option("--fit-candidates", job.aligner.fit_candidates,
                 "pose each object with its N most similar models and keep the best fit (1 = "
                 "the most similar only)");
  bool no_count_assignment = false;
  app.add_flag("--no-count-assignment", no_count_assignment,
               "with --cad-appearances: every object takes its own best model, even beyond the "
               "scan's count of it");
  bool no_fallbacks = false;
  app.add_flag("--no-fallbacks", no_fallbacks,
               "--masks segmenter with --cad-appearances: do not align clusters taken for no CAD "
               "object for the scan's model slots that the other objects leave unclaimed");
  bool no_size_check = false;
  app.add_flag("--no-size-check", no_size_check,
               "keep poses that give a model a size implausible for its category (box diagonal "
               "outside half the 1st to 1.5x the 99th percentile of the real Scan2CAD sizes)");
  app.add_option("--context-radius", job.aligner.context_radius_m, "R_ctxt in metres");
  app.add_option("--min-points", job.aligner.min_object_points, "skip smaller masks");
  app.add_option("--threads", job.aligner.num_threads, "LibTorch threads (0 = all cores)");
  app.add_option("--cache-dir", cache_dir, "library embedding cache (default <out>/cache)");
  app.add_option("--shard", shard, "i/N: align scan k when k mod N == i");
  app.add_flag("--resume", job.resume,
               "keep scans whose alignment.json exists and records the same settings (others are "
               "aligned again)");
  app.add_option("--max-scan-vertices", job.max_scan_vertices,
                 "refuse scans with more mesh vertices (twice ScanNet's densest)");
  app.add_flag("--no-render", no_render, "skip the PNG renders");
  app.add_flag("--quiet", quiet, "no progress output");
  if (const int code = ParseCommandOptions(&app, argc, argv); code >= 0) return code;
  if (quiet) Progress::SetEnabled(false);
  job.scans = ExpandScans(scan_arguments, scan_list);
  job.masks = ParseMaskSource(masks);
  if (job.masks == MaskSource::kSegmenter) {
    job.segment = LoadSegmenterMasks(segmenter, runner_up_ratio);
    job.mask_settings = SegmenterSettings(segmenter, runner_up_ratio);
  }
  job.aligner.method = ParseAlignMethod(method);
  job.aligner.use_completion = !no_completion;
  job.aligner.use_context = !no_context;
  job.aligner.use_sem = !no_sem;
  job.aligner.refine_pose = !no_refine;
  job.aligner.fill_unclaimed_models = !no_fallbacks;
  job.aligner.respect_candidate_counts = !no_count_assignment;
  job.aligner.reject_implausible_sizes = !no_size_check;
  job.aligner.cache_dir = cache_dir.empty() ? JoinPaths(job.out_dir, "cache") : cache_dir;
  job.outputs.write_render = !no_render;
  job.shard = ParseShard(shard);
  const AlignJobReport report = RunAlignJob(job);
  std::printf("%s", report.Summary().c_str());
  std::printf("wrote %s (predictions in %s)\n", report.summary_path.c_str(),
              JoinPaths(job.out_dir, "predictions").c_str());
  return report.failures.empty() ? 0 : 1;
}

void DemoOptions::Check() const {
  CAOA_CHECK_INPUT(!work_dir.empty(), "--work", "required");
  CAOA_CHECK_INPUT(num_objects >= 1 && num_objects <= 40, "--objects", "must be in [1, 40]");
}

DemoResult RunDemoJob(const DemoOptions& options) {
  options.Check();
  DemoResult result;
  const std::string world_dir =
      JoinPaths(options.work_dir, StrCat("world_seed", options.seed, "_", options.num_objects));
  // The small library of the tiny world and one room with num_objects annotated objects.
  WorldOptions world = NamedWorld("tiny", world_dir);
  world.name = "demo";
  world.num_scenes = 1;
  world.first_scene_index = 9500;
  world.seed = options.seed;
  world.room.fixed_object_count = options.num_objects;
  const std::string annotations = JoinPaths(world_dir, "scan2cad/full_annotations.json");
  const Timer simulate;
  result.world_cached = FileExists(annotations);
  if (!result.world_cached) {
    GenerateWorld(world);
    FinalizeWorld(world_dir);
  }
  result.simulate_seconds = simulate.ElapsedSeconds();

  const std::vector<ScanAnnotation> gt = ReadFullAnnotations(annotations);
  const CadAppearances appearances =
      ReadCadAppearances(JoinPaths(world_dir, "scan2cad/cad_appearances.json"));
  std::vector<std::pair<std::string, BenchmarkResult>> rows;
  for (const bool segmented : {false, true}) {
    if (segmented && options.segmenter.empty()) continue;
    AlignJobOptions job;
    job.scans = ListScanFolders(JoinPaths(world_dir, "scans"));
    job.library = JoinPaths(world_dir, "shapenet");
    job.models_dir = options.models_dir.empty() ? DefaultModelsDir() : options.models_dir;
    job.out_dir = JoinPaths(options.work_dir, segmented ? "align_segmenter" : "align");
    job.aligner.num_threads = options.num_threads;
    job.aligner.cache_dir = JoinPaths(options.work_dir, "cache");
    // The Scan2CAD benchmark scores only models of the scan's cad_appearances: retrieve among them.
    job.cad_appearances = JoinPaths(world_dir, "scan2cad/cad_appearances.json");
    if (segmented) {
      job.masks = MaskSource::kSegmenter;
      job.segment = LoadSegmenterMasks(options.segmenter);
    }
    const AlignJobReport report = RunAlignJob(job);
    CAOA_CHECK(report.failures.empty()) << "demo scan failed: " << report.failures[0].second;
    result.align_seconds += report.seconds;
    const BenchmarkResult scored = EvaluateBenchmark(
        gt, appearances, ReadPredictionFolder(JoinPaths(job.out_dir, "predictions")));
    if (!segmented) {
      result.benchmark = scored;
      result.render_path =
          JoinPaths(job.out_dir, "scans/" + Basename(job.scans[0]) + "/render.png");
      WriteFileAtomic(JoinPaths(options.work_dir, "benchmark.json"),
                      BenchmarkResultToJson(scored, BenchmarkOptions()));
    }
    rows.emplace_back(segmented ? "CAOA, built-in segmenter masks" : "CAOA, ground-truth masks",
                      scored);
  }
  result.table = FormatBenchmarkTable(rows, TableLayout::kNineClasses);
  return result;
}

int RunDemo(int argc, char** argv) {
  DemoOptions options;
  CLI::App app("Simulate a small scene, align it with the shipped weights, score it", "caoa demo");
  app.add_option("--work", options.work_dir, "working folder (out/demo)");
  app.add_option("--models", options.models_dir, "weights folder (default: the shipped models)");
  app.add_option("--objects", options.num_objects, "annotated objects in the room (10)");
  app.add_option("--seed", options.seed, "seed of the simulated scene (7)");
  app.add_option("--threads", options.num_threads, "LibTorch threads (0 = all cores)");
  options.segmenter = DefaultSegmenterPath();
  app.add_option("--segmenter", options.segmenter,
                 "segmenter model for a second row with predicted masks (\"\" = none)");
  if (const int code = ParseCommandOptions(&app, argc, argv); code >= 0) return code;
  if (!options.segmenter.empty() && !FileExists(options.segmenter)) {
    LOG(WARNING) << options.segmenter << " not found: ground-truth masks only";
    options.segmenter.clear();
  }
  const Timer timer;
  const DemoResult result = RunDemoJob(options);
  std::printf("\nscene %s in %.1f s, aligned and scored in %.1f s\n\n",
              result.world_cached ? "reused" : "simulated", result.simulate_seconds,
              result.align_seconds);
  std::printf("%s\n", result.table.c_str());
  std::printf("ground-truth masks: %d of %d annotated objects aligned (instance average %.1f%%)\n",
              result.benchmark.Aligned(), result.benchmark.Total(),
              100.0 * result.benchmark.InstanceAverage());
  std::printf("picture: %s\n", result.render_path.c_str());
  std::printf("total %.1f s\n", timer.ElapsedSeconds());
  return 0;
}

int RunEvalBoxes(int argc, char** argv) {
  std::string scan, annotation, library, models = DefaultModelsDir(), out;
  int threads = 0;
  CLI::App app(
      "Align one annotated scan with ground-truth masks, with and without completion, and "
      "score the posed boxes against an S2C-Completion annotation (no CAD meshes needed)",
      "caoa eval-boxes");
  app.add_option("--scan", scan, "scene folder (ScanNet layout, with aggregation)")->required();
  app.add_option("--annotation", annotation, "S2C-Completion per-scene JSON")->required();
  app.add_option("--library", library, "CAD library root")->required();
  app.add_option("--models", models, "weights folder (default: the shipped models)");
  app.add_option("--out", out, "output folder")->required();
  app.add_option("--threads", threads, "LibTorch threads (0 = all cores)");
  if (const int code = ParseCommandOptions(&app, argc, argv); code >= 0) return code;
  const ScanNetScene scene = ReadScanInput(scan);
  const ScanAnnotation truth = ReadS2cScene(annotation);
  const ScanObjects objects = ObjectsFromAggregation(scene.instances);
  struct Variant {
    const char* name;
    bool completion, sem, refine;
  };
  std::string report = "# Box-level check of " + scene.scene_id + "\n\n";
  for (const Variant& variant :
       {Variant{"CAOA (w/ CAPCM+SEM)", true, true, true},
        Variant{"CAOA (No Completion)", false, false, true},
        Variant{"CAOA (w/ CAPCM+SEM), no refinement", true, true, false}}) {
    AlignerOptions options;
    options.use_completion = variant.completion;
    options.use_sem = variant.sem;
    options.refine_pose = variant.refine;
    options.num_threads = threads;
    options.cache_dir = JoinPaths(out, "cache");
    SceneAligner aligner(library, models, options);
    const SceneAlignment alignment = aligner.Align(scene.scene_id, scene.mesh.vertices, objects);
    const std::string dir =
        JoinPaths(out, StrCat("variant_", variant.completion, variant.sem, variant.refine));
    WriteSceneAlignment(dir, alignment, scene.mesh, aligner.library(), "caoa");
    const BoxEvaluation boxes = EvaluateBoxes(alignment, truth, scene.instances, aligner.library());
    report += std::string("## ") + variant.name + "\n\n" + boxes.ToMarkdown() + "\nRender: `" +
              JoinPaths(dir, "scans/" + scene.scene_id + "/render.png") + "`\n\n";
    std::printf("%s\n%s\n", variant.name, boxes.ToMarkdown().c_str());
  }
  WriteFileAtomic(JoinPaths(out, "boxes.md"), report);
  std::printf("wrote %s\n", JoinPaths(out, "boxes.md").c_str());
  return 0;
}

int RunBenchmarkCommand(int argc, char** argv) {
  BenchmarkRunOptions options;
  options.models_dir = DefaultModelsDir();
  options.work_dir = "out/benchmark";
  options.docs_dir = "docs/benchmark";
  bool no_baselines = false, no_runtime = false;
  CLI::App app("Regenerate the paper's Table 1, claims and Table 3 on a simulated world",
               "caoa benchmark");
  app.add_option("--world", options.world_dir, "simulated world (e.g. out/val)")->required();
  app.add_option("--models", options.models_dir, "weights incl. ablations (shipped models)");
  app.add_option("--work", options.work_dir, "alignment outputs (out/benchmark)");
  app.add_option("--docs", options.docs_dir, "Markdown / CSV / PNG output (docs/benchmark)");
  app.add_option("--max-scans", options.max_scans, "CAOA rows: first N scans (0 = all)");
  app.add_option("--baseline-max-scans", options.baseline_max_scans,
                 "FPFH / SHOT rows: first N scans (25)");
  std::string segmenter = DefaultSegmenterPath();
  app.add_option("--segmenter", segmenter, "segmenter model for the predicted-mask rows");
  app.add_flag("--no-baselines", no_baselines, "skip FPFH and SHOT");
  app.add_flag("--no-runtime", no_runtime, "skip the runtime table");
  app.add_option("--threads", options.num_threads, "LibTorch threads (0 = all cores)");
  if (const int code = ParseCommandOptions(&app, argc, argv); code >= 0) return code;
  options.run_baselines = !no_baselines;
  if (FileExists(segmenter)) {
    options.segment = LoadSegmenterMasks(segmenter);
  } else {
    LOG(WARNING) << segmenter << " not found: the predicted-mask rows are left out";
  }
  options.Check();  // Before the runtime worlds are generated (minutes).
  if (!no_runtime) {
    for (const int count : DefaultRuntimeObjectCounts()) {
      options.runtime_worlds.push_back({count, EnsureRuntimeWorld(options.work_dir, count)});
    }
  }
  options.command = "./build/caoa benchmark";
  for (int i = 1; i < argc; ++i) options.command += std::string(" ") + argv[i];
  const BenchmarkReport report = RunBenchmark(options);
  for (const std::string& claim : report.claims) std::printf("%s\n", claim.c_str());
  std::printf("wrote %s, %s, %s\n", report.markdown_path.c_str(), report.csv_path.c_str(),
              report.chart_path.c_str());
  return 0;
}

}  // namespace caoa
