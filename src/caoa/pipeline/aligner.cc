#include "caoa/pipeline/aligner.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <set>

#include "caoa/align/embedding_cache.h"
#include "caoa/align/ocam.h"
#include "caoa/align/retrieval.h"
#include "caoa/align/sem.h"
#include "caoa/baseline/classical.h"
#include "caoa/capcm/model.h"
#include "caoa/nn/runtime.h"
#include "caoa/pipeline/cad_pool_index.h"
#include "caoa/pipeline/model_assignment.h"
#include "caoa/pipeline/object_size.h"
#include "caoa/util/check.h"
#include "caoa/util/enum_names.h"
#include "caoa/util/file.h"
#include "caoa/util/logging.h"
#include "caoa/util/parallel.h"
#include "caoa/util/progress.h"
#include "caoa/util/timer.h"

namespace caoa {

namespace {

constexpr EnumName<AlignMethod> kAlignMethodNames[] = {
    {AlignMethod::kCaoa, "caoa"},
    {AlignMethod::kFpfh, "fpfh"},
    {AlignMethod::kShot, "shot"},
};

}  // namespace

AlignMethod ParseAlignMethod(const std::string& name) {
  return ParseEnum(kAlignMethodNames, name, "--method", "method");
}

const char* AlignMethodName(AlignMethod method) {
  return EnumNameOr(kAlignMethodNames, method, "caoa");
}

void ModelFiles::Check() const {
  for (const std::string* path : {&capcm, &retrieval, &sem, &ocam}) {
    CAOA_CHECK_INPUT(path->empty() || FileExists(*path), *path,
                     "weights file not found (see models/README.md for how to train it)");
  }
  CAOA_CHECK_INPUT(!retrieval.empty(), "models", "no retrieval weights given");
}

void AlignerOptions::Check() const {
  CAOA_CHECK_INPUT(context_radius_m >= 0.0f && std::isfinite(context_radius_m), "--context-radius",
                   "must be a finite value >= 0");
  CAOA_CHECK_INPUT(min_object_points >= 3, "--min-points", "must be >= 3");
  CAOA_CHECK_INPUT(cad_points >= 64, "--cad-points", "must be >= 64");
  CAOA_CHECK_INPUT(num_threads >= 0, "--threads", "must be >= 0");
  CAOA_CHECK_INPUT(fit_candidates >= 1, "--fit-candidates", "must be >= 1, got " << fit_candidates);
  refinement.Check();
}

ModelFiles AlignerOptions::FilesIn(const std::string& models_dir) const {
  ModelFiles files;
  const bool classical = method != AlignMethod::kCaoa;
  if (use_completion && !classical) {
    files.capcm = JoinPaths(models_dir, use_context ? "capcm.pt" : "capcm_no_context.pt");
  }
  files.retrieval = JoinPaths(models_dir, "retrieval.pt");
  if (!classical) {
    if (use_sem) files.sem = JoinPaths(models_dir, "sem.pt");
    files.ocam =
        JoinPaths(models_dir, std::string("ocam") + (use_completion ? "" : "_no_completion") +
                                  (use_sem ? "" : "_no_sem") + ".pt");
  }
  return files;
}

namespace {

// Library embeddings of one network, kept across scans and optionally on disk: the library's
// index (cad_pool_index.h, read only) first, then the run's own cache (cache_dir).
class LibraryEmbeddings {
 public:
  LibraryEmbeddings(int dimension, std::string tag, std::string path, const std::string& index_path)
      : cache_(dimension, tag), index_(dimension, tag), path_(std::move(path)) {
    // A corrupt cache is only a lost speed-up: warn and start empty.
    try {
      cache_ = EmbeddingCache::LoadIfMatching(path_, dimension, tag);
    } catch (const Error& error) {
      LOG(WARNING) << "ignoring the embedding cache: " << error.what();
    }
    if (index_path.empty() || !FileExists(index_path)) return;
    try {
      index_ = EmbeddingCache::LoadIfMatching(index_path, dimension, tag);
      if (index_.size() == 0) {
        LOG(WARNING) << index_path << " was built with other weights; the models this run needs "
                     << "are embedded again (rebuild the index with `caoa library index`)";
      }
    } catch (const Error& error) {
      LOG(WARNING) << "ignoring the library index's embeddings: " << error.what();
    }
  }
  bool Contains(const std::string& key) const {
    return index_.Contains(key) || cache_.Contains(key);
  }
  const std::vector<float>* Find(const std::string& key) const {
    const std::vector<float>* found = index_.Find(key);
    return found != nullptr ? found : cache_.Find(key);
  }
  void Put(const std::string& key, const std::vector<float>& embedding) {
    cache_.Put(key, embedding);
    changed_ = true;
  }
  // Every embedding, the index's and the run's (WriteLibraryIndex).
  EmbeddingCache Merged() const {
    EmbeddingCache merged = index_;
    for (const auto& [key, embedding] : cache_.entries()) merged.Put(key, embedding);
    return merged;
  }
  void Save() {
    if (path_.empty() || !changed_) return;
    CreateDirectories(Dirname(path_));
    cache_.Save(path_);
    changed_ = false;
  }

