#include "caoa/pipeline/align_train_jobs.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <set>
#include <utility>

#include "caoa/align/embedding_cache.h"
#include "caoa/align/point_prep.h"
#include "caoa/capcm/model.h"
#include "caoa/dataset/storage.h"
#include "caoa/geometry/pose.h"
#include "caoa/io/cad_library.h"
#include "caoa/io/json.h"
#include "caoa/nn/checkpoint.h"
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
void ReplaceTargetsByCompletions(const CapcmModel& capcm,
                                 const std::vector<CompletionSample*>& samples) {
  constexpr size_t kBatch = 16;
  Progress progress("CAPCM completions", samples.size());
  for (size_t begin = 0; begin < samples.size(); begin += kBatch) {
    const size_t end = std::min(samples.size(), begin + kBatch);
    std::vector<CompletionInput> inputs;
    for (size_t i = begin; i < end; ++i)
      inputs.push_back({samples[i]->object, samples[i]->context});
    std::vector<Points> completed = capcm.CompleteBatch(inputs);
    for (size_t i = begin; i < end; ++i) samples[i]->target = std::move(completed[i - begin]);
    progress.Advance(end - begin);
  }
  progress.Finish();
}

// The CAPCM completions of every sample of `splits`, read from options.completion_cache where it
// holds them (written by the same CAPCM weights for the same dataset), computed otherwise; the
// cache is rewritten (atomically) when something was computed.
void CompleteSamples(const AlignDataOptions& options,
                     const std::vector<std::vector<CompletionSample>*>& splits) {
  const CapcmModel capcm = CapcmModel::Load(options.capcm_weights);
  const int dimension = 3 * capcm.options().output_points();
  const std::string tag = StrCat("capcm ", DescribeWeightsFile(options.capcm_weights).fingerprint,
                                 " dataset ", options.dataset_name);
  EmbeddingCache cache = EmbeddingCache::LoadIfMatching(options.completion_cache, dimension, tag);
  std::vector<CompletionSample*> missing;
  size_t cached = 0;
  for (std::vector<CompletionSample>* split : splits) {
    for (CompletionSample& sample : *split) {
      if (const std::vector<float>* flat = cache.Find(sample.sample_id)) {
        sample.target.resize(flat->size() / 3);
        for (size_t i = 0; i < sample.target.size(); ++i) {
          sample.target[i] = Vector3f((*flat)[3 * i], (*flat)[3 * i + 1], (*flat)[3 * i + 2]);
        }
        ++cached;
      } else {
        missing.push_back(&sample);
      }
    }
  }
  if (!options.completion_cache.empty()) {
    LOG(INFO) << cached << " CAPCM completions read from " << options.completion_cache << ", "
              << missing.size() << " to compute";
  }
  ReplaceTargetsByCompletions(capcm, missing);
  if (options.completion_cache.empty() || missing.empty()) return;
  for (const CompletionSample* sample : missing) {
    if (static_cast<int>(sample->target.size()) * 3 != dimension) continue;  // Not cacheable.
    std::vector<float> flat;
    flat.reserve(dimension);
    for (const Vector3f& p : sample->target) flat.insert(flat.end(), {p.x(), p.y(), p.z()});
    cache.Put(sample->sample_id, flat);
  }
  cache.Save(options.completion_cache);
}

// Dataset samples by split, with their models in the library (the file comment of the header
// says which split a sample has).
struct AlignData {
  std::map<std::string, const CadModel*> models;
  bool object_only = false;  // Synthetic views of single models, CAD frame.
  std::vector<CompletionSample> train, val, test;
  // val then test: what no training sees.
  std::vector<CompletionSample> HeldOut() const {
    std::vector<CompletionSample> out = val;
    out.insert(out.end(), test.begin(), test.end());
    return out;
  }
};

