#include "caoa/sim/sn_indoor.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "caoa/geometry/sampling.h"
#include "caoa/io/json.h"
#include "caoa/util/check.h"

namespace caoa {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDegToRad = kPi / 180.0;
constexpr int kMaxFramesPerView = 100;
constexpr int kMaxCrops = 20;

// Throws InputError naming the option when `condition` is false.
void CheckOption(bool condition, const char* name, double value, const char* requirement) {
  CAOA_CHECK_INPUT(condition, "", name << " = " << value << ": must be " << requirement);
}

bool IsFinite(double value) { return std::isfinite(value); }

// A crop surface with r9 = 0 (set later from the points' ranking).
NonLinearCropSurface DrawCropShape(const SnIndoorOptions& options, Rng* rng) {
  NonLinearCropSurface surface;
  std::array<double, 9>& r = surface.r;
  r[0] = rng->Uniform(0.0, options.crop_amplitude_max);
  r[1] = rng->Uniform(options.crop_frequency_min, options.crop_frequency_max);
  r[2] = rng->Uniform(0.0, 2.0 * kPi);
  r[3] = rng->Uniform(0.0, options.crop_amplitude_max);
  r[4] = rng->Uniform(options.crop_frequency_min, options.crop_frequency_max);
  r[5] = rng->Uniform(0.0, 2.0 * kPi);
  const double angle = rng->Uniform(0.0, 2.0 * kPi);
  r[6] = std::cos(angle);
  r[7] = std::sin(angle);
  r[8] = 0.0;
  return surface;
}

// Removes the `remove_count` points of `remaining` with the largest f - r9 and sets r9 midway
// between the last removed and the first kept value, so that f > 0 exactly on the removed ones.
// Returns the kept indices, ascending.
std::vector<int> ApplyCrop(const Points& points, const std::vector<int>& remaining,
                           size_t remove_count, NonLinearCropSurface* surface) {
  std::vector<std::pair<double, int>> ranked(remaining.size());
  for (size_t i = 0; i < remaining.size(); ++i) {
    ranked[i] = {surface->Evaluate(points[remaining[i]]), remaining[i]};
  }
  remove_count = std::min(remove_count, ranked.size());
  // Largest value first; equal values by index, so that the choice is fully determined.
  const auto removed_first = [](const std::pair<double, int>& a, const std::pair<double, int>& b) {
    return a.first > b.first || (a.first == b.first && a.second < b.second);
  };
  std::nth_element(ranked.begin(), ranked.begin() + remove_count, ranked.end(), removed_first);

  if (ranked.empty()) return {};
  const auto removed_end = ranked.begin() + remove_count;
  if (remove_count == 0) {
    surface->r[8] = -(std::max_element(ranked.begin(), ranked.end())->first + 1.0);
  } else if (remove_count == ranked.size()) {
    surface->r[8] = -(std::min_element(ranked.begin(), ranked.end())->first - 1.0);
  } else {
    const double lowest_removed = std::min_element(ranked.begin(), removed_end)->first;
    const double highest_kept = std::max_element(removed_end, ranked.end())->first;
    surface->r[8] = -0.5 * (lowest_removed + highest_kept);
  }
  std::vector<int> kept;
  kept.reserve(ranked.size() - remove_count);
  for (auto it = removed_end; it != ranked.end(); ++it) kept.push_back(it->second);
  std::sort(kept.begin(), kept.end());
  return kept;
}

// The viewpoint of step 1: model_from_camera of frame 0.
Eigen::Matrix4d DrawViewpoint(const CadModel& model, const SnIndoorOptions& options, Rng* rng) {
  const double azimuth = rng->Uniform(0.0, 2.0 * kPi);
  const double elevation =
      kDegToRad * rng->Uniform(options.camera_elevation_min_deg, options.camera_elevation_max_deg);
  const double distance = rng->Uniform(options.camera_distance_min, options.camera_distance_max);
  Eigen::Vector3d jitter;
  for (int axis = 0; axis < 3; ++axis) jitter[axis] = rng->Uniform(-1.0, 1.0) * options.aim_jitter;
  const Eigen::Vector3d center = model.bbox_center.cast<double>();
  // ShapeNet frame: +Y up; azimuth measured about +Y from +Z.
  const Eigen::Vector3d direction(std::cos(elevation) * std::sin(azimuth), std::sin(elevation),
                                  std::cos(elevation) * std::cos(azimuth));
  return CameraLookAt(center + distance * direction, center + jitter, Eigen::Vector3d::UnitY());
}

// The frames of step 2: frame 0 at the viewpoint, the others shifted within the camera's
// image plane (x horizontal, y vertical) with the same orientation.
std::vector<PinholeCamera> PlanFrames(const Eigen::Matrix4d& viewpoint,
                                      const SnIndoorOptions& options, Rng* rng) {
  PinholeCamera camera;
  camera.width = options.image_width;
  camera.height = options.image_height;
  camera.focal_px = options.focal_px;
  std::vector<PinholeCamera> frames;
  for (int frame = 0; frame < options.frames_per_view; ++frame) {
    Eigen::Matrix4d shift = Eigen::Matrix4d::Identity();
    if (frame > 0) {
      shift(0, 3) = rng->Uniform(-1.0, 1.0) * options.frame_shift_max;
      shift(1, 3) = rng->Uniform(-1.0, 1.0) * options.frame_shift_max;
    }
    camera.model_from_camera = viewpoint * shift;
    frames.push_back(camera);
  }
  return frames;
}

CompletionSample SnIndoorViewSample(const CadModel& model, const MeshDepthRenderer& renderer,
                                    const Points& target, size_t model_index, int view,
                                    CompletionDifficulty difficulty, uint64_t seed,
                                    const SnIndoorOptions& options, SnIndoorTrace* trace) {
  const uint64_t sample_seed = SyntheticSampleSeed(seed, DatasetKind::kSnIndoor, model_index, view);
  // One stream per step, so that changing one option (frames, noise) leaves the others' draws.
  Rng camera_rng(DeriveSeed(sample_seed, "camera"));
  Rng frame_rng(DeriveSeed(sample_seed, "frames"));
  Rng crop_rng(DeriveSeed(sample_seed, "crop"));
  Rng resample_rng(DeriveSeed(sample_seed, "resample"));
  Rng noise_rng(DeriveSeed(sample_seed, "noise"));

  // Steps 1 and 2: perspective capture from the viewpoint and the shifted frames, merged.
  const std::vector<PinholeCamera> frames =
      PlanFrames(DrawViewpoint(model, options, &camera_rng), options, &frame_rng);
  Points captured;
  std::vector<size_t> frame_point_counts;
  for (const PinholeCamera& frame : frames) {
    const Points points = renderer.Capture(frame);
    frame_point_counts.push_back(points.size());
    captured.insert(captured.end(), points.begin(), points.end());
  }
  CAOA_CHECK(!captured.empty()) << "SN-Indoor view " << view << " of " << model.Key()
                                << " sees nothing of the model";

  // Step 3: crops in the viewpoint's camera frame.
  const Eigen::Matrix4d camera_from_model = frames.front().model_from_camera.inverse();
  std::vector<NonLinearCropSurface> crops;
  const std::vector<int> kept = CropWithNonLinearSurfaces(
      TransformedPoints(camera_from_model, captured), RemovedShare(difficulty),
      options.CropsFor(difficulty), options, &crop_rng, &crops);
  CAOA_CHECK(!kept.empty()) << "the crops left no point of " << model.Key() << " view " << view;

  // Step 4: fixed size, then sensor noise.
  std::vector<int> resampled =
      ResampleIndices(kept.size(), static_cast<size_t>(options.num_input_points), &resample_rng);
  for (int& index : resampled) index = kept[index];
  CompletionSample sample = MakeSyntheticSample(DatasetKind::kSnIndoor, model, view);
  sample.object.reserve(resampled.size());
  for (const int index : resampled) {
    const Vector3f noise(static_cast<float>(noise_rng.Normal(0.0, options.noise_sigma)),
                         static_cast<float>(noise_rng.Normal(0.0, options.noise_sigma)),
                         static_cast<float>(noise_rng.Normal(0.0, options.noise_sigma)));
    sample.object.push_back(captured[index] + noise);
  }
  sample.target = target;

  if (trace != nullptr) {
    trace->frames = frames;
    trace->frame_point_counts = std::move(frame_point_counts);
    trace->captured = std::move(captured);
    trace->kept = kept;
    trace->crops = std::move(crops);
    trace->resampled = std::move(resampled);
  }
  return sample;
}

Points SampleSnIndoorTarget(const CadModel& model, size_t model_index, uint64_t seed,
                            const SnIndoorOptions& options) {
  Rng rng(SyntheticTargetSeed(seed, DatasetKind::kSnIndoor, model_index));
  return SampleSurfaceUniform(model.mesh, static_cast<size_t>(options.num_target_points), &rng);
}

}  // namespace

