// Pictures of CAPCM completions: the panels of `caoa eval-completion --picture` and the model
// comparison grid of `caoa compare-completion`. They draw with render/, which capcm/ does not use:
// capcm/evaluate.h returns the numbers and the samples a picture needs.
#pragma once

#include <string>
#include <vector>

#include "caoa/capcm/evaluate.h"
#include "caoa/capcm/model.h"
#include "caoa/dataset/sample.h"
#include "caoa/dataset/storage.h"
#include "caoa/render/image.h"

namespace caoa {

// One panel: partial object black, context grey, completion red, ground truth green.
Image RenderCompletion(const CompletionSample& sample, const Points& completion, int width = 320,
                       int height = 320);

// The pictured samples of an evaluation (CompletionEvalOptions::num_pictures), captioned with
// their CD-L1 x1000, in rows of at most four. Throws caoa::Error when there is none.
Image RenderEvaluatedCompletions(const CompletionEvalResult& result);
// Writes RenderEvaluatedCompletions to `png_path`; writes nothing when no sample was pictured.
void WriteEvaluatedCompletions(const CompletionEvalResult& result, const std::string& png_path);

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

}  // namespace caoa
