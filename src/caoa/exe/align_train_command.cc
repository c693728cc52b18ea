#include "caoa/exe/align_train_command.h"

#include <CLI/CLI.hpp>
#include <cstdio>
#include <map>
#include <optional>

#include "caoa/align/ocam.h"
#include "caoa/align/point_prep.h"
#include "caoa/align/retrieval.h"
#include "caoa/align/sem.h"
#include "caoa/capcm/model.h"
#include "caoa/dataset/storage.h"
#include "caoa/eval/annotation_statistics.h"
#include "caoa/exe/commands.h"
#include "caoa/nn/checkpoint.h"
#include "caoa/pipeline/learning_curves.h"
#include "caoa/sim/cad_library.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"
#include "caoa/util/logging.h"
#include "caoa/util/progress.h"
#include "caoa/util/random.h"
#include "caoa/util/string.h"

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
}

void AddDataOptions(CLI::App* app, AlignDataOptions* data, bool needs_dataset) {
  app->add_option("--library", data->library, "CAD library root")->required();
  if (needs_dataset) {
    app->add_option("--dataset-dir", data->dataset_dir, "completion dataset folder")->required();
    app->add_option("--dataset-name", data->dataset_name, "completion dataset name")->required();
    app->add_flag("--use-partial", data->use_partial, "partial object points, not completions");
    app->add_option("--capcm", data->capcm_weights,
                    "CAPCM weights: train on its completions of the partial points");
    app->add_option("--max-samples", data->max_samples,
                    "use at most this many samples per split (0 = all)");
  }
  app->add_option("--cad-points", data->cad_points, "CAD surface samples per model");
}

// The library's models; a broken file is skipped with a warning (as `caoa align` and the dataset
// builders do), so that one bad OBJ does not stop a training.
std::vector<CadModel> LoadLibrary(const std::string& root) {
  std::vector<std::string> skipped;
  std::vector<CadModel> models = LoadCadModelsSkippingBroken(ListCadLibrary(root), &skipped);
  if (!skipped.empty()) {
    LOG(WARNING) << skipped.size() << " CAD models of " << root << " skipped (unreadable or "
                 << "without area), " << models.size() << " used";
  }
  CAOA_CHECK_INPUT(!models.empty(), root, "no readable CAD models");
  return models;
}

// Puts CAPCM's completion of each sample's partial object (and context) into `target`, so that
// the networks downstream of CAPCM train on the points they see at inference time.
void ReplaceTargetsByCompletions(const CapcmModel& capcm, std::vector<CompletionSample>* samples) {
  constexpr size_t kBatch = 16;
  Progress progress("CAPCM completions", samples->size());
  for (size_t begin = 0; begin < samples->size(); begin += kBatch) {
    const size_t end = std::min(samples->size(), begin + kBatch);
    std::vector<CompletionInput> inputs;
    for (size_t i = begin; i < end; ++i) {
      inputs.push_back({(*samples)[i].object, (*samples)[i].context});
    }
    std::vector<Points> completed = capcm.CompleteBatch(inputs);
    for (size_t i = begin; i < end; ++i) (*samples)[i].target = std::move(completed[i - begin]);
    progress.Advance(end - begin);
  }
  progress.Finish();
}

// Dataset samples of a split, with their models in the library.
struct AlignData {
  std::map<std::string, const CadModel*> models;
  std::vector<CompletionSample> train, test;
};

