// `caoa train segmenter` (the built-in instance segmenter: train on one world, evaluate on
// another, write the model and its manifest) and `caoa segment` (its masks in the ScanNet
// instance-prediction format, for `caoa align --masks predicted` or any other tool).
#include "caoa/exe/segment_command.h"

#include <CLI/CLI.hpp>
#include <cstdio>
#include <string>

#include "caoa/exe/commands.h"
#include "caoa/pipeline/align_job.h"
#include "caoa/pipeline/segment_job.h"
#include "caoa/pipeline/shipped_models.h"
#include "caoa/segment/segment.h"
#include "caoa/segment/train_job.h"
#include "caoa/util/file.h"
#include "caoa/util/manifest.h"
#include "caoa/util/progress.h"
#include "caoa/util/shard.h"

namespace caoa {
namespace {

int RunTrainSegmenterImpl(int argc, char** argv) {
  SegmenterTrainJobOptions job;
  SegmenterTrainOptions& train = job.train;
  SegmenterEvalOptions& eval = job.eval;
  int threads = 1;
  CLI::App app(
      "Train the built-in instance segmenter (random forest on cluster features) on one "
      "world and evaluate it on another",
      "caoa train segmenter");
  app.add_option("--train-world", train.world_dir,
                 "world folder with scans/ and s2c_completion/per_scene/ (e.g. out/train)")
      ->required();
  app.add_option("--val-world", eval.world_dir, "world to evaluate on (e.g. out/val)")->required();
  app.add_option("--out", job.out_dir, "writes segmenter.json and manifest.json here")->required();
  app.add_option("--seed", train.seed, "forest seed");
  app.add_option("--threads", threads, "scenes and trees in parallel");
  app.add_option("--first-train-scene", train.first_scene, "skip the scenes before");
  app.add_option("--max-train-scenes", train.max_scenes, "(0 = all)");
  app.add_option("--first-val-scene", eval.first_scene, "skip the scenes before");
  app.add_option("--max-val-scenes", eval.max_scenes, "(0 = all)");
  app.add_option("--trees", train.forest.num_trees, "trees of the forest");
  app.add_option("--augment", train.augment_copies, "degraded copies of each truth instance");
  app.add_option("--max-depth", train.forest.max_depth, "depth of each tree");
  app.add_option("--cluster-radius", train.segmenter.cluster_radius_m, "clustering radius in metres");
  bool no_split = false;
  app.add_flag("--no-split", no_split, "do not train / apply the support-split classifier");
  if (const int code = ParseCommandOptions(&app, argc, argv); code >= 0) return code;
  train.segmenter.split_supported = !no_split;
  train.num_threads = threads;
  eval.num_threads = threads;
  job.command = CommandLine("./build/caoa train", argc, argv);
  const SegmenterTrainJobResult result = RunSegmenterTrainJob(job);
  const SegmenterTrainReport& report = result.report;
  std::printf(
      "trained on %d scenes, %d clusters, in %.1f s (features %.1f s, forest %.1f s); "
      "%zu forest nodes\n",
      report.scenes, report.samples, report.seconds, report.feature_seconds, report.forest_seconds,
      report.forest_nodes);
  std::printf("%s", result.metrics.Summary().c_str());
  std::printf("model: %s (%llu bytes, sha256 %s)\n", result.model_path.c_str(),
              static_cast<unsigned long long>(FileSize(result.model_path)), result.sha256.c_str());
  return 0;
}

}  // namespace

int RunTrainSegmenter(int argc, char** argv) { return RunTrainSegmenterImpl(argc, argv); }

int RunSegment(int argc, char** argv) {
  SegmentJobOptions job;
  job.segmenter = FindSegmenterPath();
  std::vector<std::string> scan_arguments;
  std::string shard_text = "0/1";
  bool quiet = false;
  CLI::App app("Instance masks of scans from the built-in segmenter, written in the ScanNet "
               "instance-prediction format (<out>/<scan>.txt + <out>/pred_mask/...); continues "
               "past failing scans",
               "caoa segment");
  app.add_option("--scans", scan_arguments,
                 "scene folders, PLY files, or folders of scene folders")
      ->required();
  app.add_option("--segmenter", job.segmenter, "model (the shipped one by default)");
  app.add_option("--out", job.out_dir, "output folder")->required();
  app.add_option("--shard", shard_text, "i/N: segment scan k when k mod N == i");
  app.add_option("--max-scan-vertices", job.max_scan_vertices,
                 "refuse scans with more mesh vertices");
  app.add_flag("--resume", job.resume,
               "keep scans that an earlier run of this shard wrote with the same model");
  app.add_flag("--quiet", quiet, "no progress output");
  if (const int code = ParseCommandOptions(&app, argc, argv); code >= 0) return code;
  if (job.segmenter.empty()) job.segmenter = DefaultSegmenterPath();  // Names where it looked.
  if (quiet) Progress::SetEnabled(false);
  job.shard = ParseShard(shard_text);
  job.scans = ExpandScanPaths(scan_arguments);
  const SegmentJobReport report = RunSegmentJob(job);
  std::printf("%s", report.Summary().c_str());
  std::printf("wrote instance predictions to %s (summary %s)\n", job.out_dir.c_str(),
              report.summary_path.c_str());
  return report.failures.empty() ? 0 : 1;
}

int RunEvalSegmenter(int argc, char** argv) {
  std::string model = FindSegmenterPath(), output_json;
  SegmenterEvalOptions eval;
  CLI::App app("Score a segmenter model on an annotated world: instance AP, recall, category "
               "accuracy and confusions, time per scene",
               "caoa eval-segmenter");
  app.add_option("--segmenter", model, "model (the shipped one by default)");
  app.add_option("--world", eval.world_dir, "world folder with scans/ and s2c_completion/")
      ->required();
  app.add_option("--first-scene", eval.first_scene, "skip the scenes before");
  app.add_option("--max-scenes", eval.max_scenes, "(0 = all)");
  app.add_option("--threads", eval.num_threads, "scenes in parallel");
  app.add_option("--output-json", output_json, "write the metrics as JSON here");
  if (const int code = ParseCommandOptions(&app, argc, argv); code >= 0) return code;
  if (model.empty()) model = DefaultSegmenterPath();
  const InstanceSegmenter segmenter = InstanceSegmenter::Load(model);
  const SegmentationMetrics metrics = EvaluateSegmenter(segmenter, eval);
  std::printf("%s", metrics.Summary().c_str());
  if (!output_json.empty()) WriteFileAtomic(output_json, metrics.ToJson() + "\n");
  return 0;
}

}  // namespace caoa