void SnIndoorOptions::Check() const {
  CheckOption(views_per_model >= 1 && views_per_model <= kMaxViewsPerModel,
              "sn_indoor.views_per_model", views_per_model, "in [1, 1000]");
  CheckOption(image_width > 0, "sn_indoor.image_width", image_width, "positive");
  CheckOption(image_height > 0, "sn_indoor.image_height", image_height, "positive");
  CheckOption(IsFinite(focal_px) && focal_px > 0.0, "sn_indoor.focal_px", focal_px, "positive");
  // The camera must stay outside the unit-diagonal model (its bounding radius is 0.5).
  CheckOption(IsFinite(camera_distance_min) && camera_distance_min > 0.5,
              "sn_indoor.camera_distance_min", camera_distance_min,
              "finite and > 0.5 (outside the model)");
  CheckOption(IsFinite(camera_distance_max) && camera_distance_max >= camera_distance_min,
              "sn_indoor.camera_distance_max", camera_distance_max,
              "finite and >= camera_distance_min");
  CheckOption(camera_elevation_min_deg > -90.0 && camera_elevation_min_deg < 90.0,
              "sn_indoor.camera_elevation_min_deg", camera_elevation_min_deg, "in (-90, 90)");
  CheckOption(
      camera_elevation_max_deg >= camera_elevation_min_deg && camera_elevation_max_deg < 90.0,
      "sn_indoor.camera_elevation_max_deg", camera_elevation_max_deg,
      "in [camera_elevation_min_deg, 90)");
  CheckOption(IsFinite(aim_jitter) && aim_jitter >= 0.0 && aim_jitter < 0.5, "sn_indoor.aim_jitter",
              aim_jitter, "in [0, 0.5)");
  CheckOption(frames_per_view >= 1 && frames_per_view <= kMaxFramesPerView,
              "sn_indoor.frames_per_view", frames_per_view, "in [1, 100]");
  CheckOption(IsFinite(frame_shift_max) && frame_shift_max >= 0.0 && frame_shift_max < 0.5,
              "sn_indoor.frame_shift_max", frame_shift_max, "in [0, 0.5)");
  CheckOption(crops_easy >= 1 && crops_easy <= kMaxCrops, "sn_indoor.crops_easy", crops_easy,
              "in [1, 20]");
  CheckOption(crops_medium >= 1 && crops_medium <= kMaxCrops, "sn_indoor.crops_medium",
              crops_medium, "in [1, 20]");
  CheckOption(crops_hard >= 1 && crops_hard <= kMaxCrops, "sn_indoor.crops_hard", crops_hard,
              "in [1, 20]");
  CheckOption(IsFinite(crop_amplitude_max) && crop_amplitude_max >= 0.0,
              "sn_indoor.crop_amplitude_max", crop_amplitude_max, "finite and >= 0");
  CheckOption(IsFinite(crop_frequency_min) && crop_frequency_min >= 0.0,
              "sn_indoor.crop_frequency_min", crop_frequency_min, "finite and >= 0");
  CheckOption(IsFinite(crop_frequency_max) && crop_frequency_max >= crop_frequency_min,
              "sn_indoor.crop_frequency_max", crop_frequency_max,
              "finite and >= crop_frequency_min");
  CheckOption(IsFinite(noise_sigma) && noise_sigma >= 0.0, "sn_indoor.noise_sigma", noise_sigma,
              "finite and >= 0");
  CheckOption(num_input_points >= 1, "sn_indoor.num_input_points", num_input_points, ">= 1");
  CheckOption(num_target_points >= 1, "sn_indoor.num_target_points", num_target_points, ">= 1");
}