AlignData LoadAlignData(const AlignDataOptions& options, const std::vector<CadModel>& library) {
  AlignData data;
  for (const CadModel& model : library) data.models[model.Key()] = &model;
  const DatasetReader reader = DatasetReader::Open(options.dataset_dir, options.dataset_name);
  std::vector<std::string> flat;
  for (size_t i = 0; i < reader.size(); ++i) {
    const SampleEntry& entry = reader.entry(i);
    if (!data.models.count(entry.catid_cad + "_" + entry.id_cad)) continue;
    auto& split = entry.split == "test" ? data.test : data.train;
    if (options.max_samples > 0 && split.size() >= static_cast<size_t>(options.max_samples)) {
      continue;
    }
    CompletionSample sample = reader.Read(i);
    // A flat pose (one scale component ~0, as 74 real annotations have) is no pose target; the
    // S2C builder skips such models, a dataset written by an older build may still hold them.
    if (IsFlatScale(sample.scan_from_cad.scale)) {
      flat.push_back(sample.sample_id + " (" + entry.catid_cad + "_" + entry.id_cad + ")");
      continue;
    }
    split.push_back(std::move(sample));
  }
  if (!flat.empty()) {
    LOG(WARNING) << flat.size() << " samples with a flat pose (one scale component ~0) skipped: "
                 << JoinNamesForLog(flat, flat.size());
  }
  CAOA_CHECK_INPUT(!data.train.empty() || !data.test.empty(), options.dataset_dir,
                   "no sample whose CAD model is in the library");
  LOG(INFO) << data.train.size() << " train and " << data.test.size() << " test samples";
  if (!options.capcm_weights.empty()) {
    const CapcmModel capcm = CapcmModel::Load(options.capcm_weights);
    ReplaceTargetsByCompletions(capcm, &data.train);
    ReplaceTargetsByCompletions(capcm, &data.test);
  }
  return data;
}

std::vector<OcamExample> MakeOcamExamples(const std::vector<CompletionSample>& samples,
                                          const AlignData& data, const AlignDataOptions& options,
                                          const EmbeddingCache* sem) {
  std::vector<OcamExample> examples;
  for (const CompletionSample& sample : samples) {
    const std::string key = sample.catid_cad + "_" + sample.id_cad;
    const CadModel& model = *data.models.at(key);
    Points cad = SampleMeshPoints(model.mesh, options.cad_points, DeriveSeed(7, key));
    std::vector<float> embedding = sem != nullptr ? *sem->Find(key) : std::vector<float>();
    examples.push_back(
        MakeOcamExample(sample, std::move(cad), std::move(embedding), !options.use_partial));
  }
  return examples;
}

}  // namespace

void AlignDataOptions::Check() const {
  CAOA_CHECK_INPUT(DirectoryExists(library), library, "CAD library not found");
  CAOA_CHECK_INPUT(dataset_dir.empty() || DirectoryExists(dataset_dir), dataset_dir,
                   "dataset folder not found");
  CAOA_CHECK_INPUT(sem_checkpoint.empty() || FileExists(sem_checkpoint), sem_checkpoint,
                   "SEM checkpoint not found");
  CAOA_CHECK_INPUT(cad_points >= 16, "--cad-points", "must be >= 16");
  CAOA_CHECK_INPUT(capcm_weights.empty() || FileExists(capcm_weights), capcm_weights,
                   "CAPCM weights not found");
  CAOA_CHECK_INPUT(capcm_weights.empty() || !use_partial, "--capcm",
                   "cannot be combined with --use-partial");
}

int RunTrainSem(int argc, char** argv) {
  AlignDataOptions data;
  SemTrainOptions options;
  bool four_class = false;
  CLI::App app("Train SEM, the symmetry encoder, on the CAD library's symmetry labels",
               "caoa train sem");
  AddDataOptions(&app, &data, false);
  AddLoopOptions(&app, &options.loop);
  app.add_flag("--four-class", four_class, "none / 2 / 4 / inf classes instead of binary");
  if (const int code = ParseCommandOptions(&app, argc, argv); code >= 0) return code;
  data.Check();
  EnsureWritableFolder(options.loop.output_dir);
  options.loop.on_epoch_end = LossCurveWriter(options.loop.output_dir, "sem");
  if (four_class) options.model.task = SemTask::kFourClass;
  const std::vector<CadModel> library = LoadLibrary(data.library);
  std::vector<CadModel> train_models, test_models;
  for (const CadModel& model : library) {
    (model.split == "test" ? test_models : train_models).push_back(model);
  }
  const SemTrainResult result =
      TrainSem(MakeSemExamples(train_models, data.cad_points, 1),
               MakeSemExamples(test_models, data.cad_points, 1), options);
  if (result.validation.count == 0) {
    std::printf("SEM: no test samples (no library model in the test split): not evaluated\n");
  } else {
    std::printf("SEM on %d held-out models: accuracy %.2f%%, F1 %.2f%%\n",
                result.validation.count, 100 * result.validation.accuracy,
                100 * result.validation.f1);
  }
  const std::string cache = JoinPaths(options.loop.output_dir, "sem_embeddings.bin");
  BuildSemEmbeddingCache(result.encoder, library, cache);
  std::printf("wrote %s\n", cache.c_str());
  return 0;
}