// Without `with_train` the train samples are not read (nor completed): an evaluation of the
// held-out ones.
AlignData LoadAlignData(const AlignDataOptions& options, const std::vector<CadModel>& library,
                        bool with_train = true) {
  AlignData data;
  for (const CadModel& model : library) data.models[model.Key()] = &model;
  const DatasetReader reader = DatasetReader::Open(options.dataset_dir, options.dataset_name);
  data.object_only = reader.shards().front().kind != DatasetKind::kS2cCompletion;
  std::vector<std::string> flat;
  size_t matched = 0;
  for (size_t i = 0; i < reader.size(); ++i) {
    const SampleEntry& entry = reader.entry(i);
    const auto model = data.models.find(entry.catid_cad + "_" + entry.id_cad);
    if (model == data.models.end()) continue;
    ++matched;
    const std::string& split = data.object_only ? model->second->split : entry.split;
    auto& bucket = split == "test" ? data.test : split == "val" ? data.val : data.train;
    if (!with_train && &bucket == &data.train) continue;
    if (options.max_samples > 0 && bucket.size() >= static_cast<size_t>(options.max_samples)) {
      continue;
    }
    CompletionSample sample = reader.Read(i);
    sample.split = split;
    // A flat pose (one scale component ~0, as 74 real annotations have) is no pose target; the
    // S2C builder skips such models, a dataset written by an older build may still hold them.
    if (IsFlatScale(sample.scan_from_cad.scale)) {
      flat.push_back(sample.sample_id + " (" + entry.catid_cad + "_" + entry.id_cad + ")");
      continue;
    }
    bucket.push_back(std::move(sample));
  }
  if (!flat.empty()) {
    LOG(WARNING) << flat.size() << " samples with a flat pose (one scale component ~0) skipped: "
                 << JoinNamesForLog(flat, flat.size());
  }
  CAOA_CHECK_INPUT(matched > flat.size(), options.dataset_dir,
                   "no sample whose CAD model is in the library");
  LOG(INFO) << (with_train ? std::to_string(data.train.size()) : "(not read)") << " train, "
            << data.val.size() << " val and " << data.test.size() << " test samples";
  if (!options.capcm_weights.empty()) {
    CompleteSamples(options, {&data.train, &data.val, &data.test});
  }
  return data;
}

