#include "caoa/sim/sn_indoor.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <set>
#include <string>
#include <vector>

#include "caoa/geometry/knn.h"
#include "caoa/geometry/sampling.h"
#include "caoa/sim/cad_generator.h"
#include "caoa/sim/scanner.h"
#include "caoa/util/check.h"
#include "caoa/util/random.h"

namespace caoa {
namespace {

constexpr uint64_t kSeed = 31;
constexpr double kPi = 3.14159265358979323846;

const CadModel& Chair() {
  static const CadModel model = GenerateCadModel("chair", 5);
  return model;
}

const CadModel& Table() {
  static const CadModel model = GenerateCadModel("table", 12);
  return model;
}

// Share of `reference` points with a point of `points` within `radius`.
double Coverage(const Points& reference, const Points& points, float radius) {
  const std::vector<float> squared = NearestSquaredDistances(reference, points);
  const auto covered =
      std::count_if(squared.begin(), squared.end(), [&](float d) { return d <= radius * radius; });
  return static_cast<double>(covered) / reference.size();
}

double Mean(const std::vector<double>& values) {
  double sum = 0.0;
  for (const double v : values) sum += v;
  return sum / values.size();
}

double StdDev(const std::vector<double>& values) {
  const double mean = Mean(values);
  double sum = 0.0;
  for (const double v : values) sum += (v - mean) * (v - mean);
  return std::sqrt(sum / values.size());
}

bool SamePoints(const Points& a, const Points& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), 12 * a.size()) == 0;
}

bool SameSamples(const CompletionSample& a, const CompletionSample& b) {
  return a.sample_id == b.sample_id && a.split == b.split && SamePoints(a.object, b.object) &&
         SamePoints(a.target, b.target);
}

// A flat floor (y = 0) of two triangles spanning x in [-2, 2], z in [-5, 1].
TriangleMesh Floor() {
  TriangleMesh mesh;
  mesh.vertices = {
      {-2.0f, 0.0f, -5.0f}, {2.0f, 0.0f, -5.0f}, {2.0f, 0.0f, 1.0f}, {-2.0f, 0.0f, 1.0f}};
  mesh.faces = {{0, 1, 2}, {0, 2, 3}};
  return mesh;
}

// The mesh with every triangle split into four at its edge midpoints (same surface).
TriangleMesh SplitEveryTriangleInFour(const TriangleMesh& mesh) {
  TriangleMesh out;
  for (const Vector3i& face : mesh.faces) {
    const Vector3f& a = mesh.vertices[face[0]];
    const Vector3f& b = mesh.vertices[face[1]];
    const Vector3f& c = mesh.vertices[face[2]];
    const int base = static_cast<int>(out.vertices.size());
    out.vertices.insert(out.vertices.end(),
                        {a, b, c, 0.5f * (a + b), 0.5f * (b + c), 0.5f * (c + a)});
    out.faces.push_back({base, base + 3, base + 5});
    out.faces.push_back({base + 3, base + 1, base + 4});
    out.faces.push_back({base + 5, base + 4, base + 2});
    out.faces.push_back({base + 3, base + 4, base + 5});
  }
  return out;
}

// Points of a floor capture inside the square patch of half side `half` around (x, 0, z).
int CountInPatch(const Points& points, float x, float z, float half) {
  return static_cast<int>(std::count_if(points.begin(), points.end(), [&](const Vector3f& p) {
    return std::abs(p.x() - x) <= half && std::abs(p.z() - z) <= half;
  }));
}

// ----------------------------------------------------------------------------------------------
// Step 3: the non-linear crops.

