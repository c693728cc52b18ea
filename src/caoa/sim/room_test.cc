#include "caoa/sim/room.h"

#include <gtest/gtest.h>

#include <set>

namespace caoa {
namespace {

std::vector<CadModel> SmallLibrary() {
  CadLibraryOptions options;
  options.models_per_large_category = 6;
  options.models_per_small_category = 2;
  return GenerateCadLibrary(options);
}

TEST(Room, LayoutsAreDeterministic) {
  const std::vector<CadModel> library = SmallLibrary();
  Rng a(5), b(5);
  const RoomLayout first = GenerateRoomLayout(library, RoomOptions(), &a);
  const RoomLayout second = GenerateRoomLayout(library, RoomOptions(), &b);
  ASSERT_EQ(first.objects.size(), second.objects.size());
  for (size_t i = 0; i < first.objects.size(); ++i) {
    EXPECT_EQ(first.objects[i].room_from_cad, second.objects[i].room_from_cad);
    EXPECT_EQ(first.objects[i].library_index, second.objects[i].library_index);
  }
}

TEST(Room, NoInterpenetrationAndInsideTheRoom) {
  const std::vector<CadModel> library = SmallLibrary();
  int rooms_with_objects = 0;
  for (uint64_t seed = 0; seed < 25; ++seed) {
    Rng rng(seed);
    const RoomLayout room = GenerateRoomLayout(library, RoomOptions(), &rng);
    rooms_with_objects += !room.objects.empty();
    for (size_t i = 0; i < room.objects.size(); ++i) {
      for (size_t j = i + 1; j < room.objects.size(); ++j) {
        // Objects standing on another may touch it, nothing else may overlap.
        if (room.objects[i].support_index == static_cast<int>(j) ||
            room.objects[j].support_index == static_cast<int>(i)) {
          continue;
        }
        EXPECT_FALSE(ObjectsInterpenetrate(room, library, i, j, 0.005))
            << "seed " << seed << ": " << room.objects[i].label << " / " << room.objects[j].label;
      }
      const OrientedBox box = ObjectBox(room.objects[i], library);
      EXPECT_GE(box.center.z() - box.half_extent.z(), -0.05) << room.objects[i].label;
      EXPECT_LE(box.center.z() + box.half_extent.z(), room.wall_height_m) << room.objects[i].label;
      EXPECT_TRUE(room.interior.GrownBy(0.02f).Contains(box.center.cast<float>()));
    }
  }
  EXPECT_EQ(rooms_with_objects, 25);
}

TEST(Room, ObjectsStandUprightOnTheFloorOrASupport) {
  const std::vector<CadModel> library = SmallLibrary();
  Rng rng(11);
  const RoomLayout room = GenerateRoomLayout(library, RoomOptions(), &rng);
  for (const PlacedObject& object : room.objects) {
    if (!object.annotated) continue;
    // The CAD up axis (+Y) maps to (nearly) +Z.
    const Eigen::Vector3d up = object.room_from_cad.topLeftCorner<3, 3>().col(1).normalized();
    EXPECT_GT(up.z(), std::cos(3.0 * M_PI / 180));
    const OrientedBox box = ObjectBox(object, library);
    if (object.support_index < 0) {
      EXPECT_NEAR(box.center.z() - box.half_extent.z(), 0.0, 0.03);
    }
  }
}

TEST(Room, ObjectCountsFollowTheRealDistribution) {
  const std::vector<CadModel> library = SmallLibrary();
  std::vector<int> counts;
  std::set<std::string> types;
  for (uint64_t seed = 100; seed < 160; ++seed) {
    Rng rng(seed);
    const RoomLayout room = GenerateRoomLayout(library, RoomOptions(), &rng);
    int annotated = 0;
    for (const PlacedObject& o : room.objects) annotated += o.annotated;
    counts.push_back(annotated);
    types.insert(room.room_type);
  }
  std::sort(counts.begin(), counts.end());
  // Real S2C-Completion: median 8 per scan. Placement can fail in crowded rooms; allow for it.
  EXPECT_GE(counts[counts.size() / 2], 5);
  EXPECT_LE(counts[counts.size() / 2], 10);
  EXPECT_LE(counts.back(), 40);
  EXPECT_GE(types.size(), 4u);
}

TEST(Room, SceneGeometryHasStructureInstances) {
  const std::vector<CadModel> library = SmallLibrary();
  Rng rng(3);
  const RoomLayout room = GenerateRoomLayout(library, RoomOptions(), &rng);
  const SceneGeometry scene = BuildSceneGeometry(room, library);
  scene.mesh.Check();
  ASSERT_EQ(scene.face_instance.size(), scene.mesh.NumFaces());
  ASSERT_EQ(scene.face_color.size(), scene.mesh.NumFaces());
  int walls = 0, floors = 0;
  for (const std::string& label : scene.instance_labels) {
    walls += label == "wall";
    floors += label == "floor";
  }
  EXPECT_EQ(walls, static_cast<int>(room.walls.size()));
  EXPECT_EQ(floors, 1);
  std::set<int> used(scene.face_instance.begin(), scene.face_instance.end());
  EXPECT_EQ(used.size(), scene.instance_labels.size());
}

}  // namespace
}  // namespace caoa
