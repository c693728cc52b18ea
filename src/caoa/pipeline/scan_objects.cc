#include "caoa/pipeline/scan_objects.h"

#include <cmath>

#include "caoa/dataset/s2c_builder.h"
#include "caoa/io/categories.h"
#include "caoa/io/instance_masks.h"
#include "caoa/util/check.h"

namespace caoa {

std::vector<std::string> CategoryRanking::Candidates(const std::set<std::string>* allowed) const {
  constexpr size_t kMaxCategories = 3;
  std::vector<std::string> candidates;
  double best = 0.0;
  for (const auto& [synset, probability] : synsets) {
    if (allowed != nullptr && allowed->count(synset) == 0) continue;
    if (candidates.empty()) {
      if (probability < none_probability) break;  // Rather no CAD object.
      best = probability;
    } else if (candidates.size() >= kMaxCategories || probability < runner_up_ratio * best) {
      break;  // Ranked: the rest are less probable still.
    }
    candidates.push_back(synset);
  }
  return candidates;
}

std::vector<std::string> CategoryRanking::CandidatesAsObject(
    const std::set<std::string>* allowed) const {
  CategoryRanking as_object = *this;
  as_object.none_probability = 0.0;
  return as_object.Candidates(allowed);
}

double CategoryRanking::Probability(const std::string& synset) const {
  for (const auto& [ranked, probability] : synsets) {
    if (ranked == synset) return probability;
  }
  return 0.0;
}

void CategoryRanking::Check() const {
  CAOA_CHECK_INPUT(runner_up_ratio > 0.0 && std::isfinite(runner_up_ratio), "runner-up ratio",
                   "must be a finite value > 0, got " << runner_up_ratio);
  CAOA_CHECK_INPUT(none_probability >= 0.0 && none_probability <= 1.0, "category ranking",
                   "probability of no CAD object outside [0, 1]: " << none_probability);
  for (size_t k = 0; k < synsets.size(); ++k) {
    CAOA_CHECK_INPUT(synsets[k].second >= 0.0 && synsets[k].second <= 1.0, "category ranking",
                     "probability of " << synsets[k].first << " outside [0, 1]");
    CAOA_CHECK_INPUT(k == 0 || synsets[k].second <= synsets[k - 1].second, "category ranking",
                     "synsets not ranked by falling probability");
  }
}

ScanObjects ObjectsFromAggregation(const ScanInstances& instances) {
  ScanObjects result;
  for (const ScanInstance& instance : instances.instances) {
    if (instance.nostuff_index < 0) continue;  // Walls, floors, ceilings.
    std::vector<std::string> synsets = SynsetsForLabel(instance.label);
    if (synsets.empty()) {
      result.skipped.push_back({instance.object_id, instance.label, "no CAD category for label"});
      continue;
    }
    ScanObject object;
    object.instance_id = instance.object_id;
    object.label = instance.label;
    object.candidate_synsets = std::move(synsets);
    object.vertices = instance.vertices;
    result.objects.push_back(std::move(object));
  }
  return result;
}

ScanObjects ObjectsFromPredictionList(const std::string& list_path, size_t num_vertices,
                                      double min_confidence) {
  ScanObjects result;
  const std::vector<PredictedInstance> predictions =
      ReadInstancePredictions(list_path, num_vertices);
  for (size_t i = 0; i < predictions.size(); ++i) {
    const PredictedInstance& prediction = predictions[i];
    const std::string label = StrCat("nyu40:", prediction.label_id);
    if (prediction.confidence < min_confidence) {
      result.skipped.push_back({static_cast<int>(i), label, "confidence below threshold"});
      continue;
    }
    std::vector<std::string> synsets = SynsetsForNyu40(prediction.label_id);
    if (synsets.empty()) {
      result.skipped.push_back({static_cast<int>(i), label, "no CAD category for class id"});
      continue;
    }
    ScanObject object;
    object.instance_id = static_cast<int>(i);
    object.label = label;
    object.candidate_synsets = std::move(synsets);
    object.confidence = prediction.confidence;
    object.vertices = prediction.vertices;
    result.objects.push_back(std::move(object));
  }
  return result;
}

void ExtractObjectAndContext(const Points& scan_points, const std::vector<int>& vertices,
                             float context_radius_m, Points* object, Points* context) {
  CAOA_CHECK(context_radius_m >= 0.0f) << "context radius must be >= 0";
  std::vector<bool> is_object(scan_points.size(), false);
  object->clear();
  object->reserve(vertices.size());
  for (const int v : vertices) {
    CAOA_CHECK(v >= 0 && static_cast<size_t>(v) < scan_points.size())
        << "mask vertex " << v << " out of range (scan has " << scan_points.size() << ")";
    if (is_object[v]) continue;  // Duplicate index.
    is_object[v] = true;
    object->push_back(scan_points[v]);
  }
  context->clear();
  if (object->empty() || context_radius_m == 0.0f) return;
  for (const int index :
       ContextIndices(scan_points, is_object, Aabb::FromPoints(*object), context_radius_m)) {
    context->push_back(scan_points[index]);
  }
}

}  // namespace caoa
