// `caoa train segmenter` (the built-in instance segmenter: train on one world, evaluate on
// another, write the model and its manifest) and `caoa segment` (its masks in the ScanNet
// instance-prediction format, for `caoa align --masks predicted` or any other tool).
#include "caoa/exe/segment_command.h"

#include <CLI/CLI.hpp>
#include <cstdio>
#include <string>
#include <vector>

#include "caoa/exe/commands.h"
#include "caoa/pipeline/align_job.h"
#include "caoa/pipeline/segment_job.h"
#include "caoa/pipeline/shipped_models.h"
#include "caoa/segment/segment.h"
#include "caoa/segment/train_job.h"
#include "caoa/segnet/learned_train.h"
#include "caoa/util/check.h"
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

// The learned segmenter (segnet/learned_train.h): trained on one world's scans with a held-out
// part for validation and the merge threshold.
int RunTrainLearnedSegmenterImpl(int argc, char** argv) {
  LearnedSegmenterTrainOptions train;
  train.loop.epochs = 40;
  train.loop.batch_size = 4;
  train.loop.learning_rate = 1e-3;
  train.loop.min_learning_rate = 1e-5;
  train.loop.num_threads = 1;
  std::string design = "learned", segments = "auto";
  CLI::App app(
      "Train the learned instance segmenter (learned merging of over-segments, "
      "docs/segmenter.md) on a ScanNet-layout world (--design rules: the rule-based one)",
      "caoa train segmenter");
  app.add_option("--design", design, "learned (default) or rules");
  app.add_option("--train-world", train.world_dir,
                 "world folder with scans/ and s2c_completion/per_scene/ (e.g. out/twin_train)")
      ->required();
  app.add_option("--out", train.loop.output_dir,
                 "writes learned.pt, manifest.json, segmenter.ckpt and segmenter_log.csv here")
      ->required();
  app.add_option("--max-scenes", train.max_scenes, "use the first scenes only (0 = all)");
  app.add_option("--holdout-scenes", train.holdout_scenes,
                 "the last scenes, held out for validation and the merge threshold");
  app.add_option("--knn-share", train.knn_share,
                 "share of training scenes over-segmented by the k-NN rule");
  app.add_option("--pairs-per-scene", train.max_pairs_per_scene, "cluster pairs per state");
  app.add_option("--points", train.segmenter.points_per_cluster, "points per cluster");
  app.add_flag_callback(
      "--no-class-balance", [&train] { train.balance_classes = false; },
      "all classes weigh the same in the class loss (default: 1 / sqrt(instances))");
  app.add_option("--hidden", train.segmenter.hidden_width, "affinity and class head width");
  app.add_option("--width", train.segmenter.point_width, "point network width");
  app.add_option("--segments", segments, "auto | file | mesh | knn (at inference)");
  app.add_option("--epochs", train.loop.epochs, "epochs");
  app.add_option("--batch-size", train.loop.batch_size, "scenes per step");
  app.add_option("--lr", train.loop.learning_rate, "initial AdamW learning rate");
  app.add_option("--seed", train.loop.seed, "seed of the weights, states and batch order");
  app.add_option("--threads", train.loop.num_threads, "LibTorch threads");
  app.add_option("--read-threads", train.num_threads, "scenes read in parallel");
  app.add_flag_callback(
      "--no-resume", [&train] { train.loop.resume = false; },
      "start over even when a checkpoint exists (default: continue from it)");
  if (const int code = ParseCommandOptions(&app, argc, argv); code >= 0) return code;
  CAOA_CHECK_INPUT(design == "learned", "--design", "'" << design << "' is not learned or rules");
  train.segmenter.graph.source = ParseSegmentSource(segments);
  train.command = CommandLine("./build/caoa train", argc, argv);
  const LearnedSegmenterTrainResult result = TrainLearnedSegmenter(train);
  std::printf("trained on %d scenes (%d held out) in %.1f s (reading %.1f s)\n",
              result.train_scenes, result.holdout_scenes, result.train_seconds,
              result.read_seconds);
  for (const auto& [t, m] : result.threshold_metrics) {
    std::printf(
        "held out, merge threshold %.2f: AP@0.5 class-aware %.3f, agnostic %.3f, "
        "recall %.3f\n",
        t, m.ap_class, m.ap_agnostic, m.recall_at_threshold);
  }
  std::printf("chosen merge threshold %.2f; model: %s\n", result.chosen_threshold,
              result.model_path.c_str());
  return 0;
}

