#include "caoa/exe/align_command.h"

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>

#include "caoa/eval/scan2cad_benchmark.h"
#include "caoa/exe/commands.h"
#include "caoa/pipeline/align_job.h"
#include "caoa/pipeline/benchmark.h"
#include "caoa/pipeline/box_check_job.h"
#include "caoa/pipeline/demo.h"
#include "caoa/pipeline/scan_benchmark.h"
#include "caoa/pipeline/scan_statistics.h"
#include "caoa/pipeline/segmenter_masks.h"
#include "caoa/pipeline/shipped_models.h"
#include "caoa/sim/demo_world.h"
#include "caoa/sim/runtime_world.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"
#include "caoa/util/logging.h"
#include "caoa/util/manifest.h"
#include "caoa/util/progress.h"
#include "caoa/util/string.h"
#include "caoa/util/timer.h"

namespace caoa {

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
  job.models_dir = FindModelsDir();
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
  std::string segmenter;
  app.add_option("--segmenter", segmenter,
                 "--masks segmenter: learned | rules (the shipped ones) or a model file (default: "
                 "the shipped learned one when there is one, else the rule one)");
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
  if (job.models_dir.empty()) job.models_dir = DefaultModelsDir();  // Names where it looked.
  if (quiet) Progress::SetEnabled(false);
  job.scans = ExpandScans(scan_arguments, scan_list);
  job.masks = ParseMaskSource(masks);
  if (job.masks == MaskSource::kSegmenter) {
    segmenter = ResolveSegmenterName(segmenter);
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

int RunDemo(int argc, char** argv) {
  DemoWorldOptions world;
  DemoOptions options;
  CLI::App app("Simulate a small scene, align it with the shipped weights, score it", "caoa demo");
  app.add_option("--work", world.work_dir, "working folder");
  app.add_option("--models", options.models_dir, "weights folder (default: the shipped models)");
  app.add_option("--objects", world.num_objects, "annotated objects in the room");
  app.add_option("--seed", world.seed, "seed of the simulated scene");
  app.add_option("--threads", options.num_threads, "LibTorch threads (0 = all cores)");
  options.segmenter = FindSegmenterPath();
  app.add_option("--segmenter", options.segmenter,
                 "segmenter model for a second row with predicted masks (\"\" = none)");
  if (const int code = ParseCommandOptions(&app, argc, argv); code >= 0) return code;
  // Before the scene is simulated: no models is an error naming every place searched.
  if (options.models_dir.empty()) options.models_dir = DefaultModelsDir();
  if (!options.segmenter.empty() && !FileExists(options.segmenter)) {
    LOG(WARNING) << options.segmenter << " not found: ground-truth masks only";
    options.segmenter.clear();
  }
  const Timer timer;
  options.work_dir = world.work_dir;
  const DemoWorld scene = SimulateDemoWorld(world);
  const DemoResult result = RunDemoJob(options, scene.dir);
  std::printf("\nscene %s in %.1f s, aligned and scored in %.1f s\n\n",
              scene.cached ? "reused" : "simulated", scene.seconds, result.align_seconds);
  std::printf("%s\n", result.table.c_str());
  std::printf("ground-truth masks: %d of %d annotated objects aligned (instance average %.1f%%)\n",
              result.benchmark.Aligned(), result.benchmark.Total(),
              100.0 * result.benchmark.InstanceAverage());
  std::printf("picture: %s\n", result.render_path.c_str());
  std::printf("viewer: %s\n",
              result.viewer_path.empty() ? result.viewer_note.c_str() : result.viewer_path.c_str());
  std::printf("total %.1f s\n", timer.ElapsedSeconds());
  return 0;
}

int RunEvalBoxes(int argc, char** argv) {
  BoxCheckOptions options;
  options.models_dir = FindModelsDir();
  CLI::App app(
      "Align one annotated scan with ground-truth masks, with and without completion, and "
      "score the posed boxes against an S2C-Completion annotation (no CAD meshes needed)",
      "caoa eval-boxes");
  app.add_option("--scan", options.scan, "scene folder (ScanNet layout, with aggregation)")
      ->required();
  app.add_option("--annotation", options.annotation, "S2C-Completion per-scene JSON")->required();
  app.add_option("--library", options.library, "CAD library root")->required();
  app.add_option("--models", options.models_dir, "weights folder (default: the shipped models)");
  app.add_option("--out", options.out_dir, "output folder")->required();
  app.add_option("--threads", options.num_threads, "LibTorch threads (0 = all cores)");
  if (const int code = ParseCommandOptions(&app, argc, argv); code >= 0) return code;
  if (options.models_dir.empty()) options.models_dir = DefaultModelsDir();
  const BoxCheckReport report = RunBoxCheckJob(options);
  for (const BoxCheckVariant& variant : report.variants) {
    std::printf("%s\n%s\n", variant.name.c_str(), variant.boxes.ToMarkdown().c_str());
  }
  std::printf("wrote %s\n", report.report_path.c_str());
  return 0;
}

int RunBenchmarkScan(int argc, char** argv) {
  ScanBenchmarkOptions options;
  options.models_dir = FindModelsDir();
  std::string masks = "gt", method = "caoa", cache_dir;
  bool no_refine = false, no_count_assignment = false, quiet = false;
  CLI::App app(
      "Align one annotated scan, score it with the Scan2CAD benchmark against its annotation and "
      "write a per-object table (Markdown + JSON) with renders",
      "caoa benchmark-scan");
  app.add_option("--scan", options.scan, "scene folder (ScanNet layout, with aggregation)")
      ->required();
  app.add_option("--annotation", options.annotation,
                 "S2C-Completion per-scene JSON (or a folder of them, or full_annotations.json)")
      ->required();
  app.add_option("--library", options.library, "CAD library root (ShapeNet layout)")->required();
  app.add_option("--cad-appearances", options.cad_appearances,
                 "retrieve only the scan's counted models (cad_appearances.json, "
                 "full_annotations.json or a folder of S2C files); default: open retrieval");
  app.add_option("--masks", masks, "gt (the aggregation) | segmenter (the built-in one)");
  app.add_option("--segmenter", options.segmenter,
                 "--masks segmenter: learned | rules | a model file (default: the shipped learned "
                 "model)");
  app.add_option("--method", method, "caoa | fpfh | shot (the classical baselines)");
  app.add_option("--models", options.models_dir, "weights folder (default: the shipped models)");
  app.add_option("--out", options.out_dir, "output folder")->required();
  app.add_flag("--no-refine", no_refine, "OCAM's pose without the upright heading refinement");
  app.add_flag("--no-count-assignment", no_count_assignment,
               "with --cad-appearances: every object takes its own best model");
  app.add_option("--front-prior", options.aligner.refinement.front_prior_tolerance,
                 "turn a refined pose whose front faces away from the scan's objects by 180 "
                 "degrees when that fits at most (1 + this) times worse (0 = off)");
  app.add_option("--threads", options.aligner.num_threads, "LibTorch threads (0 = all cores)");
  app.add_option("--cache-dir", cache_dir, "library embedding cache (default <out>/cache)");
  app.add_flag("--quiet", quiet, "no progress output");
  if (const int code = ParseCommandOptions(&app, argc, argv); code >= 0) return code;
  if (options.models_dir.empty()) options.models_dir = DefaultModelsDir();
  if (quiet) Progress::SetEnabled(false);
  options.masks = ParseScanBenchmarkMasks(masks);
  options.aligner.method = ParseAlignMethod(method);
  if (options.masks == ScanBenchmarkMasks::kSegmenter) {
    options.segmenter = ResolveSegmenterName(options.segmenter);
  }
  options.aligner.refine_pose = !no_refine;
  options.aligner.respect_candidate_counts = !no_count_assignment;
  options.aligner.cache_dir = cache_dir;
  const ScanBenchmarkReport report = RunScanBenchmarkJob(options);
  std::printf("%s: %d of %d annotated objects aligned (ground truth as predictions: %d)\n",
              report.title.c_str(), report.score.Aligned(), report.score.benchmark.Total(),
              report.ground_truth_aligned);
  std::printf("wrote %s, %s, %s\n", report.table_path.c_str(), report.json_path.c_str(),
              report.render_path.c_str());
  return 0;
}

int RunScanStats(int argc, char** argv) {
  ScanStatisticsOptions options;
  bool quiet = false;
  CLI::App app(
      "How scans look beside their annotated CAD models: observed share of each posed CAD "
      "surface, GT mask distances and leakage, vertex density, segment sizes, unannotated "
      "context; with --reference, the table beside another scan set",
      "caoa scan-stats");
  app.add_option("--scans", options.scans, "scene folders (ScanNet layout, with aggregation)")
      ->required();
  app.add_option("--annotations", options.annotations,
                 "S2C-Completion per-scene JSON, a folder of them, or full_annotations.json")
      ->required();
  app.add_option("--library", options.library, "CAD library root (ShapeNet layout)")->required();
  app.add_option("--out", options.out_dir, "output folder (statistics.json, statistics.md)")
      ->required();
  app.add_option("--label", options.label, "name of this scan set in the table");
  app.add_option("--reference", options.reference,
                 "statistics.json of another scan set to compare with (e.g. the real scan)");
  app.add_option("--samples-per-m2", options.samples_per_m2, "CAD surface samples per m^2");
  app.add_option("--leak-distance", options.leak_distance_m,
                 "mask vertices farther than this (m) from their CAD are off-CAD");
  app.add_option("--context", options.context_m, "context grown on every box side length (m)");
  app.add_option("--seed", options.seed, "surface sampling seed");
  app.add_flag("--quiet", quiet, "no progress output");
  if (const int code = ParseCommandOptions(&app, argc, argv); code >= 0) return code;
  if (quiet) Progress::SetEnabled(false);
  const ScanStatisticsReport report = RunScanStatisticsJob(options);
  std::printf("%s\nwrote %s, %s\n", ReadFileToString(report.markdown_path).c_str(),
              report.json_path.c_str(), report.markdown_path.c_str());
  return 0;
}

int RunBenchmarkCommand(int argc, char** argv) {
  BenchmarkRunOptions options;
  options.models_dir = FindModelsDir();
  options.work_dir = "out/benchmark";
  options.docs_dir = "docs/benchmark";
  bool no_baselines = false, no_runtime = false;
  CLI::App app("Regenerate the paper's Table 1, claims and Table 3 on a simulated world",
               "caoa benchmark");
  app.add_option("--world", options.world_dir, "simulated world (e.g. out/val)")->required();
  app.add_option("--models", options.models_dir, "weights incl. ablations (shipped models)");
  app.add_option(
      "--library", options.library_dir,
      "CAD library (default <world>/shapenet; a ScanNet twin: the pool its world.json names)");
  app.add_option("--work", options.work_dir, "alignment outputs");
  app.add_option("--docs", options.docs_dir, "Markdown / CSV / PNG output");
  app.add_option("--max-scans", options.max_scans, "CAOA rows: first N scans (0 = all)");
  app.add_option("--baseline-max-scans", options.baseline_max_scans,
                 "FPFH / SHOT rows: first N scans");
  std::string segmenter;  // "" = the learned model on a ScanNet twin, the rule one otherwise.
  app.add_option("--segmenter", segmenter,
                 "segmenter for the predicted-mask rows: learned | rules | a model file (default: "
                 "learned on a ScanNet twin, rules on a procedural world)");
  app.add_flag("--no-baselines", no_baselines, "skip FPFH and SHOT");
  app.add_flag("--no-runtime", no_runtime, "skip the runtime table");
  app.add_option("--threads", options.num_threads, "LibTorch threads (0 = all cores)");
  if (const int code = ParseCommandOptions(&app, argc, argv); code >= 0) return code;
  if (options.models_dir.empty()) options.models_dir = DefaultModelsDir();
  options.run_baselines = !no_baselines;
  const std::string segmenter_name = !segmenter.empty()      ? segmenter
                                     : options.IsTwinWorld() ? "learned"
                                                             : "rules";
  std::string segmenter_path;
  try {
    segmenter_path = ResolveSegmenterName(segmenter_name);
  } catch (const InputError& error) {
    if (!segmenter.empty()) throw;  // Asked for by name: an error, not a silent omission.
    LOG(WARNING) << error.what() << ": the predicted-mask rows are left out";
  }
  if (!segmenter_path.empty() && FileExists(segmenter_path)) {
    options.segment = LoadSegmenterMasks(segmenter_path);
    options.segmenter_name = "segmenter `" + segmenter_path + "`";
  } else if (!segmenter_path.empty()) {
    if (!segmenter.empty()) throw InputError(segmenter_path, "segmenter model not found");
    LOG(WARNING) << segmenter_path << " not found: the predicted-mask rows are left out";
  }
  options.Check();  // Before the runtime worlds are generated (minutes).
  if (!no_runtime) {
    for (const int count : DefaultRuntimeObjectCounts()) {
      options.runtime_worlds.push_back({count, EnsureRuntimeWorld(options.work_dir, count)});
    }
  }
  options.command = CommandLine("./build/caoa benchmark", argc - 1, argv + 1);
  const BenchmarkReport report = RunBenchmark(options);
  for (const std::string& claim : report.claims) std::printf("%s\n", claim.c_str());
  std::printf("wrote %s, %s, %s\n", report.markdown_path.c_str(), report.csv_path.c_str(),
              report.chart_path.c_str());
  return 0;
}

}  // namespace caoa