 private:
  EmbeddingCache cache_, index_;
  std::string path_;
  bool changed_ = false;
};

// What one object carries through the stages.
struct ObjectWork {
  const ScanObject* object = nullptr;
  Points points, context;
  std::vector<std::string> pool;  // Candidate model keys.
  // Its first (most probable) candidate synset: the category whose model slots it is counted
  // against when fallbacks are admitted.
  std::string leading_synset;
  bool fallback = false;  // ScanObject::fallback, admitted for an unclaimed slot.
  Points completed;
  bool failed = false;
};

// A model of an object's pool with its descriptor similarity.
struct RankedModel {
  std::string key;
  double similarity = 0.0;
};

// Appended to the caches' tags: entries are keyed "<model key>@<mesh SHA-256>" (CacheKey).
constexpr const char* kCacheKeyScheme = ";keys=model@mesh-sha256";

constexpr const char* kClaimedByOthers =
    "classified as no CAD object; the scan's models of its categories went to other objects";

// One (object, model) pair that gets a pose.
struct PoseCandidate {
  size_t object = 0;  // Index into the scan's ObjectWork.
  std::string key;
  const Points* cad = nullptr;  // CAD surface samples (CadPool-owned).
  const std::vector<float>* sem_vector = nullptr;
  double similarity = 0.0;
  Pose9 pose, network_pose;
  double refinement_score = 0.0;
  double fitness = 0.0;  // Classical methods only.
};

}  // namespace

struct SceneAligner::Impl {
  AlignerOptions options;
  CadPool library;
  std::optional<CapcmModel> capcm;
  std::optional<DescriptorNet> retrieval;
  std::optional<SymmetryEncoder> sem;
  std::optional<AlignmentNet> ocam;
  std::unique_ptr<LibraryEmbeddings> retrieval_embeddings, sem_embeddings;

  Impl(const std::string& library_root, const std::string& models_dir,
       const AlignerOptions& align_options)
      : options(align_options), library(library_root) {
    options.Check();
    ConfigureTorchThreads(options.num_threads);
    const ModelFiles files = options.FilesIn(models_dir);
    files.Check();
    if (!files.capcm.empty()) capcm.emplace(CapcmModel::Load(files.capcm));
    retrieval.emplace(DescriptorNet::Load(files.retrieval));
    if (!files.sem.empty()) sem.emplace(SymmetryEncoder::Load(files.sem));
    if (!files.ocam.empty()) {
      ocam.emplace(AlignmentNet::Load(files.ocam));
      CAOA_CHECK_INPUT(ocam->options().use_sem == options.use_sem, files.ocam,
                       (options.use_sem ? "this OCAM was trained without SEM"
                                        : "this OCAM was trained with SEM"));
      if (sem) {
        CAOA_CHECK_INPUT(ocam->options().sem_dim == sem->options().embedding_dim, files.ocam,
                         "SEM vector size differs from the SEM weights'");
      }
    }
    if (capcm && !options.use_context && capcm->options().context_points > 0) {
      LOG(WARNING) << files.capcm << " was trained with context; --no-context feeds it none";
    }
    const auto cache_path = [&](const char* name) {
      return options.cache_dir.empty() ? std::string() : JoinPaths(options.cache_dir, name);
    };
    // The tags name the weights and the key scheme (CacheKey), so that caches of other weights
    // or of the old scheme (model key alone) start afresh.
    const std::string index_dir = CadPoolIndexDir(library.root());
    retrieval_embeddings = std::make_unique<LibraryEmbeddings>(
        retrieval->options().embedding_dim, RetrievalTag(), cache_path("retrieval_embeddings.bin"),
        JoinPaths(index_dir, "retrieval_embeddings.bin"));
    if (sem) {
      sem_embeddings = std::make_unique<LibraryEmbeddings>(
          sem->options().embedding_dim, SemTag(), cache_path("sem_embeddings.bin"),
          JoinPaths(index_dir, "sem_embeddings.bin"));
    }
  }