std::string SnIndoorOptions::ToJson() const {
  const Json json = {{"views_per_model", views_per_model},
                     {"image_width", image_width},
                     {"image_height", image_height},
                     {"focal_px", focal_px},
                     {"camera_distance_min", camera_distance_min},
                     {"camera_distance_max", camera_distance_max},
                     {"camera_elevation_min_deg", camera_elevation_min_deg},
                     {"camera_elevation_max_deg", camera_elevation_max_deg},
                     {"aim_jitter", aim_jitter},
                     {"frames_per_view", frames_per_view},
                     {"frame_shift_max", frame_shift_max},
                     {"crops_easy", crops_easy},
                     {"crops_medium", crops_medium},
                     {"crops_hard", crops_hard},
                     {"crop_amplitude_max", crop_amplitude_max},
                     {"crop_frequency_min", crop_frequency_min},
                     {"crop_frequency_max", crop_frequency_max},
                     {"noise_sigma", noise_sigma},
                     {"num_input_points", num_input_points},
                     {"num_target_points", num_target_points}};
  return json.dump();
}

int SnIndoorOptions::CropsFor(CompletionDifficulty difficulty) const {
  switch (difficulty) {
    case CompletionDifficulty::kEasy:
      return crops_easy;
    case CompletionDifficulty::kMedium:
      return crops_medium;
    case CompletionDifficulty::kHard:
      return crops_hard;
  }
  CAOA_CHECK(false) << "unknown CompletionDifficulty " << static_cast<int>(difficulty);
  return 1;
}

