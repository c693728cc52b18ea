#include "caoa/sim/scanner.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <iostream>
#include <map>
#include <numeric>

#include "caoa/geometry/knn.h"
#include "caoa/sim/scanner_internal.h"
#include "caoa/util/check.h"
#include "caoa/util/timer.h"

namespace caoa {
namespace {

using scanner_internal::SurfaceQuery;

constexpr double kPi = 3.14159265358979323846;

// ---------------------------------------------------------------------------------------------
// Test scenes built from boxes.

int AddInstance(const std::string& label, bool structure, SceneGeometry* scene) {
  scene->instance_labels.push_back(label);
  scene->instance_is_structure.push_back(structure);
  return static_cast<int>(scene->instance_labels.size()) - 1;
}

// A parallelogram corner, corner + u, corner + u + v, corner + v; its normal is u x v.
void AddQuad(const Vector3f& corner, const Vector3f& u, const Vector3f& v, int instance,
             const Vector3f& color, SceneGeometry* scene) {
  const int base = static_cast<int>(scene->mesh.NumVertices());
  scene->mesh.vertices.insert(scene->mesh.vertices.end(),
                              {corner, corner + u, corner + u + v, corner + v});
  scene->mesh.faces.emplace_back(base, base + 1, base + 2);
  scene->mesh.faces.emplace_back(base, base + 2, base + 3);
  for (int k = 0; k < 2; ++k) {
    scene->face_instance.push_back(instance);
    scene->face_color.push_back(color);
  }
}

// A closed box with outward-facing faces.
void AddBox(const Vector3f& min, const Vector3f& max, int instance, const Vector3f& color,
            SceneGeometry* scene) {
  const Vector3f size = max - min;
  const Vector3f x(size.x(), 0, 0), y(0, size.y(), 0), z(0, 0, size.z());
  AddQuad(min, y, x, instance, color, scene);                                  // Bottom, -z.
  AddQuad(Vector3f(min.x(), min.y(), max.z()), x, y, instance, color, scene);  // Top, +z.
  AddQuad(min, z, y, instance, color, scene);                                  // -x.
  AddQuad(Vector3f(max.x(), min.y(), min.z()), y, z, instance, color, scene);  // +x.
  AddQuad(min, x, z, instance, color, scene);                                  // -y.
  AddQuad(Vector3f(min.x(), max.y(), min.z()), z, x, instance, color, scene);  // +y.
}

// Floor, four walls and a ceiling of a room [0, size], all facing inwards.
struct BoxRoomInstances {
  int floor, wall_x0, wall_x1, wall_y0, wall_y1, ceiling;
};

BoxRoomInstances AddBoxRoom(const Vector3f& size, SceneGeometry* scene) {
  const Vector3f x(size.x(), 0, 0), y(0, size.y(), 0), z(0, 0, size.z());
  BoxRoomInstances ids;
  ids.floor = AddInstance("floor", true, scene);
  AddQuad(Vector3f::Zero(), x, y, ids.floor, Vector3f(0.6f, 0.5f, 0.4f), scene);
  ids.wall_x0 = AddInstance("wall", true, scene);
  AddQuad(Vector3f::Zero(), y, z, ids.wall_x0, Vector3f(0.9f, 0.9f, 0.85f), scene);
  ids.wall_x1 = AddInstance("wall", true, scene);
  AddQuad(x, z, y, ids.wall_x1, Vector3f(0.85f, 0.9f, 0.9f), scene);
  ids.wall_y0 = AddInstance("wall", true, scene);
  AddQuad(Vector3f::Zero(), z, x, ids.wall_y0, Vector3f(0.9f, 0.85f, 0.9f), scene);
  ids.wall_y1 = AddInstance("wall", true, scene);
  AddQuad(y, x, z, ids.wall_y1, Vector3f(0.8f, 0.85f, 0.8f), scene);
  ids.ceiling = AddInstance("ceiling", true, scene);
  AddQuad(z, y, x, ids.ceiling, Vector3f(0.95f, 0.95f, 0.95f), scene);
  scene->room_box.min = Vector3f::Zero();
  scene->room_box.max = size;
  return ids;
}

// A 4 m x 5 m room with a floating table (its underside never visible from above), a cabinet
// 8 cm in front of a wall (its back never visible) and a box on the floor.
struct TestRoom {
  SceneGeometry scene;
  BoxRoomInstances structure;
  int table = -1, cabinet = -1, box = -1;
  Aabb table_box, cabinet_box, box_box;
  Vector3f size = Vector3f(4.0f, 5.0f, 2.6f);
};

TestRoom MakeTestRoom() {
  TestRoom room;
  room.structure = AddBoxRoom(room.size, &room.scene);
  room.table = AddInstance("table", false, &room.scene);
  room.table_box = Aabb{Vector3f(1.6f, 2.2f, 0.45f), Vector3f(2.4f, 2.9f, 0.8f)};
  AddBox(room.table_box.min, room.table_box.max, room.table, Vector3f(0.55f, 0.35f, 0.2f),
         &room.scene);
  room.cabinet = AddInstance("cabinet", false, &room.scene);
  room.cabinet_box = Aabb{Vector3f(0.8f, 4.52f, 0.0f), Vector3f(1.8f, 4.92f, 1.2f)};
  AddBox(room.cabinet_box.min, room.cabinet_box.max, room.cabinet, Vector3f(0.2f, 0.3f, 0.6f),
         &room.scene);
  room.box = AddInstance("box", false, &room.scene);
  room.box_box = Aabb{Vector3f(2.8f, 1.0f, 0.0f), Vector3f(3.3f, 1.5f, 0.5f)};
  AddBox(room.box_box.min, room.box_box.max, room.box, Vector3f(0.7f, 0.1f, 0.1f), &room.scene);
  return room;
}

const TestRoom& SharedTestRoom() {
  static const TestRoom* room = new TestRoom(MakeTestRoom());
  return *room;
}

// Furniture as unions of boxes, for the timing room.
void AddTable(const Vector3f& min, const Vector3f& max, int instance, SceneGeometry* scene) {
  const Vector3f color(0.5f, 0.35f, 0.2f);
  const float top = 0.04f, leg = 0.05f;
  AddBox(Vector3f(min.x(), min.y(), max.z() - top), max, instance, color, scene);
  for (const float x : {min.x(), max.x() - leg}) {
    for (const float y : {min.y(), max.y() - leg}) {
      AddBox(Vector3f(x, y, min.z()), Vector3f(x + leg, y + leg, max.z() - top), instance, color,
             scene);
    }
  }
}

void AddChair(const Vector3f& corner, bool back_towards_plus_y, int instance,
              SceneGeometry* scene) {
  const Vector3f color(0.3f, 0.3f, 0.35f);
  AddTable(corner, corner + Vector3f(0.45f, 0.45f, 0.46f), instance, scene);
  const float back_y = back_towards_plus_y ? corner.y() + 0.4f : corner.y();
  AddBox(Vector3f(corner.x(), back_y, corner.z() + 0.46f),
         Vector3f(corner.x() + 0.45f, back_y + 0.05f, corner.z() + 0.9f), instance, color, scene);
}

// A 5 m x 6 m bedroom-office with ten objects (bed, desk, two chairs, wardrobe, bookshelf,
// nightstand, sofa, coffee table, trash bin).
SceneGeometry MakeTenObjectRoom() {
  SceneGeometry scene;
  AddBoxRoom(Vector3f(5.0f, 6.0f, 2.7f), &scene);
  AddBox({0.1f, 3.8f, 0.0f}, {1.7f, 5.9f, 0.55f}, AddInstance("bed", false, &scene),
         {0.8f, 0.8f, 0.9f}, &scene);
  AddBox({1.8f, 5.45f, 0.0f}, {2.3f, 5.9f, 0.5f}, AddInstance("nightstand", false, &scene),
         {0.5f, 0.4f, 0.3f}, &scene);
  AddTable({3.4f, 5.2f, 0.0f}, {4.9f, 5.9f, 0.75f}, AddInstance("desk", false, &scene), &scene);
  AddChair({3.9f, 4.6f, 0.0f}, false, AddInstance("office chair", false, &scene), &scene);
  AddBox({4.45f, 2.2f, 0.0f}, {4.9f, 3.2f, 1.9f}, AddInstance("bookshelf", false, &scene),
         {0.6f, 0.5f, 0.35f}, &scene);
  AddBox({0.1f, 0.1f, 0.0f}, {1.3f, 0.7f, 2.1f}, AddInstance("wardrobe", false, &scene),
         {0.7f, 0.7f, 0.65f}, &scene);
  AddBox({2.0f, 0.1f, 0.0f}, {4.0f, 0.95f, 0.8f}, AddInstance("couch", false, &scene),
         {0.3f, 0.4f, 0.5f}, &scene);
  AddTable({2.5f, 1.5f, 0.0f}, {3.5f, 2.1f, 0.45f}, AddInstance("coffee table", false, &scene),
           &scene);
  AddChair({1.0f, 2.5f, 0.0f}, true, AddInstance("chair", false, &scene), &scene);
  AddBox({4.5f, 4.5f, 0.0f}, {4.8f, 4.8f, 0.4f}, AddInstance("trash can", false, &scene),
         {0.2f, 0.6f, 0.2f}, &scene);
  return scene;
}

// ---------------------------------------------------------------------------------------------
// Helpers.

DepthNoiseOptions NoiseFree() { return DepthNoiseOptions::NoiseFree(); }

Eigen::Matrix4d CameraAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target) {
  return scanner_internal::LookAt(eye, target);
}

// Points on a rectangle spanned from `corner` by u and v, on a regular grid.
Points GridOnRectangle(const Vector3f& corner, const Vector3f& u, const Vector3f& v, int steps) {
  Points points;
  for (int i = 0; i <= steps; ++i) {
    for (int j = 0; j <= steps; ++j) {
      points.push_back(corner + (static_cast<float>(i) / steps) * u +
                       (static_cast<float>(j) / steps) * v);
    }
  }
  return points;
}

double ShareBelow(const std::vector<float>& values, float limit) {
  const auto count =
      std::count_if(values.begin(), values.end(), [&](float d) { return d < limit; });
  return values.empty() ? 0.0 : static_cast<double>(count) / values.size();
}

// ---------------------------------------------------------------------------------------------
// Options.

TEST(ScannerOptions, DefaultsAreValid) {
  EXPECT_NO_THROW(ScanOptions().Check());
  EXPECT_NO_THROW(DepthNoiseOptions().Check());
  EXPECT_NO_THROW(DepthIntrinsics().Check());
  EXPECT_NO_THROW(NoiseFree().Check());
}

TEST(ScannerOptions, RejectsNonsense) {
  auto expect_rejected = [](auto mutate) {
    ScanOptions options;
    mutate(&options);
    EXPECT_THROW(options.Check(), InputError);
  };
  expect_rejected([](ScanOptions* o) { o->noise.min_range_m = -0.1; });
  expect_rejected([](ScanOptions* o) { o->noise.max_range_m = 0.2; });  // Below min_range_m.
  expect_rejected([](ScanOptions* o) { o->noise.axial_sigma_at_1m = -1.0; });
  expect_rejected([](ScanOptions* o) { o->noise.grazing_dropout_deg = 120.0; });
  expect_rejected([](ScanOptions* o) { o->noise.random_dropout = 1.5; });
  expect_rejected([](ScanOptions* o) { o->noise.dark_patch_probability = -0.2; });
  expect_rejected([](ScanOptions* o) { o->noise.edge_dropout_px = std::nan(""); });
  expect_rejected([](ScanOptions* o) { o->num_frames = 0; });
  expect_rejected([](ScanOptions* o) { o->camera_height_min_m = -1.0; });
  expect_rejected([](ScanOptions* o) { o->camera_height_max_m = 0.5; });  // Below the minimum.
  expect_rejected([](ScanOptions* o) { o->pose_drift_m = -0.01; });
  expect_rejected([](ScanOptions* o) { o->tsdf_voxel_m = 0.0; });
  expect_rejected([](ScanOptions* o) { o->tsdf_truncation_m = 0.01; });  // Below the voxel.
  expect_rejected([](ScanOptions* o) { o->output_vertex_spacing_m = -0.02; });
  expect_rejected([](ScanOptions* o) { o->frame_stride_px = 0; });
  expect_rejected([](ScanOptions* o) { o->intrinsics.fx = 0.0; });
  expect_rejected([](ScanOptions* o) { o->intrinsics.width = -640; });
  expect_rejected([](ScanOptions* o) { o->segment_min_vertices = 0; });
}

TEST(ScannerOptions, RejectsBrokenScenes) {
  SceneGeometry scene = MakeTestRoom().scene;
  EXPECT_NO_THROW(scene.Check());
  SceneGeometry bad_instance = scene;
  bad_instance.face_instance[3] = 99;
  EXPECT_THROW(bad_instance.Check(), Error);
  SceneGeometry missing_colors = scene;
  missing_colors.face_color.pop_back();
  EXPECT_THROW(missing_colors.Check(), Error);
  SceneGeometry no_room = scene;
  no_room.room_box = Aabb();
  EXPECT_THROW(no_room.Check(), Error);
  Rng rng(1);
  EXPECT_THROW(ScanScene(bad_instance, ScanOptions(), &rng), Error);
}

// ---------------------------------------------------------------------------------------------
// Depth frames.

TEST(ScannerDepth, WallAtKnownDistanceIsExactWithoutNoise) {
  const TestRoom& room = SharedTestRoom();
  // Facing the wall x = 4 from 2.2 m; every pixel sees that wall.
  const Eigen::Matrix4d pose = CameraAt({1.8, 2.5, 1.3}, {4.0, 2.5, 1.3});
  Rng rng(3);
  std::vector<int> instances;
  const DepthIntrinsics intrinsics;
  const std::vector<float> depth =
      RenderDepthFrame(room.scene, pose, intrinsics, NoiseFree(), &rng, &instances);
  ASSERT_EQ(depth.size(), 640u * 480u);
  ASSERT_EQ(instances.size(), depth.size());
  for (size_t i = 0; i < depth.size(); ++i) {
    ASSERT_NEAR(depth[i], 2.2f, 1e-4f) << "pixel " << i;
    ASSERT_EQ(instances[i], room.structure.wall_x1);
  }
}

TEST(ScannerDepth, FloorSeenFromAboveHasConstantDepth) {
  const TestRoom& room = SharedTestRoom();
  // Looking straight down from 1 m at a clear patch of floor: the floor is orthogonal to the
  // optical axis, so every pixel has depth 1 (depth is z along the axis, not ray length).
  const Eigen::Matrix4d pose = CameraAt({1.0, 1.2, 1.0}, {1.0, 1.2001, 0.0});
  Rng rng(4);
  std::vector<int> instances;
  const std::vector<float> depth =
      RenderDepthFrame(room.scene, pose, DepthIntrinsics(), NoiseFree(), &rng, &instances);
  for (size_t i = 0; i < depth.size(); ++i) {
    ASSERT_NEAR(depth[i], 1.0f, 1e-4f) << "pixel " << i;
    ASSERT_EQ(instances[i], room.structure.floor);
  }
}

TEST(ScannerDepth, NoiseGrowsAsExpected) {
  const TestRoom& room = SharedTestRoom();
  DepthNoiseOptions noise;  // Defaults, but no holes from dark patches.
  noise.dark_patch_probability = 0.0;
  const double distance = 2.3;
  const Eigen::Matrix4d pose = CameraAt({4.0 - distance, 2.5, 1.3}, {4.0, 2.5, 1.3});
  Rng rng(5);
  const std::vector<float> depth =
      RenderDepthFrame(room.scene, pose, DepthIntrinsics(), noise, &rng);
  double sum = 0.0, sum_squares = 0.0;
  int valid = 0;
  for (const float d : depth) {
    if (d <= 0.0f) continue;
    sum += d - distance;
    sum_squares += (d - distance) * (d - distance);
    ++valid;
  }
  const double valid_share = static_cast<double>(valid) / depth.size();
  EXPECT_NEAR(valid_share, 1.0 - noise.random_dropout, 0.004);
  const double mean = sum / valid;
  const double stddev = std::sqrt(sum_squares / valid - mean * mean);
  const double expected = noise.axial_sigma_base + noise.axial_sigma_at_1m * distance * distance;
  EXPECT_NEAR(mean, 0.0, 0.1 * expected);
  EXPECT_GT(stddev, 0.8 * expected);
  EXPECT_LT(stddev, 1.5 * expected);
}

TEST(ScannerDepth, DisparityQuantisation) {
  const TestRoom& room = SharedTestRoom();
  DepthNoiseOptions noise = NoiseFree();
  noise.quantisation_m_at_1m = 0.001;
  const Eigen::Matrix4d pose = CameraAt({1.7, 2.5, 1.3}, {4.0, 2.5, 1.3});
  Rng rng(6);
  const std::vector<float> depth =
      RenderDepthFrame(room.scene, pose, DepthIntrinsics(), noise, &rng);
  // 1 / (2.3 m * 0.001) = 434.8 disparity steps, rounded to 435.
  const float expected = static_cast<float>(1.0 / (435 * 0.001));
  for (const float d : depth) ASSERT_NEAR(d, expected, 2e-5f);
}

TEST(ScannerDepth, RangeLimitsDropPixels) {
  const TestRoom& room = SharedTestRoom();
  // Looking along the room (y) with the floor in view: depths from ~1 m to 4.6 m.
  const Eigen::Matrix4d pose = CameraAt({2.0, 0.4, 1.3}, {2.0, 5.0, 0.0});
  Rng rng(7);
  std::vector<int> clean_instances;
  const std::vector<float> clean =
      RenderDepthFrame(room.scene, pose, DepthIntrinsics(), NoiseFree(), &rng, &clean_instances);
  DepthNoiseOptions limited = NoiseFree();
  limited.min_range_m = 2.0;
  limited.max_range_m = 4.0;
  std::vector<int> instances;
  const std::vector<float> depth =
      RenderDepthFrame(room.scene, pose, DepthIntrinsics(), limited, &rng, &instances);
  int too_far = 0, too_near = 0, in_range = 0;
  for (size_t i = 0; i < depth.size(); ++i) {
    if (clean[i] > 4.0f) {
      ++too_far;
      EXPECT_EQ(depth[i], 0.0f);
      EXPECT_EQ(instances[i], -1);
    } else if (clean[i] < 2.0f) {
      ++too_near;
      EXPECT_EQ(depth[i], 0.0f);
    } else {
      ++in_range;
      EXPECT_EQ(depth[i], clean[i]);
      EXPECT_EQ(instances[i], clean_instances[i]);
    }
  }
  EXPECT_GT(too_far, 10000);
  EXPECT_GT(too_near, 1000);
  EXPECT_GT(in_range, 10000);
}

TEST(ScannerDepth, NearWallIsBelowMinimumRange) {
  const TestRoom& room = SharedTestRoom();
  const Eigen::Matrix4d pose = CameraAt({3.7, 2.5, 1.3}, {4.0, 2.5, 1.3});  // 0.3 m away.
  Rng rng(8);
  const std::vector<float> depth =
      RenderDepthFrame(room.scene, pose, DepthIntrinsics(), DepthNoiseOptions(), &rng);
  EXPECT_TRUE(std::all_of(depth.begin(), depth.end(), [](float d) { return d == 0.0f; }));
}

TEST(ScannerDepth, GrazingAnglesDropOut) {
  const TestRoom& room = SharedTestRoom();
  // Low over the floor, looking level: the floor is seen at grazing angles near the horizon.
  const Eigen::Matrix4d pose = CameraAt({0.5, 1.0, 0.3}, {4.0, 1.0, 0.3});
  const DepthIntrinsics intrinsics;
  Rng rng(9);
  std::vector<int> clean_instances;
  const std::vector<float> clean =
      RenderDepthFrame(room.scene, pose, intrinsics, NoiseFree(), &rng, &clean_instances);
  DepthNoiseOptions grazing = NoiseFree();
  grazing.grazing_dropout_deg = 78.0;
  const std::vector<float> depth = RenderDepthFrame(room.scene, pose, intrinsics, grazing, &rng);
  const Eigen::Matrix3d rotation = pose.topLeftCorner<3, 3>();
  int dropped = 0, kept = 0;
  for (int v = 0; v < intrinsics.height; ++v) {
    for (int u = 0; u < intrinsics.width; ++u) {
      const size_t i = static_cast<size_t>(v) * intrinsics.width + u;
      if (clean_instances[i] != room.structure.floor) continue;
      const Eigen::Vector3d ray =
          rotation * Eigen::Vector3d((u - intrinsics.cx) / intrinsics.fx,
                                     (v - intrinsics.cy) / intrinsics.fy, 1);
      const double angle = std::acos(std::abs(ray.normalized().z())) * 180.0 / kPi;
      if (angle > 78.2) {
        ++dropped;
        EXPECT_EQ(depth[i], 0.0f) << "angle " << angle;
      } else if (angle < 77.8) {
        ++kept;
        EXPECT_GT(depth[i], 0.0f) << "angle " << angle;
      }
    }
  }
  EXPECT_GT(dropped, 5000);
  EXPECT_GT(kept, 5000);
}

TEST(ScannerDepth, EdgeMaskCoversPixelsNearDiscontinuities) {
  const int width = 20, height = 4;
  std::vector<float> depth(width * height);
  for (int v = 0; v < height; ++v) {
    for (int u = 0; u < width; ++u) {
      // A slanted plane (1 cm per pixel, no discontinuity) stepping back by 1 m at u = 10.
      depth[v * width + u] = 1.0f + 0.01f * u + (u >= 10 ? 1.0f : 0.0f);
    }
  }
  auto masked_columns = [&](double radius) {
    const std::vector<uint8_t> mask = scanner_internal::DepthEdgeMask(depth, width, height, radius);
    std::vector<int> columns;
    for (int u = 0; u < width; ++u) {
      for (int v = 0; v < height; ++v) EXPECT_EQ(mask[v * width + u], mask[u]);
      if (mask[u]) columns.push_back(u);
    }
    return columns;
  };
  EXPECT_TRUE(masked_columns(0.0).empty());
  EXPECT_EQ(masked_columns(0.5), (std::vector<int>{9, 10}));
  EXPECT_EQ(masked_columns(1.5), (std::vector<int>{8, 9, 10, 11}));
  EXPECT_EQ(masked_columns(2.5), (std::vector<int>{7, 8, 9, 10, 11, 12}));
  // A hit next to a miss is an edge too.
  std::fill(depth.begin(), depth.end(), 2.0f);
  depth[2 * width + 5] = 0.0f;
  const std::vector<uint8_t> mask = scanner_internal::DepthEdgeMask(depth, width, height, 0.5);
  EXPECT_EQ(mask[2 * width + 4], 1);
  EXPECT_EQ(mask[1 * width + 5], 1);
  EXPECT_EQ(mask[0 * width + 5], 0);
}

TEST(ScannerDepth, EdgesDropOutInFrames) {
  const TestRoom& room = SharedTestRoom();
  // The box (0.5 m) in front of the wall y = 0.
  const Eigen::Matrix4d pose = CameraAt({3.05, 2.8, 1.2}, {3.05, 1.25, 0.25});
  const DepthIntrinsics intrinsics;
  Rng rng(10);
  const std::vector<float> clean =
      RenderDepthFrame(room.scene, pose, intrinsics, NoiseFree(), &rng);
  DepthNoiseOptions edges = NoiseFree();
  edges.edge_dropout_px = 1.5;
  const std::vector<float> depth = RenderDepthFrame(room.scene, pose, intrinsics, edges, &rng);
  const std::vector<uint8_t> expected =
      scanner_internal::DepthEdgeMask(clean, intrinsics.width, intrinsics.height, 1.5);
  const auto num_edge = std::count(expected.begin(), expected.end(), 1);
  EXPECT_GT(num_edge, 1000);
  for (size_t i = 0; i < depth.size(); ++i) {
    ASSERT_EQ(depth[i] == 0.0f, expected[i] == 1 || clean[i] == 0.0f) << "pixel " << i;
  }
}

TEST(ScannerDepth, DarkPatchesAreFixedRegions) {
  const TestRoom& room = SharedTestRoom();
  DepthNoiseOptions noise;
  noise.dark_patch_probability = 1.0;
  Rng rng(11);
  const std::vector<scanner_internal::DarkPatch> patches =
      scanner_internal::DrawDarkPatches(room.scene, noise, &rng);
  ASSERT_EQ(patches.size(), room.scene.instance_labels.size());
  for (const auto& patch : patches) {
    EXPECT_GE(patch.radius_m, 0.08f);
    EXPECT_LE(patch.radius_m, 0.9f);
    EXPECT_TRUE(scanner_internal::LostToDarkPatch(patches, patch.instance, patch.center, 1.0));
    EXPECT_FALSE(scanner_internal::LostToDarkPatch(patches, patch.instance, patch.center, 0.0));
    const Vector3f outside = patch.center + Vector3f(patch.radius_m + 0.01f, 0, 0);
    EXPECT_FALSE(scanner_internal::LostToDarkPatch(patches, patch.instance, outside, 1.0));
  }
  // With dropout 0.6 about 60% of a patch's surface is lost, always the same part.
  const auto& patch = patches[room.structure.floor];
  int lost = 0, total = 0;
  for (float dx = -0.5f; dx <= 0.5f; dx += 0.01f) {
    for (float dy = -0.5f; dy <= 0.5f; dy += 0.01f) {
      const Vector3f point = patch.center + patch.radius_m * Vector3f(dx, dy, 0.0f);
      if ((point - patch.center).norm() > patch.radius_m) continue;
      const bool first = scanner_internal::LostToDarkPatch(patches, patch.instance, point, 0.6);
      EXPECT_EQ(first, scanner_internal::LostToDarkPatch(patches, patch.instance, point, 0.6));
      lost += first;
      ++total;
    }
  }
  EXPECT_GT(static_cast<double>(lost) / total, 0.3);
  EXPECT_LT(static_cast<double>(lost) / total, 0.9);
  noise.dark_patch_probability = 0.0;
  EXPECT_TRUE(scanner_internal::DrawDarkPatches(room.scene, noise, &rng).empty());
}

TEST(ScannerDepth, SameSeedSameFrame) {
  const TestRoom& room = SharedTestRoom();
  const Eigen::Matrix4d pose = CameraAt({0.6, 0.6, 1.4}, {2.0, 2.5, 0.5});
  Rng rng_a(12), rng_b(12), rng_c(13);
  const std::vector<float> a =
      RenderDepthFrame(room.scene, pose, DepthIntrinsics(), DepthNoiseOptions(), &rng_a);
  const std::vector<float> b =
      RenderDepthFrame(room.scene, pose, DepthIntrinsics(), DepthNoiseOptions(), &rng_b);
  const std::vector<float> c =
      RenderDepthFrame(room.scene, pose, DepthIntrinsics(), DepthNoiseOptions(), &rng_c);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
}

// ---------------------------------------------------------------------------------------------
// The camera walk.

TEST(ScannerTrajectory, LookAtFollowsOpenCvAxes) {
  const Eigen::Matrix4d pose = CameraAt({0, 0, 1}, {1, 0, 1});
  const Eigen::Matrix3d r = pose.topLeftCorner<3, 3>();
  EXPECT_TRUE(r.col(2).isApprox(Eigen::Vector3d::UnitX()));   // Forward.
  EXPECT_TRUE(r.col(0).isApprox(-Eigen::Vector3d::UnitY()));  // Right.
  EXPECT_TRUE(r.col(1).isApprox(-Eigen::Vector3d::UnitZ()));  // Down.
  EXPECT_NEAR(r.determinant(), 1.0, 1e-12);
}

TEST(ScannerTrajectory, HandHeldViewsInsideTheRoom) {
  const TestRoom& room = SharedTestRoom();
  ScanOptions options;
  SurfaceQuery surfaces(room.scene.mesh);
  Rng rng(14);
  const std::vector<Eigen::Matrix4d> poses =
      scanner_internal::PlanCameraTrajectory(room.scene, options, &surfaces, &rng);
  EXPECT_EQ(poses.size(), static_cast<size_t>(options.num_frames));
  Aabb eyes;
  double min_pitch = 0.0, max_pitch = -1.0;
  for (const Eigen::Matrix4d& pose : poses) {
    const Eigen::Vector3d eye = pose.topRightCorner<3, 1>();
    eyes.Extend(eye.cast<float>());
    EXPECT_TRUE(room.scene.room_box.Contains(eye.cast<float>()));
    EXPECT_GE(eye.z(), options.camera_height_min_m - 1e-9);
    EXPECT_LE(eye.z(), options.camera_height_max_m + 1e-9);
    EXPECT_FALSE(room.table_box.GrownBy(0.4f).Contains(eye.cast<float>()));
    const Eigen::Matrix3d r = pose.topLeftCorner<3, 3>();
    EXPECT_TRUE((r.transpose() * r).isIdentity(1e-9));
    min_pitch = std::min(min_pitch, r.col(2).z());
    max_pitch = std::max(max_pitch, r.col(2).z());
  }
  // The walk spans the room and the views pitch from level to steeply down.
  EXPECT_GT(eyes.Extent().x(), 1.0f);
  EXPECT_GT(eyes.Extent().y(), 1.5f);
  EXPECT_LT(min_pitch, -0.6);
  EXPECT_GT(max_pitch, -0.2);
}

TEST(ScannerTrajectory, DriftIsSmallAndAccumulates) {
  std::vector<Eigen::Matrix4d> poses(60, Eigen::Matrix4d::Identity());
  ScanOptions options;
  Rng rng(15);
  const std::vector<Eigen::Matrix4d> drifted =
      scanner_internal::ApplyPoseDrift(poses, options, &rng);
  ASSERT_EQ(drifted.size(), poses.size());
  EXPECT_TRUE(drifted[0].isApprox(poses[0]));
  double max_offset = 0.0;
  for (const Eigen::Matrix4d& pose : drifted) {
    max_offset = std::max(max_offset, pose.topRightCorner<3, 1>().norm());
    const Eigen::Matrix3d r = pose.topLeftCorner<3, 3>();
    EXPECT_TRUE((r.transpose() * r).isIdentity(1e-9));
  }
  EXPECT_GT(max_offset, options.pose_drift_m);       // It accumulates over several frames ...
  EXPECT_LT(max_offset, 10 * options.pose_drift_m);  // ... but loop closure bounds it.
  options.pose_drift_m = 0.0;
  options.pose_drift_deg = 0.0;
  const std::vector<Eigen::Matrix4d> exact = scanner_internal::ApplyPoseDrift(poses, options, &rng);
  for (size_t k = 0; k < poses.size(); ++k) EXPECT_TRUE(exact[k].isApprox(poses[k]));
}

// ---------------------------------------------------------------------------------------------
// Segmentation.

TEST(ScannerSegmentation, SplitsAtCreasesAndRespectsInstances) {
  // A folded strip: a flat floor grid and a vertical wall grid sharing an edge.
  TriangleMesh mesh;
  const int n = 12;
  auto index = [&](int i, int j) { return i * (n + 1) + j; };
  for (int i = 0; i <= n; ++i) {
    for (int j = 0; j <= n; ++j) {
      // Rows 0..n/2 on the floor (z = 0), the rest up the wall (y = 0.5).
      const float y = std::min(i, n / 2) * 0.05f;
      const float z = std::max(0, i - n / 2) * 0.05f;
      mesh.vertices.emplace_back(j * 0.05f, y, z);
    }
  }
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      mesh.faces.emplace_back(index(i, j), index(i, j + 1), index(i + 1, j + 1));
      mesh.faces.emplace_back(index(i, j), index(i + 1, j + 1), index(i + 1, j));
    }
  }
  const std::vector<int> segments = SegmentMesh(mesh, {}, 0.01, 5);
  ASSERT_EQ(segments.size(), mesh.NumVertices());
  // The two planes are different segments; each plane's interior is one segment.
  EXPECT_EQ(segments[index(1, 1)], segments[index(4, 10)]);
  EXPECT_EQ(segments[index(8, 1)], segments[index(11, 10)]);
  EXPECT_NE(segments[index(1, 1)], segments[index(11, 10)]);
  // Instance labels split even a flat plane, and no segment spans two labels.
  std::vector<int> instance(mesh.NumVertices());
  for (int i = 0; i <= n; ++i) {
    for (int j = 0; j <= n; ++j) instance[index(i, j)] = j < 4 ? 1 : (i < 3 ? -1 : 2);
  }
  const std::vector<int> labelled = SegmentMesh(mesh, instance, 0.01, 5);
  std::map<int, int> instance_of_segment;
  for (size_t v = 0; v < labelled.size(); ++v) {
    EXPECT_GE(labelled[v], 0);
    const auto [it, inserted] = instance_of_segment.emplace(labelled[v], instance[v]);
    EXPECT_EQ(it->second, instance[v]) << "segment " << labelled[v] << " straddles instances";
  }
  EXPECT_THROW(SegmentMesh(mesh, std::vector<int>(3, 0), 0.01, 5), Error);
}