// The retrieval queries of samples: the object the options name (partial points, or the
// completion: CAPCM's or the ground truth's), in the scan convention.
std::vector<RetrievalExample> MakeRetrievalExamples(const std::vector<CompletionSample>& samples,
                                                    const AlignData& data,
                                                    const AlignDataOptions& options) {
  std::vector<RetrievalExample> out;
  for (const CompletionSample& s : samples) {
    const std::string key = s.catid_cad + "_" + s.id_cad;
    const Points& object = options.use_partial ? s.object : s.target;
    out.push_back({data.object_only ? CadFrameUprightInScanConvention(object) : object, key,
                   data.models.at(key)->category});
  }
  return out;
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
  CAOA_CHECK_INPUT(completion_cache.empty() || !capcm_weights.empty(), "--completion-cache",
                   "needs --capcm");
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

void SemEvalJobOptions::Check() const {
  data.Check();
  CAOA_CHECK_INPUT(FileExists(weights), weights, "SEM weights not found");
}

SemEvalJobResult RunSemEvalJob(const SemEvalJobOptions& options) {
  options.Check();
  SemEvalJobResult result;
  const SymmetryEncoder encoder = SymmetryEncoder::Load(options.weights);
  result.architecture = SemArchitectureName(encoder.options().architecture);
  std::vector<CadModel> heldout;
  for (const CadModel& model : LoadLibrary(options.data, &result.labels)) {
    if (model.labelled && model.split != "train") heldout.push_back(model);
  }
  CAOA_CHECK_INPUT(!heldout.empty(), options.data.library,
                   "no labelled held-out (val / test) model to evaluate SEM on");
  result.metrics = EvaluateSem(encoder, MakeSemExamples(heldout, options.data.cad_points, 1));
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
  const std::vector<RetrievalExample> held_out =
      MakeRetrievalExamples(split.HeldOut(), split, data);
  const RetrievalTrainResult trained = TrainRetrieval(
      MakeRetrievalExamples(split.train, split, data), held_out, items, options.train);
  if (!options.train.loop.distributed.is_main()) return {};  // Rank 0 writes the files.
  const RetrievalIndex index = BuildRetrievalIndex(
      trained.net, items, JoinPaths(options.train.loop.output_dir, "retrieval_embeddings.bin"));
  if (held_out.empty()) return result;
  for (const auto& [name, kind] :
       {std::make_pair("whole library", RetrievalPool::Kind::kWholeLibrary),
        std::make_pair("same category", RetrievalPool::Kind::kCategory)}) {
    result.pools.push_back({name, EvaluateRetrieval(trained.net, index, held_out, kind)});
  }
  return result;
}

void RetrievalEvalJobOptions::Check() const {
  data.Check();
  CAOA_CHECK_INPUT(!data.dataset_dir.empty(), "--dataset-dir", "required");
  CAOA_CHECK_INPUT(FileExists(weights), weights, "retrieval weights not found");
  CAOA_CHECK_INPUT(split == "held-out" || split == "val" || split == "test" || split == "train",
                   "--split", "'" << split << "': expected held-out, val, test or train");
}

namespace {

// Expected top-k accuracy of a random ranking among `candidates` models.
double ChanceTopK(int k, int candidates) {
  return candidates > 0 ? std::min(1.0, static_cast<double>(k) / candidates) : 0.0;
}

Json RetrievalMetricsJson(const RetrievalMetrics& m) {
  return {{"queries", m.count},
          {"top1_exact", m.top1_exact},
          {"top5_exact", m.top5_exact},
          {"top1_category", m.top1_category},
          {"top5_category", m.top5_category}};
}

}  // namespace

RetrievalEvalJobResult RunRetrievalEvalJob(const RetrievalEvalJobOptions& options) {
  options.Check();
  const AlignDataOptions& data = options.data;
  const DescriptorNet net = DescriptorNet::Load(options.weights);
  std::string labels;
  const std::vector<CadModel> library = LoadLibrary(data, &labels);
  const AlignData split = LoadAlignData(data, library, options.split == "train");
  const std::vector<CompletionSample> samples = options.split == "held-out" ? split.HeldOut()
                                                : options.split == "val"    ? split.val
                                                : options.split == "test"   ? split.test
                                                                            : split.train;
  CAOA_CHECK_INPUT(!samples.empty(), data.dataset_dir,
                   "dataset '" << data.dataset_name << "': no " << options.split
                               << " samples whose CAD model is in " << data.library
                               << ": not evaluated");
  if (split.object_only && !data.use_partial && data.capcm_weights.empty()) {
    LOG(WARNING) << "queries are the ground-truth completions, i.e. samples of the CAD surface "
                    "itself (use --use-partial or --capcm for scan-like queries)";
  }
  std::vector<RetrievalExample> queries = MakeRetrievalExamples(samples, split, data);
  if (!options.canonical_heading) {
    for (size_t i = 0; i < queries.size(); ++i) {
      Rng rng(DeriveSeed(options.seed, "retrieval_query_heading", i));
      Points& object = queries[i].object;
      object = RotatedAboutAxis(object, ScanUpAxis(), rng.Uniform(0, 2 * M_PI), Centroid(object));
    }
  }
  const std::vector<RetrievalLibraryItem> items = MakeRetrievalLibrary(library, data.cad_points, 7);
  const RetrievalIndex index = BuildRetrievalIndex(net, items, "");

  RetrievalEvalJobResult result;
  result.labels = labels;
  result.library_models = static_cast<int>(library.size());
  std::map<std::string, int> models_of_category;
  for (const CadModel& model : library) ++models_of_category[model.category];
  std::map<std::string, std::vector<RetrievalExample>> by_category;
  std::set<std::string> query_models;
  for (const RetrievalExample& q : queries) {
    by_category[q.category].push_back(q);
    query_models.insert(q.cad_key);
    result.chance_top1 += ChanceTopK(1, models_of_category[q.category]) / queries.size();
    result.chance_top5 += ChanceTopK(5, models_of_category[q.category]) / queries.size();
  }
  result.query_models = static_cast<int>(query_models.size());
  for (const auto& [name, kind] :
       {std::make_pair("whole library", RetrievalPool::Kind::kWholeLibrary),
        std::make_pair("same category", RetrievalPool::Kind::kCategory)}) {
    result.pools.push_back({name, EvaluateRetrieval(net, index, queries, kind)});
  }
  for (const auto& [category, category_queries] : by_category) {
    RetrievalCategoryResult row;
    row.category = category;
    row.library_models = models_of_category[category];
    row.chance_top1 = ChanceTopK(1, row.library_models);
    row.chance_top5 = ChanceTopK(5, row.library_models);
    row.metrics = EvaluateRetrieval(net, index, category_queries, RetrievalPool::Kind::kCategory);
    result.categories.push_back(row);
  }
  if (!options.output_json.empty()) {
    Json json = {{"weights", options.weights},
                 {"library", data.library},
                 {"dataset", JoinPaths(data.dataset_dir, data.dataset_name)},
                 {"split", options.split},
                 {"queries_from", data.use_partial              ? "partial points"
                                  : !data.capcm_weights.empty() ? "CAPCM completions"
                                                                : "ground-truth completions"},
                 {"capcm", data.capcm_weights},
                 {"random_heading", !options.canonical_heading},
                 {"seed", options.seed},
                 {"library_models", result.library_models},
                 {"query_models", result.query_models},
                 {"same_category_chance_top1", result.chance_top1},
                 {"same_category_chance_top5", result.chance_top5}};
    for (const RetrievalPoolResult& pool : result.pools) {
      json["pools"][pool.pool] = RetrievalMetricsJson(pool.metrics);
    }
    for (const RetrievalCategoryResult& row : result.categories) {
      Json entry = RetrievalMetricsJson(row.metrics);
      entry["library_models"] = row.library_models;
      entry["chance_top1"] = row.chance_top1;
      entry["chance_top5"] = row.chance_top5;
      json["categories"][row.category] = entry;
    }
    WriteJsonFile(options.output_json, json);
  }
  return result;
}

PoseErrorSummary RunPoseEvalJob(const PoseEvalJobOptions& options) {
  const AlignDataOptions& data = options.data;
  data.Check();
  const AlignmentNet net = AlignmentNet::Load(options.checkpoint);
  std::string labels;
  const std::vector<CadModel> library = LoadLibrary(data, &labels);
  // The test split alone is read (and completed): nothing else is evaluated.
  const AlignData split = LoadAlignData(data, library, /*with_train=*/false);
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
