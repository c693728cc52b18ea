#include "caoa/sim/synthetic_dataset.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <set>
#include <string>
#include <vector>

#include "caoa/geometry/knn.h"
#include "caoa/sim/cad_generator.h"
#include "caoa/sim/scanner.h"
#include "caoa/testing/testing.h"
#include "caoa/util/check.h"
#include "caoa/util/random.h"

namespace caoa {
namespace {

constexpr uint64_t kSeed = 77;

const CadModel& Chair() {
  static const CadModel model = GenerateCadModel("chair", 9);
  return model;
}

const CadModel& Lamp() {
  static const CadModel model = GenerateCadModel("lamp", 4);
  return model;
}

float MaxOf(const std::vector<float>& values) {
  return *std::max_element(values.begin(), values.end());
}

bool SamePoints(const Points& a, const Points& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), 12 * a.size()) == 0;
}

bool SameSamples(const CompletionSample& a, const CompletionSample& b) {
  return a.sample_id == b.sample_id && a.split == b.split && SamePoints(a.object, b.object) &&
         SamePoints(a.target, b.target);
}

// An axis-aligned square of half side `half` in the plane z = `z`, two triangles.
TriangleMesh SquareAtDepth(float half, float z) {
  TriangleMesh mesh;
  mesh.vertices = {{-half, -half, z}, {half, -half, z}, {half, half, z}, {-half, half, z}};
  mesh.faces = {{0, 1, 2}, {0, 2, 3}};
  return mesh;
}

// Pixel of a camera-frame point, rounded; false outside the image or behind the camera.
bool PixelOf(const PinholeCamera& camera, const Eigen::Vector3d& in_camera, int* u, int* v) {
  if (in_camera.z() <= 0.0) return false;
  *u = static_cast<int>(std::lround(camera.focal_px * in_camera.x() / in_camera.z() + camera.cx()));
  *v = static_cast<int>(std::lround(camera.focal_px * in_camera.y() / in_camera.z() + camera.cy()));
  return *u >= 0 && *v >= 0 && *u < camera.width && *v < camera.height;
}

// The smallest positive depth in the 3 x 3 pixels around (u, v); 0 when none has a hit.
float NearestDepthAround(const std::vector<float>& depth, const PinholeCamera& camera, int u,
                         int v) {
  float nearest = 0.0f;
  for (int dv = -1; dv <= 1; ++dv) {
    for (int du = -1; du <= 1; ++du) {
      const int nu = u + du, nv = v + dv;
      if (nu < 0 || nv < 0 || nu >= camera.width || nv >= camera.height) continue;
      const float d = depth[static_cast<size_t>(nv) * camera.width + nu];
      if (d > 0.0f && (nearest == 0.0f || d < nearest)) nearest = d;
    }
  }
  return nearest;
}

// ----------------------------------------------------------------------------------------------
// Shared pieces.

TEST(Synthetic, DifficultiesHaveNamesAndShares) {
  for (const CompletionDifficulty difficulty :
       {CompletionDifficulty::kEasy, CompletionDifficulty::kMedium, CompletionDifficulty::kHard}) {
    EXPECT_EQ(ParseDifficulty(DifficultyName(difficulty)), difficulty);
  }
  EXPECT_EQ(RemovedShare(CompletionDifficulty::kEasy), 0.25);
  EXPECT_EQ(RemovedShare(CompletionDifficulty::kMedium), 0.5);
  EXPECT_EQ(RemovedShare(CompletionDifficulty::kHard), 0.75);
  EXPECT_THROW(ParseDifficulty("median"), InputError);
}

TEST(Synthetic, SampleSeedsDifferPerKindModelAndView) {
  std::set<uint64_t> seeds;
  for (const DatasetKind kind : {DatasetKind::kSnIndoor, DatasetKind::kPcn,
                                 DatasetKind::kShapeNet55, DatasetKind::kShapeNet34}) {
    for (size_t model = 0; model < 4; ++model) {
      for (int view = 0; view < 4; ++view) {
        seeds.insert(SyntheticSampleSeed(1, kind, model, view));
      }
      seeds.insert(SyntheticTargetSeed(1, kind, model));
    }
  }
  EXPECT_EQ(seeds.size(), 4u * 4u * 5u);
  EXPECT_THROW(SyntheticSampleSeed(1, DatasetKind::kPcn, 0, kMaxViewsPerModel), Error);
  EXPECT_THROW(SyntheticSampleSeed(1, DatasetKind::kPcn, 0, -1), Error);
}