TEST(SnIndoor, CropRemovesRequestedShareForEveryDifficulty) {
  const SnIndoorOptions options;
  for (const CompletionDifficulty difficulty :
       {CompletionDifficulty::kEasy, CompletionDifficulty::kMedium, CompletionDifficulty::kHard}) {
    for (int view = 0; view < 3; ++view) {
      SnIndoorTrace trace;
      GenerateSnIndoorSample(Chair(), 0, view, difficulty, kSeed, options, &trace);
      ASSERT_GT(trace.captured.size(), 1000u);
      const double removed = 1.0 - static_cast<double>(trace.kept.size()) / trace.captured.size();
      EXPECT_NEAR(removed, RemovedShare(difficulty), 0.002)
          << DifficultyName(difficulty) << " view " << view;
      EXPECT_EQ(static_cast<int>(trace.crops.size()), options.CropsFor(difficulty));
    }
  }
}

TEST(SnIndoor, CropSurfacesSeparateKeptFromRemovedPoints) {
  Rng point_rng(3);
  Points points(5000);
  for (Vector3f& p : points) {
    p = Vector3f(point_rng.Uniform(-0.5, 0.5), point_rng.Uniform(-0.5, 0.5),
                 point_rng.Uniform(1.0, 2.0));
  }
  const SnIndoorOptions options;
  for (const int num_crops : {1, 2, 3}) {
    Rng rng(10 + num_crops);
    std::vector<NonLinearCropSurface> surfaces;
    const std::vector<int> kept =
        CropWithNonLinearSurfaces(points, 0.6, num_crops, options, &rng, &surfaces);
    ASSERT_EQ(kept.size(), 2000u);  // Exactly 60% of 5,000 removed.
    ASSERT_EQ(static_cast<int>(surfaces.size()), num_crops);
    EXPECT_TRUE(std::is_sorted(kept.begin(), kept.end()));
    std::vector<bool> is_kept(points.size(), false);
    for (const int index : kept) is_kept[index] = true;
    for (size_t i = 0; i < points.size(); ++i) {
      bool outside_some = false;
      for (const NonLinearCropSurface& surface : surfaces) {
        if (surface.Evaluate(points[i]) > 0.0) outside_some = true;
      }
      ASSERT_EQ(outside_some, !is_kept[i]) << "point " << i << " with " << num_crops << " crops";
    }
    for (const NonLinearCropSurface& surface : surfaces) {
      EXPECT_NEAR(std::hypot(surface.r[6], surface.r[7]), 1.0, 1e-12);  // Unit slope.
      EXPECT_GE(surface.r[0], 0.0);
      EXPECT_LE(surface.r[0], options.crop_amplitude_max);
      EXPECT_GE(surface.r[1], options.crop_frequency_min);
      EXPECT_LE(surface.r[1], options.crop_frequency_max);
    }
  }
}

TEST(SnIndoor, CropIgnoresDepthAlongTheViewDirection) {
  // f does not depend on z: moving points along the optical axis does not change what is cut.
  Rng point_rng(4);
  Points points(2000);
  for (Vector3f& p : points) {
    p = Vector3f(point_rng.Uniform(-0.5, 0.5), point_rng.Uniform(-0.5, 0.5),
                 point_rng.Uniform(1.0, 2.0));
  }
  Points deeper = points;
  for (Vector3f& p : deeper) p.z() += 3.0f;
  const SnIndoorOptions options;
  Rng rng_a(8), rng_b(8);
  EXPECT_EQ(CropWithNonLinearSurfaces(points, 0.5, 2, options, &rng_a),
            CropWithNonLinearSurfaces(deeper, 0.5, 2, options, &rng_b));
}

// ----------------------------------------------------------------------------------------------
// Step 4: noise.

TEST(SnIndoor, NoiseHasTheRequestedSigma) {
  SnIndoorOptions noisy;
  SnIndoorOptions clean = noisy;
  clean.noise_sigma = 0.0;
  std::vector<double> displacement;
  for (int view = 0; view < 2; ++view) {
    const CompletionSample a =
        GenerateSnIndoorSample(Chair(), 0, view, CompletionDifficulty::kMedium, kSeed, noisy);
    const CompletionSample b =
        GenerateSnIndoorSample(Chair(), 0, view, CompletionDifficulty::kMedium, kSeed, clean);
    ASSERT_EQ(a.object.size(), b.object.size());
    for (size_t i = 0; i < a.object.size(); ++i) {
      for (int axis = 0; axis < 3; ++axis) {
        displacement.push_back(a.object[i][axis] - b.object[i][axis]);
      }
    }
  }
  EXPECT_NEAR(Mean(displacement), 0.0, 0.0003);
  EXPECT_NEAR(StdDev(displacement), 0.005, 0.00015);
}