TEST(ScannerSegmentation, SmallSegmentsAreMerged) {
  // A bumpy grid: without the size pass, a tiny threshold leaves many small segments.
  TriangleMesh mesh;
  const int n = 30;
  Rng rng(16);
  for (int i = 0; i <= n; ++i) {
    for (int j = 0; j <= n; ++j) {
      mesh.vertices.emplace_back(i * 0.02f, j * 0.02f, static_cast<float>(rng.Uniform(0, 0.01)));
    }
  }
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      const int a = i * (n + 1) + j;
      mesh.faces.emplace_back(a, a + n + 1, a + n + 2);
      mesh.faces.emplace_back(a, a + n + 2, a + 1);
    }
  }
  const std::vector<int> segments = SegmentMesh(mesh, {}, 1e-6, 20);
  std::map<int, int> sizes;
  for (const int s : segments) ++sizes[s];
  EXPECT_GT(sizes.size(), 1u);
  for (const auto& [segment, size] : sizes) EXPECT_GE(size, 20);
}

// ---------------------------------------------------------------------------------------------
// Whole scans.

ScanOptions SharedScanOptions() { return ScanOptions(); }

const SimulatedScan& SharedScan() {
  static const SimulatedScan* scan = [] {
    Rng rng(2024);
    Timer timer;
    auto* result = new SimulatedScan(ScanScene(SharedTestRoom().scene, SharedScanOptions(), &rng));
    std::cout << "[ scanner ] test room scan: " << timer.ElapsedSeconds() << " s, "
              << result->mesh.NumVertices() << " vertices, " << result->mesh.NumFaces()
              << " faces\n";
    return result;
  }();
  return *scan;
}