TEST(Synthetic, CameraLookAtLooksAtTheTargetUpright) {
  const Eigen::Vector3d eye(1.0, 0.7, -2.0);
  const Eigen::Vector3d target(0.1, 0.0, 0.2);
  const Eigen::Matrix4d pose = CameraLookAt(eye, target);
  const Eigen::Matrix3d rotation = pose.topLeftCorner<3, 3>();
  EXPECT_TRUE((rotation.transpose() * rotation).isIdentity(1e-12));
  EXPECT_NEAR(rotation.determinant(), 1.0, 1e-12);
  const Eigen::Vector3d target_in_camera = rotation.transpose() * (target - eye);
  EXPECT_NEAR(target_in_camera.x(), 0.0, 1e-12);
  EXPECT_NEAR(target_in_camera.y(), 0.0, 1e-12);
  EXPECT_GT(target_in_camera.z(), 0.0);
  // World +Y points up in the image (camera -Y); camera +X has no vertical component.
  EXPECT_LT((rotation.transpose() * Eigen::Vector3d::UnitY()).y(), 0.0);
  EXPECT_NEAR(rotation(1, 0), 0.0, 1e-12);
  // Looking straight down still gives a valid rotation.
  const Eigen::Matrix4d down = CameraLookAt({0.0, 2.0, 0.0}, {0.0, 0.0, 0.0});
  const Eigen::Matrix3d down_rotation = down.topLeftCorner<3, 3>();
  EXPECT_NEAR(down_rotation.determinant(), 1.0, 1e-12);
  EXPECT_THROW(CameraLookAt(eye, eye), Error);
}

TEST(Synthetic, BackProjectionIsTheInverseOfTheProjection) {
  PinholeCamera camera;
  camera.model_from_camera = CameraLookAt({0.3, 0.5, 1.5}, {0.0, 0.0, 0.0});
  std::vector<float> depth(camera.width * camera.height, 0.0f);
  depth[7 * camera.width + 11] = 1.25f;
  depth[100 * camera.width + 150] = 2.5f;
  const Points points = BackProjectDepth(depth, camera);
  ASSERT_EQ(points.size(), 2u);
  const Eigen::Matrix4d camera_from_model = camera.model_from_camera.inverse();
  const int expected_u[] = {11, 150}, expected_v[] = {7, 100};
  const float expected_depth[] = {1.25f, 2.5f};
  for (int i = 0; i < 2; ++i) {
    const Eigen::Vector3d in_camera =
        (camera_from_model * points[i].cast<double>().homogeneous()).head<3>();
    int u = -1, v = -1;
    ASSERT_TRUE(PixelOf(camera, in_camera, &u, &v));
    EXPECT_EQ(u, expected_u[i]);
    EXPECT_EQ(v, expected_v[i]);
    EXPECT_NEAR(in_camera.z(), expected_depth[i], 1e-5);
  }
  EXPECT_THROW(BackProjectDepth(std::vector<float>(5, 1.0f), camera), Error);
}

TEST(Synthetic, DepthCameraSeesOnlyTheFirstSurface) {
  // A small square in front of a large one: the rays through the small one stop there.
  TriangleMesh mesh = SquareAtDepth(1.0f, 2.0f);
  mesh.Append(SquareAtDepth(0.25f, 1.0f));
  PinholeCamera camera;  // At the origin, looking along +Z.
  const Points points = MeshDepthRenderer(mesh).Capture(camera);
  ASSERT_FALSE(points.empty());
  int on_front = 0, on_back = 0;
  for (const Vector3f& p : points) {
    if (std::abs(p.z() - 1.0f) < 1e-5f) {
      ++on_front;
    } else {
      ASSERT_NEAR(p.z(), 2.0f, 1e-5f);
      ++on_back;
      // Nothing of the back square is captured behind the front one (its shadow at z = 2 is
      // the square of half side 0.5).
      EXPECT_FALSE(std::abs(p.x()) < 0.49f && std::abs(p.y()) < 0.49f) << p.transpose();
    }
  }
  EXPECT_GT(on_front, 100);
  EXPECT_GT(on_back, 100);
  // Every pixel whose ray meets the mesh gives exactly one point.
  EXPECT_LE(points.size(), static_cast<size_t>(camera.width * camera.height));
}