TEST(SnIndoor, NoiseFreePointsLieOnTheSurfaceAndNoisyOnesNearIt) {
  SnIndoorOptions clean;
  clean.noise_sigma = 0.0;
  const CompletionSample sample =
      GenerateSnIndoorSample(Table(), 2, 0, CompletionDifficulty::kEasy, kSeed, clean);
  const std::vector<float> clean_distance = DistancesToSurface(Table().mesh, sample.object);
  EXPECT_LT(*std::max_element(clean_distance.begin(), clean_distance.end()), 1e-4f);

  const CompletionSample noisy =
      GenerateSnIndoorSample(Table(), 2, 0, CompletionDifficulty::kEasy, kSeed, SnIndoorOptions());
  const std::vector<float> noisy_distance = DistancesToSurface(Table().mesh, noisy.object);
  double sum_squared = 0.0;
  for (const float d : noisy_distance) sum_squared += static_cast<double>(d) * d;
  // Only the component along the surface normal moves a point off a flat surface: RMS sigma
  // there, a little less near edges and creases (where the nearest surface is another face).
  const double rms = std::sqrt(sum_squared / noisy_distance.size());
  EXPECT_GT(rms, 0.0035);
  EXPECT_LT(rms, 0.0055);
}

// ----------------------------------------------------------------------------------------------
// Steps 1 and 2: perspective capture and the merged shifted frames.

TEST(SnIndoor, PointDensityFallsWithDistanceFromTheCamera) {
  const SnIndoorOptions options;
  PinholeCamera camera;
  camera.width = options.image_width;
  camera.height = options.image_height;
  camera.focal_px = options.focal_px;
  camera.model_from_camera = CameraLookAt({0.0, 1.0, 1.0}, {0.0, 0.0, -1.5});
  const Points points = MeshDepthRenderer(Floor()).Capture(camera);
  // Equal floor patches 1.7 and 4.1 units from the camera.
  const int near_count = CountInPatch(points, 0.0f, -0.4f, 0.2f);
  const int far_count = CountInPatch(points, 0.0f, -3.0f, 0.2f);
  ASSERT_GT(far_count, 20);
  // Density ~ sin(incidence) / distance^2: about 14 times more points per area near the camera.
  EXPECT_GT(near_count, 8 * far_count) << near_count << " vs " << far_count;
  EXPECT_LT(near_count, 25 * far_count) << near_count << " vs " << far_count;
}

TEST(SnIndoor, CloserViewpointsGiveDenserClouds) {
  // On the object itself: the same model seen from near and far in the range.
  SnIndoorOptions options;
  options.frames_per_view = 1;
  std::vector<std::pair<double, double>> distance_and_count;
  for (int view = 0; view < 12; ++view) {
    SnIndoorTrace trace;
    GenerateSnIndoorSample(Chair(), 0, view, CompletionDifficulty::kEasy, kSeed, options, &trace);
    const Eigen::Vector3d eye = trace.frames[0].model_from_camera.topRightCorner<3, 1>();
    const double distance = (eye - Chair().bbox_center.cast<double>()).norm();
    distance_and_count.emplace_back(distance, static_cast<double>(trace.captured.size()));
  }
  std::sort(distance_and_count.begin(), distance_and_count.end());
  // Projected area falls with distance squared: the nearest third has far more points.
  double near_mean = 0.0, far_mean = 0.0;
  for (int i = 0; i < 4; ++i) near_mean += distance_and_count[i].second / 4.0;
  for (int i = 8; i < 12; ++i) far_mean += distance_and_count[i].second / 4.0;
  EXPECT_GT(near_mean, 1.8 * far_mean) << near_mean << " vs " << far_mean;
}