TEST(ScanScene, ProducesAValidColouredMesh) {
  const SimulatedScan& scan = SharedScan();
  ASSERT_FALSE(scan.mesh.empty());
  EXPECT_NO_THROW(scan.mesh.Check());
  ASSERT_EQ(scan.mesh.vertex_colors.size(), scan.mesh.NumVertices());
  ASSERT_EQ(scan.vertex_instance.size(), scan.mesh.NumVertices());
  ASSERT_EQ(scan.seg_indices.size(), scan.mesh.NumVertices());
  EXPECT_EQ(scan.camera_poses.size(), scan.true_camera_poses.size());
  EXPECT_EQ(scan.camera_poses.size(), static_cast<size_t>(SharedScanOptions().num_frames));
  for (const Vector3f& color : scan.mesh.vertex_colors) {
    ASSERT_TRUE((color.array() >= 0.0f).all() && (color.array() <= 1.0f).all());
  }
  // Vertex colours follow the ground truth: the red box's vertices are red.
  const TestRoom& room = SharedTestRoom();
  Vector3f box_color = Vector3f::Zero();
  int box_vertices = 0;
  for (size_t v = 0; v < scan.mesh.NumVertices(); ++v) {
    if (scan.vertex_instance[v] != room.box) continue;
    box_color += scan.mesh.vertex_colors[v];
    ++box_vertices;
  }
  ASSERT_GT(box_vertices, 20);
  box_color /= box_vertices;
  EXPECT_GT(box_color.x(), 0.45f);
  EXPECT_LT(box_color.y(), 0.2f);
  EXPECT_LT(box_color.z(), 0.2f);
}