  std::string RetrievalTag() const {
    return "retrieval:" + retrieval->Fingerprint() + kCacheKeyScheme;
  }
  std::string SemTag() const { return sem ? "sem:" + sem->Fingerprint() + kCacheKeyScheme : ""; }

  // Every model of the library: mesh hash, surface points, retrieval descriptor and SEM vector,
  // written to `index_dir` (cad_pool_index.h; index.json is the caller's).
  CadPoolIndexInfo WriteLibraryIndex(const std::string& index_dir, int* unreadable) {
    const std::vector<std::string> keys = library.KeysOfSynsets({"*"});
    std::vector<int> counts = {options.cad_points};
    if (sem && sem->options().num_points != options.cad_points) {
      counts.push_back(sem->options().num_points);
    }
    std::map<std::string, IndexedMeshFile> mesh_files;
    std::map<int, std::map<std::string, Points>> points;
    std::vector<std::string> usable;
    int left_out = 0;
    Progress progress("pool index: hash, sample", keys.size());
    for (const std::string& key : keys) {
      const std::string& hash = library.MeshHash(key);
      bool ok = !hash.empty();
      for (const int count : counts) {
        ok = ok && library.SurfacePoints(key, count) != nullptr;
      }
      if (ok) {
        IndexedMeshFile file = StatMeshFile(library.Entry(key).obj_path);
        file.sha256 = hash;
        mesh_files[key] = file;
        for (const int count : counts) points[count][key] = *library.SurfacePoints(key, count);
        usable.push_back(key);
      } else {
        ++left_out;
      }
      library.ReleaseModel(key);  // Keep only the samples: the pool's meshes do not all fit.
      progress.Advance();
    }
    progress.Finish();
    EmbedPool(&usable);
    if (sem) {
      Progress sem_progress("pool index: SEM vectors", usable.size());
      for (const std::string& key : usable) {
        SemVector(key);
        sem_progress.Advance();
      }
      sem_progress.Finish();
    }
    CreateDirectories(index_dir);
    WriteIndexedMeshFiles(index_dir, mesh_files);
    for (const auto& [count, model_points] : points) {
      IndexedPoints::Write(JoinPaths(index_dir, StrCat("points_", count, ".bin")), count,
                           model_points);
    }
    retrieval_embeddings->Merged().Save(JoinPaths(index_dir, "retrieval_embeddings.bin"));
    if (sem) sem_embeddings->Merged().Save(JoinPaths(index_dir, "sem_embeddings.bin"));
    CadPoolIndexInfo info;
    info.models = static_cast<int>(usable.size());
    info.point_counts = counts;
    info.retrieval_tag = RetrievalTag();
    info.sem_tag = SemTag();
    if (unreadable != nullptr) *unreadable = left_out;
    return info;
  }

  // The key of a model's embeddings in the caches: its model key and the SHA-256 of its mesh file
  // (a library whose ids name other meshes gets new embeddings); "" when the file is unreadable.
  std::string CacheKey(const std::string& key) {
    const std::string& hash = library.MeshHash(key);
    return hash.empty() ? std::string() : key + "@" + hash;
  }

  // Descriptors of the pool's models that are not cached yet; models that cannot be read are
  // dropped from the pool. Many missing models (no or a stale library index) show progress.
  void EmbedPool(std::vector<std::string>* pool) {
    std::vector<std::string> missing, usable;
    for (const std::string& key : *pool) {
      const std::string cache_key = CacheKey(key);
      if (cache_key.empty()) continue;
      if (retrieval_embeddings->Contains(cache_key)) {
        usable.push_back(key);
      } else if (library.SurfacePoints(key, options.cad_points) != nullptr) {
        missing.push_back(key);
        usable.push_back(key);
      }
    }
    constexpr size_t kBatch = 64;
    std::unique_ptr<Progress> progress;
    if (missing.size() > kBatch) {
      LOG(WARNING) << missing.size() << " models of " << library.root()
                   << " have no retrieval descriptor in its index"
                   << (library.index_info() == nullptr ? " (it has none)" : " (stale entries)")
                   << ": embedding them now; `caoa library index --library " << library.root()
                   << "` stores them once";
      progress = std::make_unique<Progress>("embedding library models", missing.size());
    }
    for (size_t start = 0; start < missing.size(); start += kBatch) {
      const size_t end = std::min(missing.size(), start + kBatch);
      std::vector<Points> sets;
      for (size_t i = start; i < end; ++i) {
        sets.push_back(*library.SurfacePoints(missing[i], options.cad_points));
      }
      const auto embeddings = retrieval->EmbedBatch(sets);
      for (size_t i = start; i < end; ++i) {
        retrieval_embeddings->Put(CacheKey(missing[i]), embeddings[i - start]);
      }
      if (progress) progress->Advance(end - start);
    }
    *pool = std::move(usable);
  }

