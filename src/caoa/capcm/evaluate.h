// Completion evaluation: mean CD-L1 / CD-L2 (x1000, geometry/chamfer.h conventions) of a CAPCM
// model on one split of a dataset, and a picture of a few completions.
#pragma once

#include <string>
#include <vector>

#include "caoa/capcm/model.h"
#include "caoa/dataset/storage.h"
#include "caoa/render/image.h"

namespace caoa {

struct CompletionEvalOptions {
  std::string split = "test";  // "" = every sample.
  int max_samples = 0;         // 0 = the whole split (first samples in dataset order).
  int batch_size = 8;          // Objects per network call.
  std::string picture_path;    // PNG with the first `num_pictures` completions ("" = none).
  int num_pictures = 4;
  void Check() const;  // Throws InputError.
};

struct CompletionEvalResult {
  int num_samples = 0;
  double mean_cd_l1_x1000 = 0.0;
  double mean_cd_l2_x1000 = 0.0;
  std::vector<std::string> sample_ids;
  std::vector<double> cd_l1_x1000;  // Per sample, in the order of sample_ids.
  std::vector<double> cd_l2_x1000;
};

// Completes every sample of the split (object + context in the dataset's frame) and scores the
// completion against the sample's full target. Throws InputError when the split is empty.
CompletionEvalResult EvaluateCompletion(const CapcmModel& model, const DatasetReader& reader,
                                        const CompletionEvalOptions& options = {});

// Side-by-side completions of several models on the same samples: one row per sample, one column
// per model (the panels of RenderCompletion, captioned with the model's label and CD-L1 x1000).
struct CompletionComparisonOptions {
  std::string split = "test";  // "" = every sample.
  int num_samples = 4;         // Spread evenly over the split (the first, ..., the last).
  std::string title;           // Above the grid ("" = a colour legend).
  void Check() const;          // Throws InputError.
};
struct LabelledCapcmModel {
  std::string label;
  const CapcmModel* model = nullptr;
};
// Throws InputError when there is no model, a model is null or the split is empty.
Image CompareCompletions(const std::vector<LabelledCapcmModel>& models, const DatasetReader& reader,
                         const CompletionComparisonOptions& options = {});

// One panel: partial object black, context grey, completion red, ground truth green.
Image RenderCompletion(const CompletionSample& sample, const Points& completion, int width = 320,
                       int height = 320);

}  // namespace caoa
