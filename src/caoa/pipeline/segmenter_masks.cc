#include "caoa/pipeline/segmenter_masks.h"

#include <algorithm>
#include <memory>

#include "caoa/pipeline/align_job.h"
#include "caoa/segment/segment.h"
#include "caoa/segnet/learned_train.h"
#include "caoa/util/check.h"
#include "caoa/util/sha256.h"

namespace caoa {

std::string SegmenterSettings(const std::string& path, double runner_up_ratio) {
  return StrCat("segmenter sha256 ", Sha256OfFile(path), ", runner-up ratio ", runner_up_ratio);
}

std::function<ScanObjects(const ScanNetScene&)> LoadSegmenterMasks(const std::string& path,
                                                                   double runner_up_ratio) {
  CategoryRanking rule;
  rule.runner_up_ratio = runner_up_ratio;
  rule.Check();
  // The learned segmenter (a network file) or the rule one (its JSON), by the file's content.
  const SegmentFunction segmenter = LoadSegmentFunction(path);
  return [segmenter, rule](const ScanNetScene& scene) {
    const std::vector<SegmentedInstance> instances =
        segmenter(scene.scene_id, scene.mesh, OverSegmentationOf(scene));
    ScanObjects objects;
    for (size_t k = 0; k < instances.size(); ++k) {
      const SegmentedInstance& instance = instances[k];
      ScanObject object;
      object.ranking = rule;
      object.ranking.synsets = instance.ranked_synsets;
      double ranked_total = 0.0;
      for (const auto& ranked : instance.ranked_synsets) ranked_total += ranked.second;
      object.ranking.none_probability = std::clamp(1.0 - ranked_total, 0.0, 1.0);
      object.candidate_synsets = object.ranking.Candidates();
      if (object.candidate_synsets.empty()) {
        // No CAD object: a fallback for the scan's unclaimed model slots (aligner.h), with the
        // categories it would have if it were one.
        object.fallback = true;
        object.candidate_synsets = object.ranking.CandidatesAsObject();
        if (object.candidate_synsets.empty()) {
          objects.skipped.push_back(
              {static_cast<int>(k), "segmenter", "classified as no CAD object"});
          continue;
        }
      }
      object.instance_id = static_cast<int>(k);
      object.label = "segmenter:" + object.candidate_synsets.front();
      object.confidence = object.ranking.Probability(object.candidate_synsets.front());
      object.vertices = instance.vertices;
      objects.objects.push_back(std::move(object));
    }
    return objects;
  };
}

}  // namespace caoa