// Whether the arguments ask for the rule segmenter (--design rules); removes that option.
bool TakeRulesDesign(std::vector<char*>* args) {
  for (size_t k = 1; k < args->size(); ++k) {
    const std::string a = (*args)[k];
    if (a == "--design=rules") {
      args->erase(args->begin() + k);
      return true;
    }
    if (a == "--design" && k + 1 < args->size() && std::string((*args)[k + 1]) == "rules") {
      args->erase(args->begin() + k, args->begin() + k + 2);
      return true;
    }
  }
  return false;
}

}  // namespace

int RunTrainSegmenter(int argc, char** argv) {
  std::vector<char*> args(argv, argv + argc);
  if (TakeRulesDesign(&args)) {
    return RunTrainSegmenterImpl(static_cast<int>(args.size()), args.data());
  }
  return RunTrainLearnedSegmenterImpl(argc, argv);
}

int RunSegment(int argc, char** argv) {
  SegmentJobOptions job;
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
  app.add_option("--segmenter", job.segmenter,
                 "learned | rules (the shipped ones) or a model file (default: the shipped "
                 "learned one when there is one, else the rule one)");
  app.add_option("--out", job.out_dir, "output folder")->required();
  app.add_option("--shard", shard_text, "i/N: segment scan k when k mod N == i");
  app.add_option("--max-scan-vertices", job.max_scan_vertices,
                 "refuse scans with more mesh vertices");
  app.add_flag("--resume", job.resume,
               "keep scans that an earlier run of this shard wrote with the same model");
  app.add_flag("--quiet", quiet, "no progress output");
  if (const int code = ParseCommandOptions(&app, argc, argv); code >= 0) return code;
  job.segmenter = ResolveSegmenterName(job.segmenter);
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
  std::string model, output_json, scan, annotation;
  SegmenterEvalOptions eval;
  CLI::App app(
      "Score a segmenter model (learned or rules) on an annotated world or on one real "
      "scan: instance AP, recall, category accuracy and confusions, time per scene",
      "caoa eval-segmenter");
  app.add_option("--segmenter", model,
                 "model: learned | rules (the shipped ones) or a file (default: shipped)");
  app.add_option("--world", eval.world_dir, "world folder with scans/ and s2c_completion/");
  app.add_option("--scan", scan,
                 "one scan instead of a world: a ScanNet scene folder or a labelled point-cloud "
                 "export folder (<scene>_vert_all.npy, ...); needs --annotation");
  app.add_option("--annotation", annotation, "the scan's S2C-Completion per-scene file");
  app.add_option("--first-scene", eval.first_scene, "skip the scenes before");
  app.add_option("--max-scenes", eval.max_scenes, "(0 = all)");
  app.add_option("--threads", eval.num_threads, "scenes in parallel");
  app.add_option("--output-json", output_json, "write the metrics as JSON here");
  app.add_option("--iou", eval.iou_threshold, "IoU threshold of a match (AP@0.5: 0.5)");
  double merge_threshold = 0.0;
  app.add_option("--merge-threshold", merge_threshold,
                 "learned segmenter: merge threshold instead of the model's (0 = the model's)");
  if (const int code = ParseCommandOptions(&app, argc, argv); code >= 0) return code;
  model = ResolveSegmenterName(model);
  CAOA_CHECK_INPUT(scan.empty() != eval.world_dir.empty(), "--world",
                   "give either --world or --scan (with --annotation)");
  CAOA_CHECK_INPUT(scan.empty() || !annotation.empty(), "--annotation",
                   "--scan needs the scan's S2C-Completion file");
  const SegmentFunction segment = LoadSegmentFunction(model, merge_threshold);
  const SegmentationMetrics metrics =
      scan.empty() ? EvaluateSegmentFunction(segment, eval)
                   : EvaluateSegmentFunctionOnScan(segment, scan, annotation, eval.iou_threshold,
                                                   eval.use_over_segmentation);
  std::printf("%s", metrics.Summary().c_str());
  if (!output_json.empty()) WriteFileAtomic(output_json, metrics.ToJson() + "\n");
  return 0;
}

}  // namespace caoa