  const std::vector<float>& SemVector(const std::string& key) {
    const std::string cache_key = CacheKey(key);
    CAOA_CHECK(!cache_key.empty()) << "CAD model " << key << " unreadable";
    if (!sem_embeddings->Contains(cache_key)) {
      const Points* points = library.SurfacePoints(key, sem->options().num_points);
      CAOA_CHECK(points != nullptr) << "CAD model " << key << " unreadable";
      sem_embeddings->Put(cache_key, sem->Embed(*points));
    }
    return *sem_embeddings->Find(cache_key);
  }

  // The synsets an object may take: its candidate synsets or, for an object with a category
  // ranking and a scan with candidate models, the most probable categories among those models'
  // (`present`); empty when none of its ranked categories is present.
  static std::vector<std::string> SynsetsFor(const ScanObject& object,
                                             const std::set<std::string>& present) {
    if (object.ranking.synsets.empty() || present.empty()) return object.candidate_synsets;
    return object.ranking.Candidates(&present);
  }

  // The models of `synsets`, restricted to the scan's candidate models when there are any.
  std::vector<std::string> PoolOf(const std::vector<std::string>& synsets,
                                  const std::vector<std::string>& candidate_models) {
    std::vector<std::string> pool = library.KeysOfSynsets(synsets);
    if (!candidate_models.empty()) {
      std::vector<std::string> restricted;
      for (const std::string& key : pool) {
        if (std::binary_search(candidate_models.begin(), candidate_models.end(), key)) {
          restricted.push_back(key);
        }
      }
      pool = std::move(restricted);
    }
    return pool;
  }

  // AssignModels in two rounds: the objects with all of `counts`, then the fallbacks with the slots
  // left (a fallback that gets none is given ""), so a fallback never takes a model from another.
  static std::vector<std::string> AssignInRounds(const std::vector<ModelCandidates>& candidates,
                                                 const std::vector<ObjectWork>& work,
                                                 const std::vector<std::string>& counts) {
    std::vector<ModelCandidates> first = candidates, second(candidates.size());
    bool any_fallback = false;
    for (size_t i = 0; i < work.size(); ++i) {
      if (!work[i].fallback) continue;
      std::swap(first[i], second[i]);
      any_fallback = true;
    }
    std::vector<std::string> chosen = AssignModels(first, counts);
    if (!any_fallback) return chosen;
    std::map<std::string, int> left;
    for (const std::string& key : counts) ++left[key];
    for (size_t i = 0; i < work.size(); ++i) {
      const auto it = left.find(chosen[i]);
      if (!work[i].fallback && it != left.end() && it->second > 0) --it->second;
    }
    std::vector<std::string> remaining;
    for (const auto& [key, count] : left) remaining.insert(remaining.end(), count, key);
    for (ModelCandidates& object : second) {  // Only models with a slot left.
      ModelCandidates kept;
      for (size_t k = 0; k < object.keys.size(); ++k) {
        const auto it = left.find(object.keys[k]);
        if (it == left.end() || it->second == 0) continue;
        kept.keys.push_back(object.keys[k]);
        kept.costs.push_back(object.costs[k]);
      }
      object = std::move(kept);
    }
    std::vector<bool> got_slot;
    const std::vector<std::string> fallback_models = AssignModels(second, remaining, &got_slot);
    for (size_t i = 0; i < work.size(); ++i) {
      if (work[i].fallback) chosen[i] = got_slot[i] ? fallback_models[i] : "";
    }
    return chosen;
  }