TEST(SnIndoor, ShiftedFramesKeepTheOrientationAndAddCoverage) {
  SnIndoorOptions single;
  single.frames_per_view = 1;
  const SnIndoorOptions merged;  // 5 frames.
  const Points surface = [] {
    Rng rng(99);
    return SampleSurfaceUniform(Chair().mesh, 20000, &rng);
  }();
  double coverage_gain = 0.0;
  const int views = 4;
  for (int view = 0; view < views; ++view) {
    SnIndoorTrace one, many;
    GenerateSnIndoorSample(Chair(), 0, view, CompletionDifficulty::kEasy, kSeed, single, &one);
    GenerateSnIndoorSample(Chair(), 0, view, CompletionDifficulty::kEasy, kSeed, merged, &many);
    ASSERT_EQ(many.frames.size(), 5u);
    ASSERT_EQ(many.frame_point_counts.size(), 5u);
    // Frame 0 is the same viewpoint whatever the number of frames.
    EXPECT_EQ(one.frames[0].model_from_camera, many.frames[0].model_from_camera);
    EXPECT_EQ(one.frame_point_counts[0], many.frame_point_counts[0]);
    const Eigen::Matrix4d& first = many.frames[0].model_from_camera;
    size_t total = 0;
    for (size_t f = 0; f < many.frames.size(); ++f) {
      const Eigen::Matrix4d& pose = many.frames[f].model_from_camera;
      const Eigen::Matrix3d rotation = pose.topLeftCorner<3, 3>();
      EXPECT_TRUE(rotation.isApprox(first.topLeftCorner<3, 3>(), 1e-12));
      // The shift lies in the image plane (camera x and y) and within the bound.
      const Eigen::Vector3d shift = first.topLeftCorner<3, 3>().transpose() *
                                    (pose.topRightCorner<3, 1>() - first.topRightCorner<3, 1>());
      EXPECT_NEAR(shift.z(), 0.0, 1e-9);
      EXPECT_LE(std::abs(shift.x()), merged.frame_shift_max + 1e-9);
      EXPECT_LE(std::abs(shift.y()), merged.frame_shift_max + 1e-9);
      if (f > 0) {
        EXPECT_GT(shift.norm(), 0.0);
      }
      EXPECT_GT(many.frame_point_counts[f], 0u);
      total += many.frame_point_counts[f];
    }
    EXPECT_EQ(total, many.captured.size());
    const double coverage_one = Coverage(surface, one.captured, 0.01f);
    const double coverage_many = Coverage(surface, many.captured, 0.01f);
    EXPECT_GT(coverage_many, coverage_one) << "view " << view;
    coverage_gain += (coverage_many - coverage_one) / views;
  }
  // The merged frames see around the single view's occlusion and silhouette boundaries.
  EXPECT_GT(coverage_gain, 0.01);
}

TEST(SnIndoor, CamerasAreAroundAndAboveAtIndoorDistances) {
  const SnIndoorOptions options;
  std::set<int> quadrants;
  for (int view = 0; view < 24; ++view) {
    SnIndoorTrace trace;
    GenerateSnIndoorSample(Chair(), 1, view, CompletionDifficulty::kEasy, kSeed, options, &trace);
    const Eigen::Vector3d offset = trace.frames[0].model_from_camera.topRightCorner<3, 1>() -
                                   Chair().bbox_center.cast<double>();
    const double distance = offset.norm();
    EXPECT_GE(distance, options.camera_distance_min - 1e-9);
    EXPECT_LE(distance, options.camera_distance_max + 1e-9);
    const double elevation_deg = std::asin(offset.y() / distance) * 180.0 / kPi;
    EXPECT_GE(elevation_deg, options.camera_elevation_min_deg - 1e-6);
    EXPECT_LE(elevation_deg, options.camera_elevation_max_deg + 1e-6);
    quadrants.insert((offset.x() > 0 ? 1 : 0) + (offset.z() > 0 ? 2 : 0));
    // The optical axis passes near the centre (within the aim jitter).
    const Eigen::Vector3d forward = trace.frames[0].model_from_camera.block<3, 1>(0, 2);
    EXPECT_LT((offset - offset.dot(forward) * forward).norm(), std::sqrt(3.0) * options.aim_jitter);
    // Image "up" is world up: the camera's +Y (image down) has a negative world y component.
    EXPECT_LT(trace.frames[0].model_from_camera(1, 1), 0.0);
  }
  EXPECT_EQ(quadrants.size(), 4u);
}