TEST(ScanScene, VerticesLieOnTheGroundTruth) {
  const SimulatedScan& scan = SharedScan();
  SurfaceQuery ground_truth(SharedTestRoom().scene.mesh);
  const std::vector<float> distance = ground_truth.Closest(scan.mesh.vertices).distance;
  const double mean = std::accumulate(distance.begin(), distance.end(), 0.0) / distance.size();
  EXPECT_LT(mean, 0.02);
  EXPECT_GT(ShareBelow(distance, 0.04f), 0.95);
}

TEST(ScanScene, VertexDensityLikeScanNet) {
  const SimulatedScan& scan = SharedScan();
  const KdTree tree(scan.mesh.vertices);
  double sum = 0.0;
  for (const Vector3f& v : scan.mesh.vertices) {
    std::vector<float> squared;
    tree.KNearest(v, 2, &squared);
    sum += std::sqrt(squared[1]);
  }
  const double mean_spacing = sum / scan.mesh.NumVertices();
  const double target = SharedScanOptions().output_vertex_spacing_m;
  std::cout << "[ scanner ] mean nearest-vertex spacing " << mean_spacing << " m (target " << target
            << ")\n";
  EXPECT_GT(mean_spacing, 0.7 * target);
  EXPECT_LT(mean_spacing, 1.4 * target);
}

