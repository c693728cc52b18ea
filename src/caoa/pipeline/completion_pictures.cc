#include "caoa/pipeline/completion_pictures.h"

#include <algorithm>
#include <cstdio>

#include "caoa/geometry/chamfer.h"
#include "caoa/render/montage.h"
#include "caoa/render/raster.h"
#include "caoa/util/check.h"

namespace caoa {

namespace {
std::string OneDecimal(double value) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.1f", value);
  return text;
}
}  // namespace

Image RenderCompletion(const CompletionSample& sample, const Points& completion, int width,
                       int height) {
  RenderScene scene;
  // Drawn later on top where depths tie: truth, then completion, then the observation.
  scene.AddPoints(sample.context, colors::kLightGray, 1.0f);
  scene.AddPoints(sample.target, colors::kGreen, 1.0f);
  scene.AddPoints(completion, colors::kRed, 1.2f);
  scene.AddPoints(sample.object, colors::kBlack, 1.2f);
  // Frame the object (truth and completion), not the whole context box.
  Aabb box = Aabb::FromPoints(sample.target);
  box.Extend(Aabb::FromPoints(completion));
  box.Extend(Aabb::FromPoints(sample.object));
  FramingOptions framing;
  // ShapeNet-frame synthetic samples are +Y up; scan-frame S2C samples are +Z up.
  framing.up = sample.kind == DatasetKind::kS2cCompletion ? Eigen::Vector3f::UnitZ()
                                                          : Eigen::Vector3f::UnitY();
  const Camera camera = AutoFrame(box, 35.0f, 25.0f, width, height, framing);
  return scene.Render(camera);
}

Image RenderEvaluatedCompletions(const CompletionEvalResult& result) {
  const std::vector<CompletionSample>& samples = result.pictured_samples;
  CAOA_CHECK(!samples.empty()) << "no evaluated completion to render";
  CAOA_CHECK(result.pictured_completions.size() == samples.size() &&
             result.cd_l1_x1000.size() >= samples.size())
      << "RenderEvaluatedCompletions: inconsistent evaluation result";
  std::vector<Image> panels;
  std::vector<std::string> captions;
  for (size_t i = 0; i < samples.size(); ++i) {
    panels.push_back(RenderCompletion(samples[i], result.pictured_completions[i]));
    captions.push_back(StrCat(samples[i].sample_id, "  CD-L1 ", result.cd_l1_x1000[i]));
  }
  MontageOptions montage;
  montage.columns = std::min<int>(4, panels.size());
  montage.caption_scale = 1;
  montage.title = "CAPCM: partial (black), context (grey), completion (red), truth (green)";
  montage.title_scale = 2;
  return Compose(panels, captions, montage);
}

void WriteEvaluatedCompletions(const CompletionEvalResult& result, const std::string& png_path) {
  if (result.pictured_samples.empty()) return;
  WritePng(png_path, RenderEvaluatedCompletions(result));
}

void CompletionComparisonOptions::Check() const {
  CAOA_CHECK_INPUT(num_samples >= 1, "--samples", "must be >= 1, got " << num_samples);
}

Image CompareCompletions(const std::vector<LabelledCapcmModel>& models, const DatasetReader& reader,
                         const CompletionComparisonOptions& options) {
  options.Check();
  CAOA_CHECK_INPUT(!models.empty(), "--weights", "no model to compare");
  for (const LabelledCapcmModel& entry : models) {
    CAOA_CHECK(entry.model != nullptr)
        << "CompareCompletions: model '" << entry.label << "' is null";
  }
  const std::vector<size_t> split = reader.IndicesOfSplit(options.split);
  CAOA_CHECK_INPUT(!split.empty(), "--split", "no samples in split '" << options.split << "'");
  // Evenly spread picks: i * (n - 1) / (k - 1), without repeats when the split is small.
  std::vector<size_t> picks;
  const size_t count = std::min<size_t>(options.num_samples, split.size());
  for (size_t i = 0; i < count; ++i) {
    picks.push_back(split[count == 1 ? 0 : i * (split.size() - 1) / (count - 1)]);
  }
  std::vector<Image> panels;
  std::vector<std::string> captions;
  for (const size_t index : picks) {
    const CompletionSample sample = reader.Read(index);
    for (const LabelledCapcmModel& entry : models) {
      const Points completion = entry.model->Complete(sample.object, sample.context);
      const ChamferDistances distances = ComputeChamfer(completion, sample.target);
      panels.push_back(RenderCompletion(sample, completion));
      captions.push_back(StrCat(entry.label, ": ", sample.sample_id, " CD-L1 ",
                                OneDecimal(distances.ReportedL1())));
    }
  }
  MontageOptions montage;
  montage.columns = static_cast<int>(models.size());
  montage.caption_scale = 1;
  montage.title = options.title.empty()
                      ? "partial (black), context (grey), completion (red), truth (green)"
                      : options.title;
  montage.title_scale = 2;
  return Compose(panels, captions, montage);
}

}  // namespace caoa