TEST(Synthetic, PinholeCameraCheckRejectsBadCameras) {
  PinholeCamera camera;
  EXPECT_NO_THROW(camera.Check());
  camera.width = 0;
  EXPECT_THROW(camera.Check(), InputError);
  camera = PinholeCamera();
  camera.focal_px = 0.0;
  EXPECT_THROW(camera.Check(), InputError);
  const TriangleMesh empty;
  EXPECT_THROW(MeshDepthRenderer{empty}, Error);
}

// ----------------------------------------------------------------------------------------------
// PCN style.

TEST(Pcn, PartialsAreBackProjectedVisibleSurface) {
  const PcnOptions options;
  for (int view = 0; view < 3; ++view) {
    Eigen::Matrix4d model_from_camera;
    const CompletionSample sample =
        GeneratePcnSample(Chair(), 0, view, kSeed, options, &model_from_camera);
    ASSERT_GT(sample.object.size(), 300u);
    // On the surface: back-projected depth, no noise.
    EXPECT_LT(MaxOf(DistancesToSurface(Chair().mesh, sample.object)), 1e-4f);

    // Each point is the first hit of its own pixel's ray: one point per pixel, at the depth
    // that the camera renders there.
    PinholeCamera camera;
    camera.width = options.image_width;
    camera.height = options.image_height;
    camera.focal_px = options.focal_px;
    camera.model_from_camera = model_from_camera;
    const std::vector<float> depth = MeshDepthRenderer(Chair().mesh).RenderDepth(camera);
    const Eigen::Matrix4d camera_from_model = model_from_camera.inverse();
    std::vector<int> points_per_pixel(depth.size(), 0);
    for (const Vector3f& p : sample.object) {
      const Eigen::Vector3d in_camera =
          (camera_from_model * p.cast<double>().homogeneous()).head<3>();
      int u = -1, v = -1;
      ASSERT_TRUE(PixelOf(camera, in_camera, &u, &v));
      const size_t pixel = static_cast<size_t>(v) * camera.width + u;
      ++points_per_pixel[pixel];
      EXPECT_NEAR(in_camera.z(), depth[pixel], 1e-4);
    }
    EXPECT_EQ(*std::max_element(points_per_pixel.begin(), points_per_pixel.end()), 1);

    // A subset of the visible surface: no complete-surface point lies in front of what the
    // camera captured around its pixel (the 3 x 3 neighbourhood excuses points beside
    // silhouettes, whose own pixel's centre ray passes the edge).
    int in_front = 0, projected = 0;
    for (const Vector3f& p : sample.target) {
      const Eigen::Vector3d in_camera =
          (camera_from_model * p.cast<double>().homogeneous()).head<3>();
      int u = -1, v = -1;
      if (!PixelOf(camera, in_camera, &u, &v)) continue;
      const float nearest = NearestDepthAround(depth, camera, u, v);
      if (!(nearest > 0.0f)) continue;
      ++projected;
      if (in_camera.z() < nearest - 0.01) ++in_front;
    }
    ASSERT_GT(projected, 1000);
    EXPECT_LT(static_cast<double>(in_front) / projected, 0.002) << in_front << " of " << projected;
    // Partial: the back of the chair is missing.
    const std::vector<float> target_to_partial =
        NearestSquaredDistances(sample.target, sample.object);
    const auto far = std::count_if(target_to_partial.begin(), target_to_partial.end(),
                                   [](float d) { return d > 0.03f * 0.03f; });
    EXPECT_GT(static_cast<double>(far) / sample.target.size(), 0.2);
  }
}