TEST(ScanScene, VertexInstancesMatchTheGeometry) {
  const TestRoom& room = SharedTestRoom();
  const SimulatedScan& scan = SharedScan();
  // Vertices whose instance is clear from where they are.
  auto expected_instance = [&](const Vector3f& p) {
    const bool inner_xy = p.x() > 0.15f && p.x() < room.size.x() - 0.15f && p.y() > 0.15f &&
                          p.y() < room.size.y() - 0.15f;
    const std::pair<const Aabb*, int> objects[] = {{&room.table_box, room.table},
                                                   {&room.cabinet_box, room.cabinet},
                                                   {&room.box_box, room.box}};
    for (const auto& [box, instance] : objects) {
      if (box->GrownBy(0.2f).Contains(Vector3f(p.x(), p.y(), box->Center().z()))) {
        if (box->GrownBy(0.02f).Contains(p) && p.z() > 0.1f && p.y() < 4.85f) return instance;
        return -2;  // Near an object: not clear.
      }
    }
    if (inner_xy && p.z() < 0.04f) return room.structure.floor;
    if (p.x() > room.size.x() - 0.04f && p.z() > 0.15f && p.z() < 2.4f) {
      return room.structure.wall_x1;
    }
    if (p.y() < 0.04f && p.z() > 0.15f && p.z() < 2.4f) return room.structure.wall_y0;
    return -2;
  };
  std::map<int, int> checked, agreed;
  for (size_t v = 0; v < scan.mesh.NumVertices(); ++v) {
    const int expected = expected_instance(scan.mesh.vertices[v]);
    if (expected == -2) continue;
    ++checked[expected];
    if (scan.vertex_instance[v] == expected) ++agreed[expected];
  }
  for (const int instance : {room.structure.floor, room.structure.wall_x1, room.structure.wall_y0,
                             room.table, room.cabinet, room.box}) {
    ASSERT_GT(checked[instance], 10) << "instance " << instance;
    EXPECT_GT(static_cast<double>(agreed[instance]) / checked[instance], 0.95)
        << "instance " << room.scene.instance_labels[instance];
  }
}