// ----------------------------------------------------------------------------------------------
// Samples.

TEST(SnIndoor, SamplesHaveTheRequestedSizesAndTheModelLabels) {
  const SnIndoorOptions options;
  SnIndoorTrace trace;
  const CompletionSample sample =
      GenerateSnIndoorSample(Chair(), 4, 6, CompletionDifficulty::kHard, kSeed, options, &trace);
  EXPECT_EQ(sample.kind, DatasetKind::kSnIndoor);
  EXPECT_EQ(sample.sample_id, Chair().Key() + "/6");
  EXPECT_EQ(sample.catid_cad, Chair().synset);
  EXPECT_EQ(sample.id_cad, Chair().model_id);
  EXPECT_EQ(sample.symmetry, Chair().symmetry);
  EXPECT_EQ(sample.split, Chair().split);
  EXPECT_TRUE(sample.scene_id.empty());
  EXPECT_TRUE(sample.context.empty());
  EXPECT_EQ(sample.object.size(), 2048u);
  EXPECT_EQ(sample.target.size(), 16384u);
  EXPECT_TRUE(sample.cad_bbox.isApprox(Chair().bbox_half_extent.cast<double>()));
  // The object points are the resampled survivors of the crops.
  const std::set<int> kept(trace.kept.begin(), trace.kept.end());
  for (const int index : trace.resampled) ASSERT_TRUE(kept.count(index));
  // The target is the complete surface: it covers far more than the partial.
  const double partial_coverage = Coverage(sample.target, sample.object, 0.02f);
  EXPECT_LT(partial_coverage, 0.6);
  const std::vector<float> target_distance = DistancesToSurface(Chair().mesh, sample.target);
  EXPECT_LT(*std::max_element(target_distance.begin(), target_distance.end()), 1e-4f);
}

TEST(SnIndoor, SamplesAreDeterministicAndIndependentOfSharding) {
  std::vector<CadModel> models = {Chair(), Table(), GenerateCadModel("sofa", 3)};
  SnIndoorOptions options;
  options.views_per_model = 2;
  const auto whole =
      GenerateSnIndoorSamples(models, CompletionDifficulty::kMedium, kSeed, Shard{0, 1}, options);
  const auto again =
      GenerateSnIndoorSamples(models, CompletionDifficulty::kMedium, kSeed, Shard{0, 1}, options);
  const auto shard0 =
      GenerateSnIndoorSamples(models, CompletionDifficulty::kMedium, kSeed, Shard{0, 2}, options);
  const auto shard1 =
      GenerateSnIndoorSamples(models, CompletionDifficulty::kMedium, kSeed, Shard{1, 2}, options);
  ASSERT_EQ(whole.size(), 6u);
  ASSERT_EQ(shard0.size(), 4u);  // Models 0 and 2.
  ASSERT_EQ(shard1.size(), 2u);  // Model 1.
  for (size_t i = 0; i < whole.size(); ++i) EXPECT_TRUE(SameSamples(whole[i], again[i]));
  EXPECT_TRUE(SameSamples(whole[0], shard0[0]));
  EXPECT_TRUE(SameSamples(whole[1], shard0[1]));
  EXPECT_TRUE(SameSamples(whole[2], shard1[0]));
  EXPECT_TRUE(SameSamples(whole[3], shard1[1]));
  EXPECT_TRUE(SameSamples(whole[4], shard0[2]));
  EXPECT_TRUE(SameSamples(whole[5], shard0[3]));
  // One sample alone equals its place in the model's batch; another seed changes it.
  EXPECT_TRUE(SameSamples(
      whole[3],
      GenerateSnIndoorSample(models[1], 1, 1, CompletionDifficulty::kMedium, kSeed, options)));
  EXPECT_FALSE(SameSamples(
      whole[3],
      GenerateSnIndoorSample(models[1], 1, 1, CompletionDifficulty::kMedium, kSeed + 1, options)));
  // Different views of a model differ; they share the target.
  EXPECT_FALSE(SamePoints(whole[0].object, whole[1].object));
  EXPECT_TRUE(SamePoints(whole[0].target, whole[1].target));
}

