#include "caoa/segment/train_job.h"

#include "caoa/io/json.h"
#include "caoa/segment/features.h"
#include "caoa/util/file.h"
#include "caoa/util/manifest.h"
#include "caoa/util/sha256.h"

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

// The functions and the options that made the model, as a call a reader can repeat.
std::string FunctionCall(const SegmenterTrainOptions& train, const SegmenterEvalOptions& eval) {
  return "TrainSegmenter(SegmenterTrainOptions{world_dir='" + train.world_dir +
         "', first_scene=" + std::to_string(train.first_scene) +
         ", max_scenes=" + std::to_string(train.max_scenes) +
         ", seed=" + std::to_string(train.seed) +
         ", forest.num_trees=" + std::to_string(train.forest.num_trees) +
         ", forest.max_depth=" + std::to_string(train.forest.max_depth) +
         ", other options default}); " +
         "EvaluateSegmenter(segmenter, SegmenterEvalOptions{world_dir='" + eval.world_dir +
         "', first_scene=" + std::to_string(eval.first_scene) +
         ", max_scenes=" + std::to_string(eval.max_scenes) + "})";
}

}  // namespace

SegmenterTrainJobResult RunSegmenterTrainJob(const SegmenterTrainJobOptions& options) {
  const SegmenterTrainOptions& train = options.train;
  const SegmenterEvalOptions& eval = options.eval;
  const Json train_world_parameters = WorldParameters(train.world_dir);
  const Json val_world_parameters = WorldParameters(eval.world_dir);
  CreateDirectories(options.out_dir);
  SegmenterTrainJobResult result;
  result.model_path = JoinPaths(options.out_dir, "segmenter.json");
  const InstanceSegmenter segmenter = TrainSegmenter(train, &result.report);
  segmenter.Save(result.model_path);
  result.metrics = EvaluateSegmenter(segmenter, eval);
  result.sha256 = Sha256OfFile(result.model_path);

  Json manifest = ManifestProvenance(options.command);
  manifest.update(Json{
      {"model", "segmenter.json"},
      {"bytes", FileSize(result.model_path)},
      {"sha256", result.sha256},
      {"function", FunctionCall(train, eval)},
      {"seed", train.seed},
      {"threads", train.num_threads},
      {"classifier", "random forest (Gini, bootstrap, class-balanced) on " +
                         std::to_string(ClusterFeatureNames().size()) + " cluster shape features"},
      {"classes", segmenter.classes()},
      {"train",
       {{"world", train.world_dir},
        {"world_parameters", train_world_parameters},
        {"report", ReportJson(result.report)}}},
      {"val",
       {{"world", eval.world_dir},
        {"world_parameters", val_world_parameters},
        {"metrics", ParseJsonText(result.metrics.ToJson(), "")}}}});
  WriteManifest(JoinPaths(options.out_dir, "manifest.json"), manifest);
  return result;
}

}  // namespace caoa