TEST(ScanScene, UnobservedSurfacesStayMissing) {
  const TestRoom& room = SharedTestRoom();
  const SimulatedScan& scan = SharedScan();
  SurfaceQuery reconstruction(scan.mesh);
  auto covered_share = [&](const Points& samples) {
    return ShareBelow(reconstruction.Closest(samples).distance, 0.025f);
  };
  const Aabb& table = room.table_box;
  const Aabb& cabinet = room.cabinet_box;
  const float inset = 0.06f;  // Away from the edges, where the fused surface rounds off.
  const Points table_top =
      GridOnRectangle(Vector3f(table.min.x() + inset, table.min.y() + inset, table.max.z()),
                      Vector3f(table.Extent().x() - 2 * inset, 0, 0),
                      Vector3f(0, table.Extent().y() - 2 * inset, 0), 20);
  Points table_bottom = table_top;
  for (Vector3f& p : table_bottom) p.z() = table.min.z();
  const Points cabinet_front =
      GridOnRectangle(Vector3f(cabinet.min.x() + inset, cabinet.min.y(), cabinet.min.z() + inset),
                      Vector3f(cabinet.Extent().x() - 2 * inset, 0, 0),
                      Vector3f(0, 0, cabinet.Extent().z() - 2 * inset), 20);
  Points cabinet_back = cabinet_front;
  for (Vector3f& p : cabinet_back) p.y() = cabinet.max.y();
  // Observed faces are covered (up to the holes of dark patches and dropouts) ...
  EXPECT_GT(covered_share(table_top), 0.8);
  EXPECT_GT(covered_share(cabinet_front), 0.8);
  // ... faces no camera can see are not.
  EXPECT_LT(covered_share(table_bottom), 0.05);
  EXPECT_LT(covered_share(cabinet_back), 0.05);
}