double NonLinearCropSurface::Evaluate(const Vector3f& point) const {
  const double x = point.x();
  const double y = point.y();
  return r[0] * std::sin(r[1] * x + r[2]) + r[3] * std::cos(r[4] * y + r[5]) + r[6] * x + r[7] * y +
         r[8];
}

std::vector<int> CropWithNonLinearSurfaces(const Points& points, double removed_share,
                                           int num_crops, const SnIndoorOptions& options, Rng* rng,
                                           std::vector<NonLinearCropSurface>* surfaces) {
  CAOA_CHECK(removed_share >= 0.0 && removed_share <= 1.0) << "removed share " << removed_share;
  CAOA_CHECK_GE(num_crops, 1);
  std::vector<int> remaining(points.size());
  for (size_t i = 0; i < points.size(); ++i) remaining[i] = static_cast<int>(i);
  if (surfaces != nullptr) surfaces->clear();
  const double total = static_cast<double>(points.size());
  for (int crop = 1; crop <= num_crops; ++crop) {
    // The same fraction of the points still there goes at every crop.
    const double keep_share = std::pow(1.0 - removed_share, static_cast<double>(crop) / num_crops);
    const auto keep_count = static_cast<size_t>(std::lround(total * keep_share));
    const size_t remove_count = remaining.size() > keep_count ? remaining.size() - keep_count : 0;
    NonLinearCropSurface surface = DrawCropShape(options, rng);
    remaining = ApplyCrop(points, remaining, remove_count, &surface);
    if (surfaces != nullptr) surfaces->push_back(surface);
  }
  return remaining;
}

CompletionSample GenerateSnIndoorSample(const CadModel& model, size_t model_index, int view,
                                        CompletionDifficulty difficulty, uint64_t seed,
                                        const SnIndoorOptions& options, SnIndoorTrace* trace) {
  options.Check();
  const MeshDepthRenderer renderer(model.mesh);
  const Points target = SampleSnIndoorTarget(model, model_index, seed, options);
  return SnIndoorViewSample(model, renderer, target, model_index, view, difficulty, seed, options,
                            trace);
}

std::vector<CompletionSample> GenerateSnIndoorModelSamples(const CadModel& model,
                                                           size_t model_index,
                                                           CompletionDifficulty difficulty,
                                                           uint64_t seed,
                                                           const SnIndoorOptions& options) {
  options.Check();
  const MeshDepthRenderer renderer(model.mesh);
  const Points target = SampleSnIndoorTarget(model, model_index, seed, options);
  std::vector<CompletionSample> samples;
  samples.reserve(options.views_per_model);
  for (int view = 0; view < options.views_per_model; ++view) {
    samples.push_back(SnIndoorViewSample(model, renderer, target, model_index, view, difficulty,
                                         seed, options, nullptr));
  }
  return samples;
}

std::vector<CompletionSample> GenerateSnIndoorSamples(const std::vector<CadModel>& models,
                                                      CompletionDifficulty difficulty,
                                                      uint64_t seed, const Shard& shard,
                                                      const SnIndoorOptions& options) {
  options.Check();
  return GenerateForOwnedModels(models, shard, [&](const CadModel& model, size_t index) {
    return GenerateSnIndoorModelSamples(model, index, difficulty, seed, options);
  });
}

std::vector<CompletionSample> GenerateSnIndoorSamples(const std::vector<CadLibraryEntry>& entries,
                                                      CompletionDifficulty difficulty,
                                                      uint64_t seed, const Shard& shard,
                                                      const SnIndoorOptions& options) {
  options.Check();
  return GenerateForOwnedModels(entries, shard, [&](const CadModel& model, size_t index) {
    return GenerateSnIndoorModelSamples(model, index, difficulty, seed, options);
  });
}

}  // namespace caoa