  // Appends the fallback objects (ScanObject::fallback, and ranked objects whose categories that
  // the scan has are less probable than no CAD object) to `work`, after the others: only with
  // counted candidate models, and only for the categories that have more model slots than objects
  // leading with them (the slots the others leave unclaimed), the most probable fallbacks first.
  template <typename Extract, typename Skip>
  void AddFallbacks(const std::vector<const ScanObject*>& fallbacks,
                    const std::vector<std::string>& candidate_models, const Extract& extract,
                    const Skip& skip, std::vector<ObjectWork>* work) {
    const bool counted = options.respect_candidate_counts && !candidate_models.empty();
    if (fallbacks.empty()) return;
    std::map<std::string, int> unclaimed;  // Category -> slots no object leads with.
    if (options.fill_unclaimed_models && counted) {
      for (const std::string& key : candidate_models) {
        if (library.Contains(key)) ++unclaimed[library.Entry(key).synset];
      }
      for (const ObjectWork& item : *work) {
        if (!item.leading_synset.empty()) --unclaimed[item.leading_synset];
      }
    }
    const auto open_categories = [&unclaimed] {
      std::set<std::string> open;
      for (const auto& [synset, slots] : unclaimed) {
        if (slots > 0) open.insert(synset);
      }
      return open;
    };
    // Most probable first (of an open category), ties in mask order.
    std::vector<std::pair<double, const ScanObject*>> ranked;
    const std::set<std::string> open_at_start = open_categories();
    for (const ScanObject* object : fallbacks) {
      const std::vector<std::string> synsets = object->ranking.CandidatesAsObject(&open_at_start);
      ranked.emplace_back(synsets.empty() ? 0.0 : object->ranking.Probability(synsets.front()),
                          object);
    }
    std::stable_sort(ranked.begin(), ranked.end(),
                     [](const auto& a, const auto& b) { return a.first > b.first; });
    for (const auto& [probability, object] : ranked) {
      const std::set<std::string> open = open_categories();
      const std::vector<std::string> synsets =
          open.empty() ? std::vector<std::string>() : object->ranking.CandidatesAsObject(&open);
      if (synsets.empty()) {
        skip(*object, "classified as no CAD object");
        continue;
      }
      ObjectWork item;
      if (!extract(*object, &item)) continue;
      item.pool = PoolOf(synsets, candidate_models);
      if (item.pool.empty()) {
        skip(*object, "classified as no CAD object");
        continue;
      }
      item.fallback = true;
      --unclaimed[synsets.front()];
      work->push_back(std::move(item));
    }
  }

  // Removes the candidates whose pose gives their model an implausible size for its category
  // (object_size.h); an object left with none is skipped with the reason of its first one.
  template <typename Skip>
  void DropImplausibleSizes(std::vector<PoseCandidate>* candidates, std::vector<ObjectWork>* work,
                            const Skip& skip) {
    std::vector<PoseCandidate> plausible;
    std::map<size_t, std::string> reasons;  // Object -> the reason of its first rejected pose.
    for (PoseCandidate& candidate : *candidates) {
      const CadModel* model = library.Model(candidate.key);
      const std::string reason =
          model == nullptr
              ? std::string()
              : ImplausibleSizeReason(model->synset, model->bbox_half_extent, candidate.pose.scale);
      if (reason.empty()) {
        plausible.push_back(std::move(candidate));
      } else {
        reasons.emplace(candidate.object, reason + " with model " + candidate.key);
      }
    }
    *candidates = std::move(plausible);
    for (const auto& [object, reason] : reasons) {
      const bool kept = std::any_of(
          candidates->begin(), candidates->end(),
          [object = object](const PoseCandidate& candidate) { return candidate.object == object; });
      if (kept || (*work)[object].failed) continue;
      skip(*(*work)[object].object, reason);
      (*work)[object].failed = true;
    }
  }

