#include "caoa/pipeline/align_train_jobs.h"

#include <algorithm>
#include <map>
#include <memory>
#include <utility>

#include "caoa/align/embedding_cache.h"
#include "caoa/align/point_prep.h"
#include "caoa/capcm/model.h"
#include "caoa/dataset/storage.h"
#include "caoa/geometry/pose.h"
#include "caoa/io/cad_library.h"
#include "caoa/pipeline/learning_curves.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"
#include "caoa/util/logging.h"
#include "caoa/util/progress.h"
#include "caoa/util/random.h"
#include "caoa/util/string.h"

namespace caoa {

namespace {

// The library's models, labelled by options.labels when given (the report's summary then in
// `labels`); a broken file is skipped with a warning (as `caoa align` and the dataset builders
// do), so that one bad OBJ does not stop a training.
std::vector<CadModel> LoadLibrary(const AlignDataOptions& options, std::string* labels) {
  const std::string& root = options.library;
  CadLabelReport report;
  std::vector<CadLibraryEntry> entries = ListLabelledCadLibrary(root, options.labels, &report);
  if (options.labels.enabled()) {
    *labels = report.Summary();
    LOG(INFO) << *labels;
  }
  std::vector<std::string> skipped;
  std::vector<CadModel> models = LoadCadModelsSkippingBroken(entries, &skipped);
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

// The SEM vectors of every library model from the encoder at `checkpoint`, cached in
// sem_embeddings.bin next to it (read, and written, only when `write`: rank 0 of a data-parallel
// training; the other ranks compute the vectors themselves).
std::unique_ptr<EmbeddingCache> LoadSemVectors(const SymmetryEncoder& encoder,
                                               const std::string& checkpoint,
                                               const std::vector<CadModel>& library,
                                               bool write = true) {
  return std::make_unique<EmbeddingCache>(BuildSemEmbeddingCache(
      encoder, library, write ? JoinPaths(Dirname(checkpoint), "sem_embeddings.bin") : ""));
}

// The checks and the output folder every training starts with, and its PNG curve writer.
void PrepareTraining(const AlignDataOptions& data, const std::string& name,
                     TrainLoopOptions* loop) {
  data.Check();
  loop->Check();  // Before any data is read (--rank, --world-size among them).
  if (loop->distributed.is_main()) EnsureWritableFolder(loop->output_dir);
  loop->on_epoch_end = LossCurveWriter(loop->output_dir, name);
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
  labels.Check();
}

SemTrainJobResult RunSemTrainJob(SemTrainJobOptions options) {
  PrepareTraining(options.data, "sem", &options.train.loop);
  SemTrainJobResult result;
  const std::vector<CadModel> library = LoadLibrary(options.data, &result.labels);
  std::vector<CadModel> train_models, test_models;
  for (const CadModel& model : library) {
    if (!model.labelled) {
      ++result.unlabelled_models;
      continue;
    }
    (model.split == "train" ? train_models : test_models).push_back(model);
  }
  CAOA_CHECK_INPUT(!train_models.empty(), options.data.library,
                   "no labelled model in the train split (a real ShapeNet tree needs "
                   "--annotations and --scannet-meta: models no annotation names are unlabelled)");
  result.train_models = static_cast<int>(train_models.size());
  result.heldout_models = static_cast<int>(test_models.size());
  LOG(INFO) << "SEM: " << train_models.size() << " labelled train models, " << test_models.size()
            << " labelled held-out models (val / test), " << result.unlabelled_models
            << " unlabelled models left out";
  const SemTrainResult trained =
      TrainSem(MakeSemExamples(train_models, options.data.cad_points, 1),
               MakeSemExamples(test_models, options.data.cad_points, 1), options.train);
  if (!options.train.loop.distributed.is_main()) return result;  // Rank 0 writes the files.
  result.validation = trained.validation;
  result.embedding_cache = JoinPaths(options.train.loop.output_dir, "sem_embeddings.bin");
  BuildSemEmbeddingCache(trained.encoder, library, result.embedding_cache);
  return result;
}

OcamTrainJobResult RunOcamTrainJob(OcamTrainJobOptions options) {
  const AlignDataOptions& data = options.data;
  PrepareTraining(data, "ocam", &options.train.loop);
  std::string labels;
  const std::vector<CadModel> library = LoadLibrary(data, &labels);
  const AlignData split = LoadAlignData(data, library);
  std::unique_ptr<EmbeddingCache> sem;
  if (!data.sem_checkpoint.empty()) {
    const SymmetryEncoder encoder = SymmetryEncoder::Load(data.sem_checkpoint);
    sem = LoadSemVectors(encoder, data.sem_checkpoint, library,
                         options.train.loop.distributed.is_main());
    options.train.model.sem_dim = encoder.options().embedding_dim;
  }
  options.train.model.use_sem = sem != nullptr;
  const OcamTrainResult trained =
      TrainOcam(MakeOcamExamples(split.train, split, data, sem.get()),
                MakeOcamExamples(split.test, split, data, sem.get()), options.train);
  return {trained.validation, labels};
}

RetrievalTrainJobResult RunRetrievalTrainJob(RetrievalTrainJobOptions options) {
  const AlignDataOptions& data = options.data;
  PrepareTraining(data, "retrieval", &options.train.loop);
  RetrievalTrainJobResult result;
  const std::vector<CadModel> library = LoadLibrary(data, &result.labels);
  const AlignData split = LoadAlignData(data, library);
  const std::vector<RetrievalLibraryItem> items = MakeRetrievalLibrary(library, data.cad_points, 7);
  const auto to_examples = [&](const std::vector<CompletionSample>& samples) {
    std::vector<RetrievalExample> out;
    for (const CompletionSample& s : samples) {
      const std::string key = s.catid_cad + "_" + s.id_cad;
      out.push_back({data.use_partial ? s.object : s.target, key, split.models.at(key)->category});
    }
    return out;
  };
  const std::vector<RetrievalExample> test = to_examples(split.test);
  const RetrievalTrainResult trained =
      TrainRetrieval(to_examples(split.train), test, items, options.train);
  if (!options.train.loop.distributed.is_main()) return {};  // Rank 0 writes the files.
  const RetrievalIndex index = BuildRetrievalIndex(
      trained.net, items, JoinPaths(options.train.loop.output_dir, "retrieval_embeddings.bin"));
  if (test.empty()) return result;
  for (const auto& [name, kind] :
       {std::make_pair("whole library", RetrievalPool::Kind::kWholeLibrary),
        std::make_pair("same category", RetrievalPool::Kind::kCategory)}) {
    result.pools.push_back({name, EvaluateRetrieval(trained.net, index, test, kind)});
  }
  return result;
}

PoseErrorSummary RunPoseEvalJob(const PoseEvalJobOptions& options) {
  const AlignDataOptions& data = options.data;
  data.Check();
  const AlignmentNet net = AlignmentNet::Load(options.checkpoint);
  std::string labels;
  const std::vector<CadModel> library = LoadLibrary(data, &labels);
  const AlignData split = LoadAlignData(data, library);
  CAOA_CHECK_INPUT(!split.test.empty(), data.dataset_dir,
                   "dataset '" << data.dataset_name << "': no test samples whose CAD model is in "
                               << data.library << ": not evaluated");
  std::unique_ptr<EmbeddingCache> sem;
  if (net.options().use_sem) {
    CAOA_CHECK_INPUT(!data.sem_checkpoint.empty(), "--sem", "this OCAM needs SEM vectors");
    sem = LoadSemVectors(SymmetryEncoder::Load(data.sem_checkpoint), data.sem_checkpoint, library);
  }
  return EvaluateOcam(net, MakeOcamExamples(split.test, split, data, sem.get()));
}

}  // namespace caoa
