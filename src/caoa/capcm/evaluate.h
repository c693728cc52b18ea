// Completion evaluation: mean CD-L1 / CD-L2 (x1000, geometry/chamfer.h conventions) of a CAPCM
// model on one split of a dataset. The pictures of completions are drawn above, in
// pipeline/completion_pictures.h.
#pragma once

#include <string>
#include <vector>

#include "caoa/capcm/model.h"
#include "caoa/dataset/storage.h"

namespace caoa {

struct CompletionEvalOptions {
  std::string split = "test";  // "" = every sample.
  int max_samples = 0;         // 0 = the whole split (first samples in dataset order).
  int batch_size = 8;          // Objects per network call.
  // The first samples kept in the result with their completions, for a picture (0 = none).
  int num_pictures = 0;
  void Check() const;  // Throws InputError.
};

struct CompletionEvalResult {
  int num_samples = 0;
  double mean_cd_l1_x1000 = 0.0;
  double mean_cd_l2_x1000 = 0.0;
  std::vector<std::string> sample_ids;
  std::vector<double> cd_l1_x1000;  // Per sample, in the order of sample_ids.
  std::vector<double> cd_l2_x1000;
  // The first `num_pictures` samples and their completions (the scores are the first entries of
  // cd_l1_x1000 / cd_l2_x1000).
  std::vector<CompletionSample> pictured_samples;
  std::vector<Points> pictured_completions;
};

// Completes every sample of the split (object + context in the dataset's frame) and scores the
// completion against the sample's full target. Throws InputError when the split is empty.
CompletionEvalResult EvaluateCompletion(const CapcmModel& model, const DatasetReader& reader,
                                        const CompletionEvalOptions& options = {});

}  // namespace caoa