TEST(Pcn, EightRandomViewsOnTheUnitSphereAndFullTargets) {
  const PcnOptions options;
  const std::vector<CompletionSample> samples = GeneratePcnModelSamples(Lamp(), 3, kSeed, options);
  ASSERT_EQ(samples.size(), 8u);
  std::set<std::string> ids;
  for (int view = 0; view < 8; ++view) {
    const CompletionSample& sample = samples[view];
    ids.insert(sample.sample_id);
    EXPECT_EQ(sample.kind, DatasetKind::kPcn);
    EXPECT_EQ(sample.target.size(), 16384u);
    EXPECT_TRUE(SamePoints(sample.target, samples[0].target));
    Eigen::Matrix4d pose;
    const CompletionSample alone = GeneratePcnSample(Lamp(), 3, view, kSeed, options, &pose);
    EXPECT_TRUE(SameSamples(alone, sample));
    const Eigen::Vector3d offset = pose.topRightCorner<3, 1>() - Lamp().bbox_center.cast<double>();
    EXPECT_NEAR(offset.norm(), 1.0, 1e-9);
    // Looking at the centre.
    EXPECT_NEAR(offset.normalized().dot(-pose.block<3, 1>(0, 2)), 1.0, 1e-9);
  }
  EXPECT_EQ(ids.size(), 8u);
  // A fixed input size on request.
  PcnOptions fixed = options;
  fixed.num_input_points = 2048;
  EXPECT_EQ(GeneratePcnSample(Lamp(), 3, 0, kSeed, fixed).object.size(), 2048u);
}

// ----------------------------------------------------------------------------------------------
// ShapeNet-55 / 34 style.

TEST(ShapeNet55, CropRemovesExactlyTheNearestShareAndKeeps2048) {
  const ShapeNetCropOptions options;
  for (const CompletionDifficulty difficulty :
       {CompletionDifficulty::kEasy, CompletionDifficulty::kMedium, CompletionDifficulty::kHard}) {
    Eigen::Vector3d viewpoint;
    const CompletionSample sample = GenerateShapeNetSample(DatasetKind::kShapeNet55, Chair(), 1, 2,
                                                           difficulty, kSeed, options, &viewpoint);
    ASSERT_EQ(sample.target.size(), 8192u);
    ASSERT_EQ(sample.object.size(), 2048u);
    EXPECT_NEAR((viewpoint - Chair().bbox_center.cast<double>()).norm(), 0.5, 1e-9);
    // Distances of the complete points to the viewpoint, sorted: the first k are removed.
    const Vector3f view = viewpoint.cast<float>();
    std::vector<float> sorted;
    for (const Vector3f& p : sample.target) sorted.push_back((p - view).squaredNorm());
    std::sort(sorted.begin(), sorted.end());
    const size_t removed = static_cast<size_t>(RemovedShare(difficulty) * 8192);
    const float first_kept = sorted[removed];
    // Every input point is a distinct complete point that was not among the nearest k.
    const KdTree target_tree(sample.target);
    std::set<int> used;
    for (const Vector3f& p : sample.object) {
      float squared = 1.0f;
      const int index = target_tree.Nearest(p, &squared);
      ASSERT_EQ(squared, 0.0f);
      EXPECT_TRUE(used.insert(index).second) << "repeated point";
      EXPECT_GE((p - view).squaredNorm(), first_kept) << DifficultyName(difficulty);
    }
    if (difficulty == CompletionDifficulty::kHard) {
      // 8,192 - 6,144 = 2,048 remain: the input is all of them.
      EXPECT_LT(sorted[removed - 1], first_kept);
    }
  }
}

TEST(ShapeNet55, FarthestPointSamplingSpreadsTheInput) {
  // Easy: 6,144 points remain and FPS keeps 2,048 evenly spread over them, so the kept points are
  // farther apart than a random subset's (whose closest pairs come from the uniform sampling).
  const ShapeNetCropOptions options;
  const CompletionSample sample = GenerateShapeNetSample(
      DatasetKind::kShapeNet55, Chair(), 0, 0, CompletionDifficulty::kEasy, kSeed, options);
  const KdTree tree(sample.object);
  double smallest_spacing = 1.0;
  for (const Vector3f& p : sample.object) {
    std::vector<float> squared;
    tree.KNearest(p, 2, &squared);
    smallest_spacing = std::min<double>(smallest_spacing, std::sqrt(squared[1]));
  }
  // Uniform 2,048-point subsets of a unit-diagonal chair have pairs closer than 1 mm.
  EXPECT_GT(smallest_spacing, 0.004);
}

