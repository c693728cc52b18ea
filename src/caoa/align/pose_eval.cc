#include "caoa/align/pose_eval.h"

#include <algorithm>
#include <cstdio>

namespace caoa {

namespace {

ErrorDistribution Distribution(std::vector<double> values) {
  ErrorDistribution out;
  if (values.empty()) return out;
  std::sort(values.begin(), values.end());
  double sum = 0.0;
  for (double v : values) sum += v;
  out.mean = sum / values.size();
  const auto quantile = [&](double q) {
    return values[std::min(values.size() - 1, static_cast<size_t>(q * (values.size() - 1) + 0.5))];
  };
  out.median = quantile(0.5);
  out.p90 = quantile(0.9);
  out.max = values.back();
  return out;
}

}  // namespace

PoseErrorSummary EvaluatePoses(const std::vector<PoseEvalItem>& items,
                               const BenchmarkOptions& options) {
  options.Check();
  PoseErrorSummary summary;
  summary.count = static_cast<int>(items.size());
  std::vector<double> translation, rotation, scale;
  int within_t = 0, within_r = 0, within_s = 0, within_all = 0;
  for (const PoseEvalItem& item : items) {
    const Pose9 predicted = BenchmarkPoseFromScanFromCad(item.predicted.Matrix(), item.cad_center);
    const Pose9 truth = BenchmarkPoseFromScanFromCad(item.ground_truth.Matrix(), item.cad_center);
    const AlignmentErrors errors = ComputeAlignmentErrors(predicted, truth, item.symmetry);
    summary.errors.push_back(errors);
    translation.push_back(errors.translation_m);
    rotation.push_back(errors.rotation_deg);
    scale.push_back(errors.scale_percent);
    within_t += errors.translation_m <= options.max_translation_m;
    within_r += errors.rotation_deg <= options.max_rotation_deg;
    within_s += errors.scale_percent <= options.max_scale_percent;
    within_all += errors.Passes(options);
  }
  summary.translation_m = Distribution(translation);
  summary.rotation_deg = Distribution(rotation);
  summary.scale_percent = Distribution(scale);
  if (!items.empty()) {
    const double n = static_cast<double>(items.size());
    summary.share_translation = within_t / n;
    summary.share_rotation = within_r / n;
    summary.share_scale = within_s / n;
    summary.share_all = within_all / n;
  }
  return summary;
}

std::string PoseErrorSummary::ToString() const {
  if (count == 0) return "no test samples: not evaluated";
  char text[512];
  std::snprintf(text, sizeof(text),
                "%d objects: translation median %.3f m (p90 %.3f), rotation median %.1f deg "
                "(p90 %.1f), scale median %.1f%% (p90 %.1f); within thresholds: t %.1f%%, "
                "R %.1f%%, s %.1f%%, all %.1f%%",
                count, translation_m.median, translation_m.p90, rotation_deg.median,
                rotation_deg.p90, scale_percent.median, scale_percent.p90,
                100.0 * share_translation, 100.0 * share_rotation, 100.0 * share_scale,
                100.0 * share_all);
  return text;
}

}  // namespace caoa