  SceneAlignment Align(const std::string& scan_id, const Points& scan_points,
                       const ScanObjects& objects, std::vector<std::string> candidate_models);
};

SceneAlignment SceneAligner::Impl::Align(const std::string& scan_id, const Points& scan_points,
                                         const ScanObjects& objects,
                                         std::vector<std::string> candidate_models) {
  const Timer total;
  SceneAlignment result;
  result.scan_id = scan_id;
  result.skipped = objects.skipped;
  for (const Vector3f& p : scan_points) {
    CAOA_CHECK_INPUT(p.allFinite(), scan_id, "scan has a non-finite vertex");
  }
  std::sort(candidate_models.begin(), candidate_models.end());
  const auto skip = [&](const ScanObject& object, const std::string& reason) {
    result.skipped.push_back({object.instance_id, object.label, reason});
  };

  // Stage 1: object and context points, candidate models.
  Timer stage;
  std::set<std::string> present;  // Categories of the scan's candidate models.
  for (const std::string& key : candidate_models) {
    if (library.Contains(key)) present.insert(library.Entry(key).synset);
  }
  std::vector<ObjectWork> work;
  // Extracts the object's points; false (and the object skipped) when they are unusable.
  const auto extract = [&](const ScanObject& object, ObjectWork* item) {
    item->object = &object;
    try {
      ExtractObjectAndContext(scan_points, object.vertices,
                              options.use_context ? options.context_radius_m : 0.0f, &item->points,
                              &item->context);
    } catch (const Error& error) {
      skip(object, error.what());
      return false;
    }
    if (static_cast<int>(item->points.size()) < options.min_object_points) {
      skip(object,
           StrCat("too few points (", item->points.size(), " < ", options.min_object_points, ")"));
      return false;
    }
    const Aabb box = Aabb::FromPoints(item->points);
    if (!(box.Extent().maxCoeff() > 1e-4f)) {
      skip(object, "degenerate mask (all points at one place)");
      return false;
    }
    return true;
  };
  std::vector<const ScanObject*> fallbacks;
  for (const ScanObject& object : objects.objects) {
    if (object.fallback) {
      fallbacks.push_back(&object);
      continue;
    }
    const std::vector<std::string> synsets = SynsetsFor(object, present);
    if (synsets.empty() && !object.ranking.synsets.empty()) {
      fallbacks.push_back(&object);  // Its categories that the scan has are less likely than none.
      continue;
    }
    ObjectWork item;
    if (!extract(object, &item)) continue;
    item.pool = PoolOf(synsets, candidate_models);
    if (item.pool.empty()) {
      skip(object, "no CAD model of its category in the library" +
                       std::string(candidate_models.empty() ? "" : " and the scan's candidates"));
      continue;
    }
    item.leading_synset = synsets.front();
    work.push_back(std::move(item));
  }
  AddFallbacks(fallbacks, candidate_models, extract, skip, &work);
  result.seconds.extraction = stage.ElapsedSeconds();

  // Stage 2: completion, one batch.
  stage.Restart();
  if (capcm && !work.empty()) {
    std::vector<CompletionInput> inputs;
    for (const ObjectWork& item : work) inputs.push_back({item.points, item.context});
    std::vector<Points> completed = capcm->CompleteBatch(inputs);
    for (size_t i = 0; i < work.size(); ++i) work[i].completed = std::move(completed[i]);
  }
  result.seconds.completion = stage.ElapsedSeconds();

  // Stage 3: retrieval: the descriptor similarity of each object to every model of its pool.
  stage.Restart();
  const auto observed = [&](const ObjectWork& item) -> const Points& {
    return capcm ? item.completed : item.points;
  };
  std::vector<std::vector<RankedModel>> ranked(work.size());
  if (!work.empty()) {
    std::vector<Points> queries;
    for (const ObjectWork& item : work) queries.push_back(observed(item));
    const std::vector<std::vector<float>> descriptors = retrieval->EmbedBatch(queries);
    for (size_t i = 0; i < work.size(); ++i) {
      ObjectWork& item = work[i];
      EmbedPool(&item.pool);
      for (const std::string& key : item.pool) {
        const std::vector<float>& model = *retrieval_embeddings->Find(CacheKey(key));
        double dot = 0.0;
        for (size_t d = 0; d < model.size(); ++d) dot += model[d] * descriptors[i][d];
        ranked[i].push_back({key, dot});
      }
      // Most similar first; equal similarities by key, so the order never depends on the pool's.
      std::sort(ranked[i].begin(), ranked[i].end(), [](const RankedModel& a, const RankedModel& b) {
        return a.similarity != b.similarity ? a.similarity > b.similarity : a.key < b.key;
      });
      if (ranked[i].empty()) {
        skip(*item.object, "no readable CAD model of its category in the library");
        item.failed = true;
      }
    }
  }
  // The models to pose for each object: its `fit_candidates` most similar ones when the fit
  // decides (CAOA with refinement), otherwise the one chosen by similarity alone, jointly over
  // the scan's objects when the candidates carry counts.
  const bool counted = options.respect_candidate_counts && !candidate_models.empty();
  const bool fit_decides =
      options.method == AlignMethod::kCaoa && options.refine_pose && options.fit_candidates > 1;
  std::vector<std::vector<std::string>> to_pose(work.size());
  if (fit_decides) {
    for (size_t i = 0; i < work.size(); ++i) {
      for (size_t k = 0; k < ranked[i].size() && k < static_cast<size_t>(options.fit_candidates);
           ++k) {
        to_pose[i].push_back(ranked[i][k].key);
      }
      // An object with several candidate categories (a hesitant segmenter) also gets the most
      // similar model of each category that the top candidates miss, so the fit can choose it.
      std::set<std::string> categories;
      for (const std::string& key : to_pose[i]) categories.insert(library.Entry(key).synset);
      for (const RankedModel& model : ranked[i]) {
        if (categories.insert(library.Entry(model.key).synset).second) {
          to_pose[i].push_back(model.key);
        }
      }
    }
  } else {
    std::vector<ModelCandidates> by_similarity(work.size());
    for (size_t i = 0; i < work.size(); ++i) {
      for (const RankedModel& model : ranked[i]) {
        by_similarity[i].keys.push_back(model.key);
        by_similarity[i].costs.push_back(-model.similarity);
      }
    }
    const std::vector<std::string> chosen = AssignInRounds(
        by_similarity, work, counted ? candidate_models : std::vector<std::string>());
    for (size_t i = 0; i < work.size(); ++i) {
      if (!chosen[i].empty()) {
        to_pose[i] = {chosen[i]};
      } else if (work[i].fallback && !work[i].failed) {
        skip(*work[i].object, kClaimedByOthers);
        work[i].failed = true;
      }
    }
  }
  std::vector<PoseCandidate> candidates;
  for (size_t i = 0; i < work.size(); ++i) {
    if (work[i].failed) continue;
    for (const std::string& key : to_pose[i]) {
      PoseCandidate candidate;
      candidate.object = i;
      candidate.key = key;
      candidate.cad = library.SurfacePoints(key, options.cad_points);
      // A model whose descriptor came from the on-disk cache may have become unreadable since.
      if (candidate.cad == nullptr) continue;
      for (const RankedModel& model : ranked[i]) {
        if (model.key == key) candidate.similarity = model.similarity;
      }
      candidates.push_back(candidate);
    }
    if (candidates.empty() || candidates.back().object != i) {
      skip(*work[i].object, "no readable CAD model of its category in the library");
      work[i].failed = true;
    }
  }
  result.seconds.retrieval = stage.ElapsedSeconds();

  // Stage 4: symmetry vectors of the candidate models (cached per model).
  stage.Restart();
  if (sem) {
    for (PoseCandidate& candidate : candidates) candidate.sem_vector = &SemVector(candidate.key);
  }
  result.seconds.symmetry = stage.ElapsedSeconds();

  // Stage 5: poses of every candidate.
  stage.Restart();
  if (options.method == AlignMethod::kCaoa) {
    std::vector<OcamInput> inputs;
    for (const PoseCandidate& candidate : candidates) {
      inputs.push_back({&observed(work[candidate.object]), candidate.cad, candidate.sem_vector});
    }
    if (!inputs.empty()) {
      const std::vector<Pose9> predicted = ocam->PredictBatch(inputs);
      for (size_t j = 0; j < candidates.size(); ++j) candidates[j].pose = predicted[j];
    }
  } else {
    ClassicalAlignOptions classical;
    classical.descriptor = options.method == AlignMethod::kFpfh ? ClassicalDescriptor::kFpfh
                                                                : ClassicalDescriptor::kShot;
    classical.seed = options.seed;
    for (PoseCandidate& candidate : candidates) {
      ObjectWork& item = work[candidate.object];
      try {
        const ClassicalAlignResult registered =
            AlignClassical(item.points, *candidate.cad, classical);
        candidate.pose = registered.scan_from_cad;
        candidate.fitness = registered.fitness;
      } catch (const Error& error) {
        skip(*item.object, std::string("registration failed: ") + error.what());
        item.failed = true;
      }
    }
  }
  for (PoseCandidate& candidate : candidates) candidate.network_pose = candidate.pose;
  result.seconds.alignment = stage.ElapsedSeconds();

  // Stage 6: gravity-aware refinement of the network poses, objects in parallel (each call is
  // independent and deterministic, so the result does not depend on the threads). Every model
  // gets the full heading search: starting an object's other models from the heading found for
  // its first one and trying only quarter turns halves this stage but cost 0.6 points (GT masks)
  // on the val world.
  stage.Restart();
  if (options.method == AlignMethod::kCaoa && options.refine_pose) {
    // Where fronts face (front_prior_tolerance): the centroid of the scan's objects.
    Eigen::Vector3d objects_centroid = Eigen::Vector3d::Zero();
    int num_objects = 0;
    for (const ObjectWork& item : work) {
      if (item.failed || item.points.empty()) continue;
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      for (const Vector3f& p : item.points) sum += p.cast<double>();
      objects_centroid += sum / static_cast<double>(item.points.size());
      ++num_objects;
    }
    if (num_objects > 0) objects_centroid /= num_objects;
    const Eigen::Vector3d* facing = num_objects > 1 ? &objects_centroid : nullptr;
    ParallelFor(
        static_cast<int>(candidates.size()), ResolveThreadCount(options.num_threads), [&](int j) {
          PoseCandidate& candidate = candidates[j];
          const ObjectWork& item = work[candidate.object];
          const RefinedPose refined = RefinePoseUpright(item.points, item.completed, *candidate.cad,
                                                        candidate.pose, options.refinement, facing);
          candidate.pose = refined.pose;
          candidate.refinement_score = refined.score;
        });
  }
  if (options.reject_implausible_sizes) {
    DropImplausibleSizes(&candidates, &work, skip);
  }
  // With several candidates per object, the fit decides (jointly under the counts).
  std::vector<const PoseCandidate*> chosen(work.size(), nullptr);
  if (fit_decides) {
    std::vector<ModelCandidates> by_fit(work.size());
    for (const PoseCandidate& candidate : candidates) {
      by_fit[candidate.object].keys.push_back(candidate.key);
      by_fit[candidate.object].costs.push_back(candidate.refinement_score);
    }
    const std::vector<std::string> keys =
        AssignInRounds(by_fit, work, counted ? candidate_models : std::vector<std::string>());
    for (const PoseCandidate& candidate : candidates) {
      if (candidate.key == keys[candidate.object]) chosen[candidate.object] = &candidate;
    }
    for (size_t i = 0; i < work.size(); ++i) {
      if (work[i].fallback && !work[i].failed && keys[i].empty()) {
        skip(*work[i].object, kClaimedByOthers);
        work[i].failed = true;
      }
    }
  } else {
    for (const PoseCandidate& candidate : candidates) chosen[candidate.object] = &candidate;
  }
  result.seconds.refinement = stage.ElapsedSeconds();

  for (size_t i = 0; i < work.size(); ++i) {
    const ObjectWork& item = work[i];
    if (item.failed || chosen[i] == nullptr) continue;
    const PoseCandidate& candidate = *chosen[i];
    const CadModel& model = *library.Model(candidate.key);
    ObjectAlignment aligned;
    aligned.instance_id = item.object->instance_id;
    aligned.label = item.object->label;
    aligned.catid_cad = model.synset;
    aligned.id_cad = model.model_id;
    aligned.symmetry = model.symmetry;
    aligned.retrieval_similarity = candidate.similarity;
    aligned.confidence = item.object->confidence;
    aligned.scan_from_cad = candidate.pose;
    aligned.cad_center = model.bbox_center.cast<double>();
    aligned.benchmark_pose =
        BenchmarkPoseFromScanFromCad(candidate.pose.Matrix(), aligned.cad_center);
    aligned.num_object_points = static_cast<int>(item.points.size());
    aligned.num_context_points = static_cast<int>(item.context.size());
    aligned.completed = item.completed;
    aligned.registration_fitness = candidate.fitness;
    aligned.network_pose = candidate.network_pose;
    aligned.refinement_score = candidate.refinement_score;
    aligned.models_tried = static_cast<int>(to_pose[i].size());
    aligned.fallback = item.fallback;
    result.objects.push_back(std::move(aligned));
  }
  result.seconds.total = total.ElapsedSeconds();
  return result;
}

SceneAligner::SceneAligner(const std::string& library_root, const std::string& models_dir,
                           const AlignerOptions& options)
    : impl_(std::make_unique<Impl>(library_root, models_dir, options)) {}

SceneAligner::~SceneAligner() = default;

SceneAlignment SceneAligner::Align(const std::string& scan_id, const Points& scan_points,
                                   const ScanObjects& objects,
                                   const std::vector<std::string>& candidate_models) {
  return impl_->Align(scan_id, scan_points, objects, candidate_models);
}

const AlignerOptions& SceneAligner::options() const { return impl_->options; }
CadPool& SceneAligner::library() { return impl_->library; }

CadPoolIndexInfo SceneAligner::WriteLibraryIndex(const std::string& index_dir, int* unreadable) {
  return impl_->WriteLibraryIndex(index_dir, unreadable);
}

void SceneAligner::SaveCaches() {
  impl_->retrieval_embeddings->Save();
  if (impl_->sem_embeddings) impl_->sem_embeddings->Save();
}

}  // namespace caoa