int RunTrainOcam(int argc, char** argv) {
  AlignDataOptions data;
  OcamTrainOptions options;
  bool no_chamfer = false;
  CLI::App app("Train OCAM, the object-CAD alignment network", "caoa train ocam");
  AddDataOptions(&app, &data, true);
  AddLoopOptions(&app, &options.loop);
  app.add_option("--sem", data.sem_checkpoint, "SEM checkpoint (omit: OCAM without SEM)");
  app.add_flag("--no-chamfer", no_chamfer, "drop the Chamfer term from the loss");
  app.add_option("--grid", options.model.grid_resolution, "occupancy grid resolution");
  if (const int code = ParseCommandOptions(&app, argc, argv); code >= 0) return code;
  data.Check();
  EnsureWritableFolder(options.loop.output_dir);
  options.loop.on_epoch_end = LossCurveWriter(options.loop.output_dir, "ocam");
  options.loss.use_chamfer = !no_chamfer;
  const std::vector<CadModel> library = LoadLibrary(data.library);
  const AlignData split = LoadAlignData(data, library);
  std::unique_ptr<EmbeddingCache> sem;
  if (!data.sem_checkpoint.empty()) {
    const SymmetryEncoder encoder = SymmetryEncoder::Load(data.sem_checkpoint);
    sem = std::make_unique<EmbeddingCache>(BuildSemEmbeddingCache(
        encoder, library, JoinPaths(Dirname(data.sem_checkpoint), "sem_embeddings.bin")));
    options.model.sem_dim = encoder.options().embedding_dim;
  }
  options.model.use_sem = sem != nullptr;
  const OcamTrainResult result =
      TrainOcam(MakeOcamExamples(split.train, split, data, sem.get()),
                MakeOcamExamples(split.test, split, data, sem.get()), options);
  std::printf("OCAM on the test split: %s\n", result.validation.ToString().c_str());  // Says
                                                  // "no test samples: not evaluated" when empty.
  return 0;
}

int RunTrainRetrieval(int argc, char** argv) {
  AlignDataOptions data;
  RetrievalTrainOptions options;
  CLI::App app("Train the CAD retrieval descriptor (InfoNCE on object / CAD pairs)",
               "caoa train retrieval");
  AddDataOptions(&app, &data, true);
  AddLoopOptions(&app, &options.loop);
  if (const int code = ParseCommandOptions(&app, argc, argv); code >= 0) return code;
  data.Check();
  EnsureWritableFolder(options.loop.output_dir);
  options.loop.on_epoch_end = LossCurveWriter(options.loop.output_dir, "retrieval");
  const std::vector<CadModel> library = LoadLibrary(data.library);
  const AlignData split = LoadAlignData(data, library);
  const std::vector<RetrievalLibraryItem> items =
      MakeRetrievalLibrary(library, data.cad_points, 7);
  const auto to_examples = [&](const std::vector<CompletionSample>& samples) {
    std::vector<RetrievalExample> out;
    for (const CompletionSample& s : samples) {
      const std::string key = s.catid_cad + "_" + s.id_cad;
      out.push_back({data.use_partial ? s.object : s.target, key, split.models.at(key)->category});
    }
    return out;
  };
  const std::vector<RetrievalExample> test = to_examples(split.test);
  const RetrievalTrainResult result =
      TrainRetrieval(to_examples(split.train), test, items, options);
  const RetrievalIndex index = BuildRetrievalIndex(
      result.net, items, JoinPaths(options.loop.output_dir, "retrieval_embeddings.bin"));
  if (test.empty()) {
    std::printf("retrieval: no test samples: not evaluated\n");
    return 0;
  }
  for (const auto& [name, kind] : {std::make_pair("whole library", RetrievalPool::Kind::kWholeLibrary),
                                   std::make_pair("same category", RetrievalPool::Kind::kCategory)}) {
    const RetrievalMetrics m = EvaluateRetrieval(result.net, index, test, kind);
    std::printf("%s pool, %d queries: exact top-1 %.1f%% top-5 %.1f%%, category top-1 %.1f%%\n",
                name, m.count, 100 * m.top1_exact, 100 * m.top5_exact, 100 * m.top1_category);
  }
  return 0;
}

