// `caoa train segmenter` (the built-in instance segmenter: train on one world, evaluate on
// another, write the model and its manifest) and `caoa segment` (its masks in the ScanNet
// instance-prediction format, for `caoa align --masks predicted` or any other tool).
#include "caoa/exe/segment_command.h"

#include <CLI/CLI.hpp>
#include <cstdio>
#include <string>

#include "caoa/exe/align_command.h"
#include "caoa/exe/commands.h"
#include "caoa/io/instance_masks.h"
#include "caoa/io/json.h"
#include "caoa/pipeline/align_job.h"
#include "caoa/pipeline/segment_job.h"
#include "caoa/segment/features.h"
#include "caoa/segment/segment.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"
#include "caoa/util/logging.h"
#include "caoa/util/progress.h"
#include "caoa/util/sha256.h"
#include "caoa/util/shard.h"
#include "caoa/util/version.h"

namespace caoa {
namespace {

Json ReportJson(const SegmenterTrainReport& report) {
  return {{"scenes", report.scenes},
          {"samples", report.samples},
          {"samples_per_class", report.samples_per_class},
          {"split_samples", report.split_samples},
          {"split_positives", report.split_positives},
          {"feature_seconds", report.feature_seconds},
          {"forest_seconds", report.forest_seconds},
          {"seconds", report.seconds},
          {"forest_nodes", report.forest_nodes}};
}

// What `caoa simulate` wrote into <world>/world.json (seed, scene count and first index, CAD
// split, frames: enough to simulate the world again), without its statistics table; null for a
// world without one (real data).
Json WorldParameters(const std::string& world_dir) {
  const std::string path = JoinPaths(world_dir, "world.json");
  if (!FileExists(path)) return nullptr;
  Json parameters = ReadJsonFile(path);
  if (parameters.is_object()) parameters.erase("statistics_markdown");
  return parameters;
}

int RunTrainSegmenterImpl(int argc, char** argv) {
  SegmenterTrainOptions train;
  SegmenterEvalOptions eval;
  std::string out_dir;
  int threads = 1;
  CLI::App app(
      "Train the built-in instance segmenter (random forest on cluster features) on one "
      "world and evaluate it on another",
      "caoa train segmenter");
  app.add_option("--train-world", train.world_dir,
                 "world folder with scans/ and s2c_completion/per_scene/ (out/train)")
      ->required();
  app.add_option("--val-world", eval.world_dir, "world to evaluate on (out/val)")->required();
  app.add_option("--out", out_dir, "writes segmenter.json and manifest.json here")->required();
  app.add_option("--seed", train.seed, "forest seed (1)");
  app.add_option("--threads", threads, "scenes and trees in parallel (1)");
  app.add_option("--first-train-scene", train.first_scene, "skip the scenes before (0)");
  app.add_option("--max-train-scenes", train.max_scenes, "(0 = all)");
  app.add_option("--first-val-scene", eval.first_scene, "skip the scenes before (0)");
  app.add_option("--max-val-scenes", eval.max_scenes, "(0 = all)");
  app.add_option("--trees", train.forest.num_trees, "(64)");
  app.add_option("--augment", train.augment_copies, "degraded copies of each truth instance (3)");
  app.add_option("--max-depth", train.forest.max_depth, "(14)");
  app.add_option("--cluster-radius", train.segmenter.cluster_radius_m, "metres (0.04)");
  bool no_split = false;
  app.add_flag("--no-split", no_split, "do not train / apply the support-split classifier");
  if (const int code = ParseCommandOptions(&app, argc, argv); code >= 0) return code;
  train.segmenter.split_supported = !no_split;
  train.num_threads = threads;
  eval.num_threads = threads;
  // Read first, so that a malformed world.json stops the command before the training.
  const Json train_world_parameters = WorldParameters(train.world_dir);
  const Json val_world_parameters = WorldParameters(eval.world_dir);
  CreateDirectories(out_dir);
  const std::string model_path = JoinPaths(out_dir, "segmenter.json");

  SegmenterTrainReport report;
  const InstanceSegmenter segmenter = TrainSegmenter(train, &report);
  segmenter.Save(model_path);
  std::printf(
      "trained on %d scenes, %d clusters, in %.1f s (features %.1f s, forest %.1f s); "
      "%zu forest nodes\n",
      report.scenes, report.samples, report.seconds, report.feature_seconds, report.forest_seconds,
      report.forest_nodes);
  const SegmentationMetrics metrics = EvaluateSegmenter(segmenter, eval);
  std::printf("%s", metrics.Summary().c_str());

  std::string command = "./build/caoa train";
  for (int i = 0; i < argc; ++i) command += " " + std::string(argv[i]);
  const std::string sha256 = Sha256OfFile(model_path);
  Json manifest = {
      {"model", "segmenter.json"},
      {"bytes", FileSize(model_path)},
      {"sha256", sha256},
      {"caoa_version", CAOA_VERSION},
      {"command", command},
      {"function", "TrainSegmenter(SegmenterTrainOptions{world_dir='" + train.world_dir +
                       "', first_scene=" + std::to_string(train.first_scene) + ", max_scenes=" +
                       std::to_string(train.max_scenes) + ", seed=" + std::to_string(train.seed) +
                       ", forest.num_trees=" + std::to_string(train.forest.num_trees) +
                       ", forest.max_depth=" + std::to_string(train.forest.max_depth) +
                       ", other options default}); " +
                       "EvaluateSegmenter(segmenter, SegmenterEvalOptions{world_dir='" +
                       eval.world_dir + "', first_scene=" + std::to_string(eval.first_scene) +
                       ", max_scenes=" + std::to_string(eval.max_scenes) + "})"},
      {"seed", train.seed},
      {"threads", threads},
      {"classifier", "random forest (Gini, bootstrap, class-balanced) on " +
                         std::to_string(ClusterFeatureNames().size()) + " cluster shape features"},
      {"classes", segmenter.classes()},
      {"train",
       {{"world", train.world_dir},
        {"world_parameters", train_world_parameters},
        {"report", ReportJson(report)}}},
      {"val",
       {{"world", eval.world_dir},
        {"world_parameters", val_world_parameters},
        {"metrics", ParseJsonText(metrics.ToJson(), "")}}}};
  WriteFileAtomic(JoinPaths(out_dir, "manifest.json"), manifest.dump(1) + "\n");
  std::printf("model: %s (%llu bytes, sha256 %s)\n", model_path.c_str(),
              static_cast<unsigned long long>(FileSize(model_path)), sha256.c_str());
  return 0;
}

}  // namespace

int RunTrainSegmenter(int argc, char** argv) { return RunTrainSegmenterImpl(argc, argv); }

int RunSegment(int argc, char** argv) {
  SegmentJobOptions job;
  job.segmenter = DefaultSegmenterPath();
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
  std::string model = DefaultSegmenterPath(), output_json;
  SegmenterEvalOptions eval;
  CLI::App app("Score a segmenter model on an annotated world: instance AP, recall, category "
               "accuracy and confusions, time per scene",
               "caoa eval-segmenter");
  app.add_option("--segmenter", model, "model (the shipped one by default)");
  app.add_option("--world", eval.world_dir, "world folder with scans/ and s2c_completion/")
      ->required();
  app.add_option("--first-scene", eval.first_scene, "skip the scenes before (0)");
  app.add_option("--max-scenes", eval.max_scenes, "(0 = all)");
  app.add_option("--threads", eval.num_threads, "scenes in parallel (1)");
  app.add_option("--output-json", output_json, "write the metrics as JSON here");
  if (const int code = ParseCommandOptions(&app, argc, argv); code >= 0) return code;
  const InstanceSegmenter segmenter = InstanceSegmenter::Load(model);
  const SegmentationMetrics metrics = EvaluateSegmenter(segmenter, eval);
  std::printf("%s", metrics.Summary().c_str());
  if (!output_json.empty()) WriteFileAtomic(output_json, metrics.ToJson() + "\n");
  return 0;
}

}  // namespace caoa