TEST(ShapeNet34, SplitHasNoCategoryInBothSeenAndUnseen) {
  const std::vector<std::string>& unseen = ShapeNet34UnseenSynsets();
  EXPECT_EQ(unseen.size(), 21u);
  EXPECT_TRUE(std::is_sorted(unseen.begin(), unseen.end()));
  EXPECT_EQ(std::set<std::string>(unseen.begin(), unseen.end()).size(), 21u);

  std::vector<std::string> synsets;
  for (const CadCategory& category : AllCadCategories()) synsets.push_back(category.synset);
  synsets.push_back("03001627");  // A repeat.
  synsets.push_back("02691156");  // Airplane: in ShapeNet-55, seen.
  const ShapeNet34CategorySplit split = SplitShapeNet34Categories(synsets);
  std::set<std::string> seen(split.seen.begin(), split.seen.end());
  for (const std::string& synset : split.unseen) EXPECT_EQ(seen.count(synset), 0u) << synset;
  std::set<std::string> all(synsets.begin(), synsets.end());
  EXPECT_EQ(split.seen.size() + split.unseen.size(), all.size());
  for (const char* name : {"bag", "box", "printer", "washer"}) {
    EXPECT_TRUE(IsShapeNet34Unseen(FindCadCategory(name).synset)) << name;
  }
  for (const char* name : {"chair", "table", "sofa", "cabinet", "bookshelf", "bed", "lamp"}) {
    EXPECT_FALSE(IsShapeNet34Unseen(FindCadCategory(name).synset)) << name;
  }
  EXPECT_TRUE(IsShapeNet34Unseen("03938244"));  // Pillow.
}

TEST(ShapeNet34, UnseenCategoriesAreTestOnly) {
  ShapeNetCropOptions options;
  options.views_per_model = 1;
  std::vector<CadModel> models;
  for (uint64_t seed = 0; seed < 6; ++seed) {
    models.push_back(GenerateCadModel("printer", seed));
    models.push_back(GenerateCadModel("chair", seed));
  }
  models[1].split = "train";
  models[3].split = "test";
  const auto samples = GenerateShapeNetSamples(
      DatasetKind::kShapeNet34, models, CompletionDifficulty::kMedium, kSeed, Shard{}, options);
  ASSERT_EQ(samples.size(), models.size());
  for (size_t i = 0; i < models.size(); ++i) {
    EXPECT_EQ(samples[i].kind, DatasetKind::kShapeNet34);
    if (models[i].category == "printer") {
      EXPECT_EQ(samples[i].split, "test");
    } else {
      EXPECT_EQ(samples[i].split, models[i].split);
    }
  }
  // ShapeNet-55 keeps every model's own split.
  models[0].split = "train";
  EXPECT_EQ(GenerateShapeNetSample(DatasetKind::kShapeNet55, models[0], 0, 0,
                                   CompletionDifficulty::kEasy, kSeed, options)
                .split,
            "train");
  EXPECT_THROW(GenerateShapeNetSample(DatasetKind::kPcn, models[0], 0, 0,
                                      CompletionDifficulty::kEasy, kSeed, options),
               Error);
}

// ----------------------------------------------------------------------------------------------
// Determinism, sharding, options.

TEST(Synthetic, GeneratorsAreDeterministicAndIndependentOfSharding) {
  const std::vector<CadModel> models = {Chair(), Lamp(), GenerateCadModel("display", 1)};
  PcnOptions pcn;
  pcn.views_per_model = 2;
  ShapeNetCropOptions shapenet;
  shapenet.views_per_model = 2;
  const auto pcn_whole = GeneratePcnSamples(models, kSeed, Shard{0, 1}, pcn);
  const auto pcn_again = GeneratePcnSamples(models, kSeed, Shard{0, 1}, pcn);
  const auto pcn_shard = GeneratePcnSamples(models, kSeed, Shard{1, 3}, pcn);
  ASSERT_EQ(pcn_whole.size(), 6u);
  ASSERT_EQ(pcn_shard.size(), 2u);
  for (size_t i = 0; i < pcn_whole.size(); ++i)
    EXPECT_TRUE(SameSamples(pcn_whole[i], pcn_again[i]));
  EXPECT_TRUE(SameSamples(pcn_whole[2], pcn_shard[0]));
  EXPECT_TRUE(SameSamples(pcn_whole[3], pcn_shard[1]));
  EXPECT_FALSE(SamePoints(pcn_whole[0].object, pcn_whole[1].object));

  const auto sn_whole = GenerateShapeNetSamples(
      DatasetKind::kShapeNet55, models, CompletionDifficulty::kHard, kSeed, Shard{0, 1}, shapenet);
  const auto sn_shard = GenerateShapeNetSamples(
      DatasetKind::kShapeNet55, models, CompletionDifficulty::kHard, kSeed, Shard{2, 3}, shapenet);
  ASSERT_EQ(sn_shard.size(), 2u);
  EXPECT_TRUE(SameSamples(sn_whole[4], sn_shard[0]));
  EXPECT_TRUE(SameSamples(sn_whole[5], sn_shard[1]));
  const auto sn_other_seed =
      GenerateShapeNetSamples(DatasetKind::kShapeNet55, models, CompletionDifficulty::kHard,
                              kSeed + 1, Shard{2, 3}, shapenet);
  EXPECT_FALSE(SamePoints(sn_other_seed[0].object, sn_shard[0].object));
}