int RunEvalPose(int argc, char** argv) {
  AlignDataOptions data;
  std::string checkpoint;
  CLI::App app("Pose errors of a trained OCAM on a dataset's test split (exit 2 when the split "
               "has no sample whose CAD model is in the library)",
               "caoa eval-pose");
  AddDataOptions(&app, &data, true);
  app.add_option("--model", checkpoint, "OCAM checkpoint")->required();
  app.add_option("--sem", data.sem_checkpoint, "SEM checkpoint (when OCAM uses SEM)");
  if (const int code = ParseCommandOptions(&app, argc, argv); code >= 0) return code;
  data.Check();
  const AlignmentNet net = AlignmentNet::Load(checkpoint);
  const std::vector<CadModel> library = LoadLibrary(data.library);
  const AlignData split = LoadAlignData(data, library);
  CAOA_CHECK_INPUT(!split.test.empty(), data.dataset_dir,
                   "dataset '" << data.dataset_name << "': no test samples whose CAD model is in "
                               << data.library << ": not evaluated");
  std::unique_ptr<EmbeddingCache> sem;
  if (net.options().use_sem) {
    CAOA_CHECK_INPUT(!data.sem_checkpoint.empty(), "--sem", "this OCAM needs SEM vectors");
    sem = std::make_unique<EmbeddingCache>(BuildSemEmbeddingCache(
        SymmetryEncoder::Load(data.sem_checkpoint), library,
        JoinPaths(Dirname(data.sem_checkpoint), "sem_embeddings.bin")));
  }
  const PoseErrorSummary summary =
      EvaluateOcam(net, MakeOcamExamples(split.test, split, data, sem.get()));
  std::printf("%s\n", summary.ToString().c_str());
  return 0;
}

std::string ExportWeights(const std::string& checkpoint, const std::string& out) {
  CAOA_CHECK_INPUT(FileExists(checkpoint), checkpoint, "checkpoint not found");
  // The output folder first: a failing write must not read as a refused checkpoint.
  CAOA_CHECK_INPUT(!DirectoryExists(out), out, "is a folder; give the weights file to write");
  EnsureWritableFolder(Dirname(out).empty() ? "." : Dirname(out));
  // Each loader refuses a checkpoint of another network kind with an InputError; only the load
  // is tried, the save of the accepted network is outside (its errors are its own).
  std::vector<std::string> refusals;
  const auto attempt = [&](const char* kind, const auto& load) -> bool {
    std::optional<decltype(load())> net;
    try {
      net.emplace(load());
    } catch (const InputError& error) {
      refusals.push_back(std::string(kind) + ": " + error.what());
      return false;
    }
    net->Save(out);
    return true;
  };
  if (attempt("ocam", [&] { return AlignmentNet::Load(checkpoint); })) return "ocam";
  if (attempt("sem", [&] { return SymmetryEncoder::Load(checkpoint); })) return "sem";
  if (attempt("retrieval", [&] { return DescriptorNet::Load(checkpoint); })) return "retrieval";
  std::string reasons;
  for (const std::string& refusal : refusals) reasons += (reasons.empty() ? "" : "; ") + refusal;
  throw InputError(checkpoint, "not an OCAM, SEM or retrieval checkpoint (" + reasons + ")");
}

int RunExportWeights(int argc, char** argv) {
  std::string checkpoint, out;
  CLI::App app("Write the weights of a SEM / OCAM / retrieval training checkpoint (without the "
               "optimizer state) for a models folder", "caoa export-weights");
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
