#include "caoa/exe/capcm_command.h"

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>

#include "caoa/capcm/evaluate.h"
#include "caoa/capcm/model.h"
#include "caoa/capcm/train.h"
#include "caoa/exe/commands.h"
#include "caoa/nn/runtime.h"
#include "caoa/pipeline/completion_pictures.h"
#include "caoa/pipeline/learning_curves.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"

namespace caoa {

int RunTrainCapcm(int argc, char** argv) {
  CapcmTrainOptions options;
  std::string decoder = CapcmDecoderName(options.network.decoder);
  std::string schedule = "step";
  CLI::App app("Train CAPCM, the context-aware point cloud completion network", "caoa train capcm");
  app.add_option("--data", options.dataset_dir, "dataset folder (dataset/storage.h)")->required();
  app.add_option("--name", options.dataset_name,
                 "dataset name in the folder; several separated by commas are mixed")
      ->required();
  app.add_option("--val-data", options.val_dataset_dir, "validation dataset folder (--data)");
  app.add_option("--val-name", options.val_dataset_name, "validation dataset (the first --name)");
  bool keep_synthetic_axes = false;
  app.add_flag("--keep-synthetic-axes", keep_synthetic_axes,
               "train on synthetic samples in the ShapeNet frame (+Y up, canonical heading) "
               "instead of turning them to +Z up with a random heading");
  app.add_option("--out", options.out_dir, "checkpoint, weights, log.csv, curve.png")->required();
  app.add_option("--train-split", options.train_split, "split trained on");
  app.add_option("--val-split", options.val_split,
                 "split validated on after every epoch ('' skips validation)");
  app.add_option("--epochs", options.epochs, "epochs");
  app.add_option("--batch-size", options.batch_size, "samples per batch");
  app.add_option("--target-points", options.target_points, "target points per sample");
  app.add_option("--lr", options.learning_rate, "AdamW learning rate");
  app.add_option("--weight-decay", options.weight_decay, "AdamW weight decay");
  app.add_option("--schedule", schedule, "step (x0.8 every 20 epochs) or cosine")
      ->check(CLI::IsMember({"step", "cosine"}));
  app.add_option("--lr-step", options.lr_step_epochs, "step schedule: epochs per decay step");
  app.add_option("--lr-gamma", options.lr_gamma, "step schedule: factor of each decay step");
  app.add_option("--min-lr", options.min_learning_rate, "floor of the learning rate");
  app.add_option("--seed", options.seed, "seed of the weights and the batch order");
  app.add_flag("--resume", options.resume, "continue from <out>/checkpoint.pt");
  app.add_option("--init-weights", options.init_weights,
                 "start from these CAPCM weights (fine-tuning) instead of random ones");
  app.add_option("--threads", options.threads,
                 "LibTorch threads (0 = all cores; results differ in the last digits between "
                 "thread counts, docs/reliability.md)");
  AddDistributedOptions(&app, &options.distributed);
  app.add_option("--max-batches", options.max_batches_per_epoch, "batches per epoch (0 = all)");
  app.add_option("--max-val-samples", options.max_val_samples, "validation samples (0 = all)");
  std::string architecture = CapcmArchitectureName(options.network.architecture);
  std::string odgnet_size = "compact";
  app.add_option("--architecture", architecture,
                 "standin (EdgeConv + seeds + one x4 stage) or odgnet (docs/networks.md)")
      ->check(CLI::IsMember({"standin", "odgnet"}));
  app.add_option("--odgnet-size", odgnet_size,
                 "odgnet: compact (2,048 points, trains on a CPU) or paper (the published PCN "
                 "widths and depths, 16,384 points)")
      ->check(CLI::IsMember({"compact", "paper"}));
  app.add_option("--orthogonality-weight", options.orthogonality_weight,
                 "odgnet: weight of the dictionaries' orthogonality loss");
  app.add_option("--decoder", decoder, "standin: seed-upsample or pcn")
      ->check(CLI::IsMember({"seed-upsample", "pcn"}));
  app.add_option("--object-points", options.network.object_points, "object points of the input");
  app.add_option("--context-points", options.network.context_points,
                 "context points of the input (0 = the normal setting, object points only)");
  if (const int code = ParseCommandOptions(&app, argc, argv); code >= 0) return code;
  options.network.decoder = ParseCapcmDecoder(decoder);
  options.network.architecture = ParseCapcmArchitecture(architecture);
  options.network.odgnet = OdgnetOptionsNamed(odgnet_size);
  options.synthetic_to_scan_axes = !keep_synthetic_axes;
  options.schedule = schedule == "cosine" ? LrSchedule::kCosine : LrSchedule::kStep;
  options.on_epoch_end = CapcmCurveWriter(options.out_dir);
  const CapcmTrainResult result = TrainCapcm(options);
  if (!options.distributed.is_main()) {
    std::printf("rank %d of %d: trained (rank 0 writes the files)\n", options.distributed.rank,
                options.distributed.world_size);
    return 0;
  }
  const CapcmEpochRecord& last = result.history.back();
  char validation[160];
  if (!std::isnan(last.val_cd_l1_x1000)) {
    std::snprintf(validation, sizeof(validation), "val CD-L1 x1000 %.3f, CD-L2 x1000 %.3f",
                  last.val_cd_l1_x1000, last.val_cd_l2_x1000);
  } else if (options.val_split.empty()) {
    std::snprintf(validation, sizeof(validation), "validation skipped (--val-split '')");
  } else {
    std::snprintf(validation, sizeof(validation),
                  "val: no test samples in split '%s': not evaluated", options.val_split.c_str());
  }
  std::printf("trained epochs %d-%d: train loss %.5f, %s, peak RSS %lld MB\nweights: %s\n",
              result.first_epoch_run, last.epoch, last.train_loss, validation,
              static_cast<long long>(result.peak_rss_kb / 1024), result.weights_path.c_str());
  return 0;
}

int RunEvalCompletion(int argc, char** argv) {
  std::string weights, data, name, out_json, picture_path;
  int threads = 0;
  CompletionEvalOptions options;
  options.num_pictures = 4;
  CLI::App app("Mean CD-L1 / CD-L2 (x1000) of a CAPCM model on a completion dataset split",
               "caoa eval-completion");
  app.add_option("--weights", weights, "weights.pt written by caoa train capcm")->required();
  app.add_option("--data", data, "dataset folder")->required();
  app.add_option("--name", name, "dataset name")->required();
  app.add_option("--split", options.split, "split ('' = all)");
  app.add_option("--max-samples", options.max_samples, "samples evaluated (0 = all)");
  app.add_option("--batch-size", options.batch_size, "samples per batch");
  app.add_option("--picture", picture_path, "PNG of the first completions");
  app.add_option("--pictures", options.num_pictures, "completions in the picture");
  app.add_option("--output-json", out_json, "write the metrics as JSON here");
  app.add_option("--threads", threads, "LibTorch threads (0 = all cores)");
  if (const int code = ParseCommandOptions(&app, argc, argv); code >= 0) return code;
  // Without a picture no sample is kept (a negative count still fails the options' check).
  if (picture_path.empty() && options.num_pictures > 0) options.num_pictures = 0;
  ConfigureTorchThreads(threads);
  const CapcmModel model = CapcmModel::Load(weights);
  const DatasetReader reader = DatasetReader::Open(data, name);
  const CompletionEvalResult result = EvaluateCompletion(model, reader, options);
  if (!picture_path.empty()) WriteEvaluatedCompletions(result, picture_path);
  std::printf("%d samples: CD-L1 x1000 %.3f, CD-L2 x1000 %.3f\n", result.num_samples,
              result.mean_cd_l1_x1000, result.mean_cd_l2_x1000);
  if (!out_json.empty()) {
    WriteFileAtomic(out_json, StrCat("{\"num_samples\": ", result.num_samples,
                                     ", \"cd_l1_x1000\": ", result.mean_cd_l1_x1000,
                                     ", \"cd_l2_x1000\": ", result.mean_cd_l2_x1000, "}\n"));
  }
  if (!picture_path.empty()) std::printf("wrote %s\n", picture_path.c_str());
  return 0;
}

int RunCompareCompletion(int argc, char** argv) {
  std::vector<std::string> weights, labels;
  std::string data, name, out_png;
  int threads = 0;
  CompletionComparisonOptions options;
  CLI::App app("Completions of several CAPCM models on the same samples, side by side",
               "caoa compare-completion");
  app.add_option("--weights", weights, "weights.pt of each model (repeat)")->required();
  app.add_option("--label", labels, "caption of each model (repeat; default: the file name)");
  app.add_option("--data", data, "dataset folder")->required();
  app.add_option("--name", name, "dataset name")->required();
  app.add_option("--split", options.split, "split ('' = all)");
  app.add_option("--samples", options.num_samples, "rows, spread over the split");
  app.add_option("--title", options.title, "title above the grid (a colour legend)");
  app.add_option("--out", out_png, "PNG to write")->required();
  app.add_option("--threads", threads, "LibTorch threads (0 = all cores)");
  if (const int code = ParseCommandOptions(&app, argc, argv); code >= 0) return code;
  CAOA_CHECK_INPUT(
      labels.empty() || labels.size() == weights.size(), "--label",
      "give one --label per --weights (" << weights.size() << "), got " << labels.size());
  ConfigureTorchThreads(threads);
  std::vector<CapcmModel> models;
  for (const std::string& path : weights) models.push_back(CapcmModel::Load(path));
  std::vector<LabelledCapcmModel> labelled;
  for (size_t i = 0; i < models.size(); ++i) {
    labelled.push_back({labels.empty() ? Basename(weights[i]) : labels[i], &models[i]});
  }
  const DatasetReader reader = DatasetReader::Open(data, name);
  WritePng(out_png, CompareCompletions(labelled, reader, options));
  std::printf("wrote %s\n", out_png.c_str());
  return 0;
}

}  // namespace caoa