TEST(ScanScene, SegmentsNeverStraddleInstances) {
  const SimulatedScan& scan = SharedScan();
  std::map<int, int> instance_of_segment;
  std::map<int, int> segment_size;
  for (size_t v = 0; v < scan.seg_indices.size(); ++v) {
    const int segment = scan.seg_indices[v];
    ASSERT_GE(segment, 0);
    const auto [it, inserted] = instance_of_segment.emplace(segment, scan.vertex_instance[v]);
    ASSERT_EQ(it->second, scan.vertex_instance[v]) << "segment " << segment;
    ++segment_size[segment];
  }
  // An over-segmentation: many segments, most of them at least segMinVerts large.
  EXPECT_GT(segment_size.size(), 20u);
  const auto small = std::count_if(segment_size.begin(), segment_size.end(), [](const auto& s) {
    return s.second < SharedScanOptions().segment_min_vertices;
  });
  EXPECT_LT(static_cast<double>(small) / segment_size.size(), 0.2);
  // Unions of segments reproduce the instances: every labelled instance has a segment.
  std::map<int, int> segments_per_instance;
  for (const auto& [segment, instance] : instance_of_segment) ++segments_per_instance[instance];
  const TestRoom& room = SharedTestRoom();
  for (const int instance : {room.table, room.cabinet, room.box, room.structure.floor}) {
    EXPECT_GT(segments_per_instance[instance], 0);
  }
}

