#include "caoa/capcm/evaluate.h"

#include <algorithm>

#include "caoa/geometry/chamfer.h"
#include "caoa/util/check.h"

namespace caoa {

void CompletionEvalOptions::Check() const {
  CAOA_CHECK_INPUT(max_samples >= 0, "--max-samples", "must be >= 0");
  CAOA_CHECK_INPUT(batch_size >= 1, "--batch-size", "must be >= 1");
  CAOA_CHECK_INPUT(num_pictures >= 0, "--pictures", "must be >= 0");
}

CompletionEvalResult EvaluateCompletion(const CapcmModel& model, const DatasetReader& reader,
                                        const CompletionEvalOptions& options) {
  options.Check();
  std::vector<size_t> indices = reader.IndicesOfSplit(options.split);
  if (options.max_samples > 0 && indices.size() > static_cast<size_t>(options.max_samples)) {
    indices.resize(options.max_samples);
  }
  CAOA_CHECK_INPUT(!indices.empty(), "--split", "no samples in split '" << options.split << "'");
  CompletionEvalResult result;
  double l1_sum = 0.0, l2_sum = 0.0;
  for (size_t begin = 0; begin < indices.size(); begin += options.batch_size) {
    const size_t end = std::min(indices.size(), begin + options.batch_size);
    std::vector<CompletionSample> samples;
    std::vector<CompletionInput> inputs;
    for (size_t i = begin; i < end; ++i) {
      samples.push_back(reader.Read(indices[i]));
      inputs.push_back({samples.back().object, samples.back().context});
    }
    const std::vector<Points> completions = model.CompleteBatch(inputs);
    for (size_t i = 0; i < samples.size(); ++i) {
      const ChamferDistances distances = ComputeChamfer(completions[i], samples[i].target);
      result.sample_ids.push_back(samples[i].sample_id);
      result.cd_l1_x1000.push_back(distances.ReportedL1());
      result.cd_l2_x1000.push_back(distances.ReportedL2());
      l1_sum += distances.ReportedL1();
      l2_sum += distances.ReportedL2();
      if (static_cast<int>(result.pictured_samples.size()) < options.num_pictures) {
        result.pictured_samples.push_back(samples[i]);
        result.pictured_completions.push_back(completions[i]);
      }
    }
  }
  result.num_samples = static_cast<int>(result.sample_ids.size());
  result.mean_cd_l1_x1000 = l1_sum / result.num_samples;
  result.mean_cd_l2_x1000 = l2_sum / result.num_samples;
  return result;
}

}  // namespace caoa