TEST(SnIndoor, OptionsCheckRejectsBadValues) {
  EXPECT_NO_THROW(SnIndoorOptions().Check());
  const auto rejects = [](void (*mutate)(SnIndoorOptions*)) {
    SnIndoorOptions options;
    mutate(&options);
    EXPECT_THROW(options.Check(), InputError);
  };
  rejects([](SnIndoorOptions* o) { o->views_per_model = 0; });
  rejects([](SnIndoorOptions* o) { o->views_per_model = kMaxViewsPerModel + 1; });
  rejects([](SnIndoorOptions* o) { o->image_width = 0; });
  rejects([](SnIndoorOptions* o) { o->focal_px = -1.0; });
  rejects([](SnIndoorOptions* o) { o->camera_distance_min = 0.3; });
  rejects([](SnIndoorOptions* o) { o->camera_distance_max = 0.9; });
  rejects([](SnIndoorOptions* o) { o->camera_elevation_min_deg = -90.0; });
  rejects([](SnIndoorOptions* o) { o->camera_elevation_max_deg = 5.0; });
  rejects([](SnIndoorOptions* o) { o->aim_jitter = -0.1; });
  rejects([](SnIndoorOptions* o) { o->frames_per_view = 0; });
  rejects([](SnIndoorOptions* o) { o->frame_shift_max = std::nan(""); });
  rejects([](SnIndoorOptions* o) { o->crops_hard = 0; });
  rejects([](SnIndoorOptions* o) { o->crop_amplitude_max = -0.01; });
  rejects([](SnIndoorOptions* o) { o->crop_frequency_max = 1.0; });
  rejects([](SnIndoorOptions* o) { o->noise_sigma = -0.005; });
  rejects([](SnIndoorOptions* o) { o->num_input_points = 0; });
  rejects([](SnIndoorOptions* o) { o->num_target_points = 0; });
  // The generators check too.
  SnIndoorOptions bad;
  bad.frames_per_view = 0;
  EXPECT_THROW(GenerateSnIndoorSample(Chair(), 0, 0, CompletionDifficulty::kEasy, kSeed, bad),
               InputError);
  EXPECT_NE(SnIndoorOptions().ToJson().find("\"noise_sigma\":0.005"), std::string::npos);
}

TEST(SnIndoor, GenerationTimePerSample) {
  // Reported, not asserted tightly (the machine is shared): the target is < 50 ms a sample on
  // one core for a mesh of a few thousand triangles. Each triangle of the chair is split in four.
  CadModel model = GenerateCadModel("chair", 3);
  model.mesh = SplitEveryTriangleInFour(model.mesh);
  SnIndoorOptions options;
  options.views_per_model = 8;
  const std::clock_t cpu_start = std::clock();
  const auto wall_start = std::chrono::steady_clock::now();
  const auto samples =
      GenerateSnIndoorModelSamples(model, 0, CompletionDifficulty::kMedium, kSeed, options);
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  const double cpu_s = static_cast<double>(std::clock() - cpu_start) / CLOCKS_PER_SEC;
  std::printf("SN-Indoor, %zu-face mesh: %.1f ms CPU, %.1f ms wall per sample\n",
              model.mesh.NumFaces(), 1000.0 * cpu_s / samples.size(),
              1000.0 * wall_s / samples.size());
  EXPECT_EQ(samples.size(), 8u);
  EXPECT_LT(1000.0 * cpu_s / samples.size(), 500.0);
}

}  // namespace
}  // namespace caoa