TEST(ScanScene, DeterministicForASeed) {
  const TestRoom& room = SharedTestRoom();
  ScanOptions options;
  options.num_frames = 12;
  options.frame_stride_px = 2;
  Rng rng_a(77), rng_b(77), rng_c(78);
  const SimulatedScan a = ScanScene(room.scene, options, &rng_a);
  const SimulatedScan b = ScanScene(room.scene, options, &rng_b);
  const SimulatedScan c = ScanScene(room.scene, options, &rng_c);
  ASSERT_EQ(a.mesh.NumVertices(), b.mesh.NumVertices());
  ASSERT_EQ(a.mesh.NumFaces(), b.mesh.NumFaces());
  EXPECT_EQ(std::memcmp(a.mesh.vertices.data(), b.mesh.vertices.data(),
                        a.mesh.NumVertices() * sizeof(Vector3f)),
            0);
  EXPECT_EQ(std::memcmp(a.mesh.vertex_colors.data(), b.mesh.vertex_colors.data(),
                        a.mesh.NumVertices() * sizeof(Vector3f)),
            0);
  EXPECT_EQ(a.mesh.faces, b.mesh.faces);
  EXPECT_EQ(a.vertex_instance, b.vertex_instance);
  EXPECT_EQ(a.seg_indices, b.seg_indices);
  for (size_t k = 0; k < a.camera_poses.size(); ++k)
    EXPECT_EQ(a.camera_poses[k], b.camera_poses[k]);
  EXPECT_TRUE(a.mesh.vertices != c.mesh.vertices);
}

TEST(ScanScene, TenObjectRoomWithDefaults) {
  const SceneGeometry scene = MakeTenObjectRoom();
  Rng rng(99);
  Timer timer;
  const SimulatedScan scan = ScanScene(scene, ScanOptions(), &rng);
  const double seconds = timer.ElapsedSeconds();
  std::cout << "[ scanner ] ten-object 5 m x 6 m room, default options: " << seconds << " s, "
            << scan.mesh.NumVertices() << " vertices, " << scan.mesh.NumFaces() << " faces\n";
  RecordProperty("seconds", std::to_string(seconds));
  RecordProperty("vertices", std::to_string(scan.mesh.NumVertices()));
  // Time is logged, never asserted (the machine is shared); `caoa simulate --objects 10` and
  // docs/simulated-world.md report it.
  // ScanNet's density: ~530 vertices per m^2 of surface, here roughly 100-150 m^2 observed.
  EXPECT_GT(scan.mesh.NumVertices(), 30000u);
  EXPECT_LT(scan.mesh.NumVertices(), 200000u);
  // Every object is reconstructed and labelled.
  std::vector<int> vertices_per_instance(scene.instance_labels.size(), 0);
  for (const int instance : scan.vertex_instance) {
    if (instance >= 0) ++vertices_per_instance[instance];
  }
  for (size_t i = 0; i < scene.instance_labels.size(); ++i) {
    if (scene.instance_labels[i] == "ceiling") continue;
    EXPECT_GT(vertices_per_instance[i], 20) << scene.instance_labels[i];
  }
}

}  // namespace
}  // namespace caoa
