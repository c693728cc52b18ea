#include "caoa/exe/align_train_command.h"

#include <CLI/CLI.hpp>
#include <cstdio>
#include <string>
#include <vector>

#include "caoa/align/export_weights.h"
#include "caoa/exe/commands.h"
#include "caoa/exe/library_command.h"
#include "caoa/nn/checkpoint.h"
#include "caoa/pipeline/align_train_jobs.h"
#include "caoa/util/file.h"

namespace caoa {

namespace {

void AddLoopOptions(CLI::App* app, TrainLoopOptions* loop) {
  app->add_option("--out", loop->output_dir, "folder for checkpoint, CSV log and PNG curve")
      ->required();
  app->add_option("--epochs", loop->epochs, "epochs");
  app->add_option("--batch-size", loop->batch_size, "batch size");
  app->add_option("--lr", loop->learning_rate, "initial AdamW learning rate");
  app->add_option("--min-lr", loop->min_learning_rate, "cosine floor of the learning rate");
  app->add_option("--weight-decay", loop->weight_decay, "AdamW weight decay");
  app->add_option("--seed", loop->seed, "seed of the weights, batch order and augmentation");
  app->add_option("--threads", loop->num_threads,
                  "LibTorch threads (0 = all cores; results differ in the last digits between "
                  "thread counts, docs/reliability.md)");
  app->add_flag_callback(
      "--no-resume", [loop] { loop->resume = false; },
      "start over even when a checkpoint exists (default: continue from it)");
  AddDistributedOptions(app, &loop->distributed);
}

// What a rank other than 0 prints: rank 0 evaluates and writes the files.
int ReportOtherRank(const TrainLoopOptions& loop) {
  std::printf("rank %d of %d: trained (rank 0 writes the files)\n", loop.distributed.rank,
              loop.distributed.world_size);
  return 0;
}

void AddDataOptions(CLI::App* app, AlignDataOptions* data, bool needs_dataset) {
  app->add_option("--library", data->library, "CAD library root")->required();
  if (needs_dataset) {
    app->add_option("--dataset-dir", data->dataset_dir, "completion dataset folder")->required();
    app->add_option("--dataset-name", data->dataset_name, "completion dataset name")->required();
    app->add_flag("--use-partial", data->use_partial, "partial object points, not completions");
    app->add_option("--capcm", data->capcm_weights,
                    "CAPCM weights: train on its completions of the partial points");
    app->add_option("--completion-cache", data->completion_cache,
                    "file caching the CAPCM completions (tagged by the weights and dataset)");
    app->add_option("--max-samples", data->max_samples,
                    "use at most this many samples per split (0 = all)");
  }
  app->add_option("--cad-points", data->cad_points, "CAD surface samples per model");
  AddCadLabelOptions(app, &data->labels);
}

}  // namespace

int RunTrainSem(int argc, char** argv) {
  SemTrainJobOptions options;
  bool four_class = false;
  CLI::App app("Train SEM, the symmetry encoder, on the CAD library's symmetry labels",
               "caoa train sem");
  AddDataOptions(&app, &options.data, false);
  AddLoopOptions(&app, &options.train.loop);
  app.add_flag("--four-class", four_class, "none / 2 / 4 / inf classes instead of binary");
  std::string architecture = "transformer", configuration = "compact";
  app.add_option("--architecture", architecture,
                 "transformer (the stand-in) or ptv3 (Point Transformer V3)")
      ->check(CLI::IsMember({"transformer", "ptv3"}));
  app.add_option("--configuration", configuration,
                 "ptv3 only: compact (trains on 2 CPU cores) or paper (the published encoder)")
      ->check(CLI::IsMember({"compact", "paper"}));
  if (const int code = ParseCommandOptions(&app, argc, argv); code >= 0) return code;
  if (architecture == "ptv3") {
    options.train.model =
        configuration == "paper" ? SemOptions::Ptv3Paper() : SemOptions::Ptv3Compact();
  }
  if (four_class) options.train.model.task = SemTask::kFourClass;
  const SemTrainJobResult result = RunSemTrainJob(options);
  if (!options.train.loop.distributed.is_main()) return ReportOtherRank(options.train.loop);
  std::printf("%s", result.labels.c_str());
  std::printf(
      "SEM: %d labelled train models, %d labelled held-out models, %d unlabelled left out\n",
      result.train_models, result.heldout_models, result.unlabelled_models);
  if (result.validation.count == 0) {
    std::printf("SEM: no test samples (no labelled held-out library model): not evaluated\n");
  } else {
    std::printf("SEM on %d held-out models: accuracy %.2f%%, F1 %.2f%%\n", result.validation.count,
                100 * result.validation.accuracy, 100 * result.validation.f1);
  }
  std::printf("wrote %s\n", result.embedding_cache.c_str());
  return 0;
}

int RunTrainOcam(int argc, char** argv) {
  OcamTrainJobOptions options;
  bool no_chamfer = false;
  CLI::App app("Train OCAM, the object-CAD alignment network", "caoa train ocam");
  AddDataOptions(&app, &options.data, true);
  AddLoopOptions(&app, &options.train.loop);
  app.add_option("--sem", options.data.sem_checkpoint, "SEM checkpoint (omit: OCAM without SEM)");
  app.add_flag("--no-chamfer", no_chamfer, "drop the Chamfer term from the loss");
  app.add_option("--grid", options.train.model.grid_resolution,
                 "occupancy grid resolution (dense backbone)");
  app.add_option("--backbone", options.train.model.backbone,
                 "Siamese backbone: dense (occupancy-grid stand-in) or sparse (MinkowskiFCNN)")
      ->check(CLI::IsMember({"dense", "sparse"}));
  app.add_option("--backbone-config", options.train.model.backbone_config,
                 "MinkowskiFCNN widths of the sparse backbone: compact or paper")
      ->check(CLI::IsMember({"compact", "paper"}));
  app.add_option("--voxel-size", options.train.model.voxel_size,
                 "voxel edge of the sparse backbone in the normalised object frame");
  if (const int code = ParseCommandOptions(&app, argc, argv); code >= 0) return code;
  options.train.loss.use_chamfer = !no_chamfer;
  const OcamTrainJobResult result = RunOcamTrainJob(options);
  if (!options.train.loop.distributed.is_main()) return ReportOtherRank(options.train.loop);
  std::printf("%s", result.labels.c_str());
  // ToString says "no test samples: not evaluated" when the split is empty.
  std::printf("OCAM on the test split: %s\n", result.validation.ToString().c_str());
  return 0;
}

int RunTrainRetrieval(int argc, char** argv) {
  RetrievalTrainJobOptions options;
  CLI::App app("Train the CAD retrieval descriptor (InfoNCE on object / CAD pairs)",
               "caoa train retrieval");
  AddDataOptions(&app, &options.data, true);
  AddLoopOptions(&app, &options.train.loop);
  if (const int code = ParseCommandOptions(&app, argc, argv); code >= 0) return code;
  const RetrievalTrainJobResult result = RunRetrievalTrainJob(options);
  if (!options.train.loop.distributed.is_main()) return ReportOtherRank(options.train.loop);
  std::printf("%s", result.labels.c_str());
  if (result.pools.empty()) {
    std::printf("retrieval: no test samples: not evaluated\n");
    return 0;
  }
  for (const RetrievalPoolResult& pool : result.pools) {
    const RetrievalMetrics& m = pool.metrics;
    std::printf("%s pool, %d queries: exact top-1 %.1f%% top-5 %.1f%%, category top-1 %.1f%%\n",
                pool.pool.c_str(), m.count, 100 * m.top1_exact, 100 * m.top5_exact,
                100 * m.top1_category);
  }
  return 0;
}

int RunEvalPose(int argc, char** argv) {
  PoseEvalJobOptions options;
  CLI::App app(
      "Pose errors of a trained OCAM on a dataset's test split (exit 2 when the split "
      "has no sample whose CAD model is in the library)",
      "caoa eval-pose");
  AddDataOptions(&app, &options.data, true);
  app.add_option("--model", options.checkpoint, "OCAM checkpoint")->required();
  app.add_option("--sem", options.data.sem_checkpoint, "SEM checkpoint (when OCAM uses SEM)");
  if (const int code = ParseCommandOptions(&app, argc, argv); code >= 0) return code;
  const PoseErrorSummary summary = RunPoseEvalJob(options);
  std::printf("%s\n", summary.ToString().c_str());
  return 0;
}

int RunEvalSem(int argc, char** argv) {
  SemEvalJobOptions options;
  CLI::App app(
      "Accuracy and F1 of SEM weights (stand-in or PTv3) on the CAD library's labelled held-out "
      "(val / test) models, the examples `caoa train sem` validates on",
      "caoa eval-sem");
  AddDataOptions(&app, &options.data, false);
  app.add_option("--weights", options.weights, "SEM weights or checkpoint")->required();
  if (const int code = ParseCommandOptions(&app, argc, argv); code >= 0) return code;
  const SemEvalJobResult result = RunSemEvalJob(options);
  std::printf("%s", result.labels.c_str());
  std::printf("SEM (%s) on %d held-out models: accuracy %.2f%%, F1 %.2f%%\n",
              result.architecture.c_str(), result.metrics.count, 100 * result.metrics.accuracy,
              100 * result.metrics.f1);
  return 0;
}

int RunEvalRetrieval(int argc, char** argv) {
  RetrievalEvalJobOptions options;
  CLI::App app(
      "Top-1 / top-5 CAD retrieval of a dataset's held-out objects by trained weights, "
      "among the whole library and among the models of the query's category (exit 2 "
      "when the split has no sample whose model is in the library)",
      "caoa eval-retrieval");
  AddDataOptions(&app, &options.data, true);
  app.add_option("--weights", options.weights, "retrieval weights or checkpoint")->required();
  app.add_option("--split", options.split, "queries: held-out (val and test) | val | test | train")
      ->check(CLI::IsMember({"held-out", "val", "test", "train"}));
  app.add_flag("--canonical-heading", options.canonical_heading,
               "keep each query's heading (default: a seeded random turn about its up axis)");
  app.add_option("--seed", options.seed, "seed of the query headings");
  app.add_option("--output-json", options.output_json, "write the results as JSON");
  if (const int code = ParseCommandOptions(&app, argc, argv); code >= 0) return code;
  const RetrievalEvalJobResult result = RunRetrievalEvalJob(options);
  std::printf("%s", result.labels.c_str());
  std::printf("%d queries of %d %s models, library of %d models\n", result.pools[0].metrics.count,
              result.query_models, options.split.c_str(), result.library_models);
  for (const RetrievalPoolResult& pool : result.pools) {
    const RetrievalMetrics& m = pool.metrics;
    std::printf("%-13s pool: exact top-1 %5.1f%%  top-5 %5.1f%%   category top-1 %5.1f%%\n",
                pool.pool.c_str(), 100 * m.top1_exact, 100 * m.top5_exact, 100 * m.top1_category);
  }
  std::printf("same category, chance: top-1 %.1f%%  top-5 %.1f%%\n", 100 * result.chance_top1,
              100 * result.chance_top5);
  std::printf("%-14s %8s %7s %7s %7s %9s %9s\n", "category", "queries", "models", "top-1", "top-5",
              "chance@1", "chance@5");
  for (const RetrievalCategoryResult& row : result.categories) {
    std::printf("%-14s %8d %7d %6.1f%% %6.1f%% %8.1f%% %8.1f%%\n", row.category.c_str(),
                row.metrics.count, row.library_models, 100 * row.metrics.top1_exact,
                100 * row.metrics.top5_exact, 100 * row.chance_top1, 100 * row.chance_top5);
  }
  if (!options.output_json.empty()) std::printf("wrote %s\n", options.output_json.c_str());
  return 0;
}

int RunExportWeights(int argc, char** argv) {
  std::string checkpoint, out;
  CLI::App app(
      "Write the weights of a SEM / OCAM / retrieval training checkpoint (without the "
      "optimizer state) for a models folder",
      "caoa export-weights");
  app.add_option("--checkpoint", checkpoint, "<name>.ckpt written by caoa train")->required();
  app.add_option("--out", out, "weights file to write (its folder is created)")->required();
  if (const int code = ParseCommandOptions(&app, argc, argv); code >= 0) return code;
  const std::string kind = ExportWeights(checkpoint, out);
  std::printf("wrote %s weights to %s (%llu bytes)\n", kind.c_str(), out.c_str(),
              static_cast<unsigned long long>(FileSize(out)));
  return 0;
}

int RunWeightsInfo(int argc, char** argv) {
  std::vector<std::string> files;
  CLI::App app(
      "Print the network kind, options, epoch and weights fingerprint of weights or "
      "checkpoint files (equal fingerprints: the same parameters and buffers)",
      "caoa weights-info");
  app.add_option("files", files, "weights (.pt) or checkpoint (.ckpt, checkpoint.pt) files")
      ->required();
  if (const int code = ParseCommandOptions(&app, argc, argv); code >= 0) return code;
  for (const std::string& file : files) {
    std::printf("%s", FormatWeightsInfo(file, DescribeWeightsFile(file)).c_str());
  }
  return 0;
}

}  // namespace caoa