TEST(Synthetic, LibraryEntriesGiveTheSameSamplesAsTheLoadedModels) {
  ScopedTempDir dir;
  const std::vector<CadModel> models = {Chair(), Lamp()};
  WriteCadLibrary(dir.path(), models);
  const std::vector<CadLibraryEntry> entries = ListCadLibrary(dir.path());
  ASSERT_EQ(entries.size(), 2u);
  std::vector<CadModel> loaded;
  for (const CadLibraryEntry& entry : entries) loaded.push_back(LoadCadModel(entry));
  ShapeNetCropOptions options;
  options.views_per_model = 1;
  const auto from_entries = GenerateShapeNetSamples(
      DatasetKind::kShapeNet55, entries, CompletionDifficulty::kEasy, kSeed, Shard{1, 2}, options);
  const auto from_models = GenerateShapeNetSamples(
      DatasetKind::kShapeNet55, loaded, CompletionDifficulty::kEasy, kSeed, Shard{1, 2}, options);
  ASSERT_EQ(from_entries.size(), 1u);
  EXPECT_TRUE(SameSamples(from_entries[0], from_models[0]));
  EXPECT_EQ(from_entries[0].sample_id, entries[1].Key() + "/0");
}

TEST(Synthetic, OptionsCheckRejectsBadValues) {
  EXPECT_NO_THROW(PcnOptions().Check());
  EXPECT_NO_THROW(ShapeNetCropOptions().Check());
  const auto pcn_rejects = [](void (*mutate)(PcnOptions*)) {
    PcnOptions options;
    mutate(&options);
    EXPECT_THROW(options.Check(), InputError);
  };
  pcn_rejects([](PcnOptions* o) { o->views_per_model = 0; });
  pcn_rejects([](PcnOptions* o) { o->image_height = -3; });
  pcn_rejects([](PcnOptions* o) { o->focal_px = 0.0; });
  pcn_rejects([](PcnOptions* o) { o->camera_distance = 0.4; });
  pcn_rejects([](PcnOptions* o) { o->num_target_points = 0; });
  pcn_rejects([](PcnOptions* o) { o->num_input_points = -1; });
  const auto shapenet_rejects = [](void (*mutate)(ShapeNetCropOptions*)) {
    ShapeNetCropOptions options;
    mutate(&options);
    EXPECT_THROW(options.Check(), InputError);
  };
  shapenet_rejects([](ShapeNetCropOptions* o) { o->views_per_model = kMaxViewsPerModel + 1; });
  shapenet_rejects([](ShapeNetCropOptions* o) { o->num_complete_points = 3; });
  shapenet_rejects([](ShapeNetCropOptions* o) { o->num_input_points = 0; });
  shapenet_rejects([](ShapeNetCropOptions* o) { o->viewpoint_distance = -1.0; });
  PcnOptions bad;
  bad.views_per_model = 0;
  EXPECT_THROW(GeneratePcnModelSamples(Chair(), 0, kSeed, bad), InputError);
  EXPECT_NE(PcnOptions().ToJson().find("\"num_target_points\":16384"), std::string::npos);
  EXPECT_NE(ShapeNetCropOptions().ToJson().find("\"num_input_points\":2048"), std::string::npos);
}

}  // namespace
}  // namespace caoa
