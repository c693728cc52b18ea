#include "caoa/segment/segment.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>

#include "caoa/geometry/normals.h"
#include "caoa/io/categories.h"
#include "caoa/io/instance_masks.h"
#include "caoa/io/json.h"
#include "caoa/io/scan2cad.h"
#include "caoa/segment/features.h"
#include "caoa/segment/forest.h"
#include "caoa/segment/split.h"
#include "caoa/segment/structure.h"
#include "caoa/segment/train_job.h"
#include "caoa/sim/world.h"
#include "caoa/testing/testing.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"
#include "caoa/util/progress.h"
#include "caoa/util/random.h"
#include "caoa/util/sha256.h"

namespace caoa {
namespace {

// --- A hand-made room: floor, four walls, two free-standing boxes and a tall cabinet. --------

enum Part { kFloorPart = 0, kWallPart, kBoxA, kBoxB, kCabinet, kNumParts };

struct SyntheticRoom {
  Points points;
  std::vector<int> part;
  std::vector<int> Indices(int p) const {
    std::vector<int> out;
    for (size_t i = 0; i < part.size(); ++i) {
      if (part[i] == p) out.push_back(static_cast<int>(i));
    }
    return out;
  }
};

// Grid points on the rectangle origin + s u + t v (s, t in [0, 1]) with 2.5 cm spacing and
// +-2 mm seeded jitter.
void AddRectangle(const Vector3f& origin, const Vector3f& u, const Vector3f& v, int part, Rng* rng,
                  SyntheticRoom* room) {
  const float spacing = 0.025f;
  const int nu = std::max(1, static_cast<int>(u.norm() / spacing));
  const int nv = std::max(1, static_cast<int>(v.norm() / spacing));
  for (int i = 0; i <= nu; ++i) {
    for (int j = 0; j <= nv; ++j) {
      Vector3f p = origin + u * (static_cast<float>(i) / nu) + v * (static_cast<float>(j) / nv);
      for (int k = 0; k < 3; ++k) p[k] += static_cast<float>(rng->Uniform(-0.002, 0.002));
      room->points.push_back(p);
      room->part.push_back(part);
    }
  }
}

// The visible faces of an axis-aligned box standing on the floor (no bottom; no back face when
// `against_wall_x`, the +x face being against a wall).
void AddBox(const Vector3f& lo, const Vector3f& hi, int part, bool against_wall_x, Rng* rng,
            SyntheticRoom* room) {
  const Vector3f d = hi - lo;
  const Vector3f x(d.x(), 0, 0), y(0, d.y(), 0), z(0, 0, d.z());
  AddRectangle(Vector3f(lo.x(), lo.y(), hi.z()), x, y, part, rng, room);  // Top.
  AddRectangle(lo, y, z, part, rng, room);                                // -x face.
  if (!against_wall_x) AddRectangle(Vector3f(hi.x(), lo.y(), lo.z()), y, z, part, rng, room);
  AddRectangle(lo, x, z, part, rng, room);                                // -y face.
  AddRectangle(Vector3f(lo.x(), hi.y(), lo.z()), x, z, part, rng, room);  // +y face.
}

SyntheticRoom MakeSyntheticRoom(bool with_objects = true, bool with_walls = true) {
  Rng rng(42);
  SyntheticRoom room;
  const float w = 4.0f, l = 5.0f, h = 2.6f;
  AddRectangle(Vector3f(0, 0, 0), Vector3f(w, 0, 0), Vector3f(0, l, 0), kFloorPart, &rng, &room);
  if (with_walls) {
    AddRectangle(Vector3f(0, 0, 0), Vector3f(w, 0, 0), Vector3f(0, 0, h), kWallPart, &rng, &room);
    AddRectangle(Vector3f(0, l, 0), Vector3f(w, 0, 0), Vector3f(0, 0, h), kWallPart, &rng, &room);
    AddRectangle(Vector3f(0, 0, 0), Vector3f(0, l, 0), Vector3f(0, 0, h), kWallPart, &rng, &room);
    AddRectangle(Vector3f(w, 0, 0), Vector3f(0, l, 0), Vector3f(0, 0, h), kWallPart, &rng, &room);
  }
  if (with_objects) {
    AddBox(Vector3f(1.0f, 1.0f, 0), Vector3f(1.5f, 1.5f, 0.8f), kBoxA, false, &rng, &room);
    AddBox(Vector3f(2.4f, 3.0f, 0), Vector3f(3.0f, 3.4f, 0.45f), kBoxB, false, &rng, &room);
    // A 1.9 m tall cabinet 5 cm from the x = 4 wall: its front is a tall vertical plane.
    AddBox(Vector3f(3.55f, 2.0f, 0), Vector3f(3.95f, 2.6f, 1.9f), kCabinet, true, &rng, &room);
  }
  return room;
}

double IoU(const std::vector<int>& a, const std::vector<int>& b) {
  std::vector<int> common;
  std::set_intersection(a.begin(), a.end(), b.begin(), b.end(), std::back_inserter(common));
  return static_cast<double>(common.size()) / (a.size() + b.size() - common.size());
}

double ShareWithClass(const StructureResult& structure, const std::vector<int>& indices,
                      bool object) {
  int count = 0;
  for (int i : indices) count += (structure.point_class[i] == PointClass::kObject) == object;
  return static_cast<double>(count) / indices.size();
}

TEST(Structure, RemovesFloorAndWallsAndKeepsObjectsIncludingATallCabinet) {
  const SyntheticRoom room = MakeSyntheticRoom();
  const Points normals = EstimateNormals(room.points, 16);
  const StructureResult structure = RemoveStructure(room.points, normals, StructureOptions());
  ASSERT_TRUE(structure.has_floor);
  EXPECT_NEAR(structure.floor.normal.z(), 1.0, 1e-3);
  EXPECT_NEAR(structure.floor.offset, 0.0, 0.01);
  EXPECT_EQ(structure.walls.size(), 4u);
  EXPECT_FALSE(structure.has_ceiling);
  EXPECT_GT(ShareWithClass(structure, room.Indices(kFloorPart), false), 0.99);
  EXPECT_GT(ShareWithClass(structure, room.Indices(kWallPart), false), 0.98);
  for (int part : {kBoxA, kBoxB, kCabinet}) {
    SCOPED_TRACE(part);
    EXPECT_GT(ShareWithClass(structure, room.Indices(part), true), 0.9);
  }
  EXPECT_NEAR(structure.HeightAboveFloor(Vector3f(1, 1, 0.5f)), 0.5, 0.01);
}

// An L-shaped room: the 4 x 5 m rectangle without its [2.5, 4] x [3, 5] corner. The two walls of
// the notch meet at a reflex corner, where the adjoining wall and the other wing's floor lie
// behind each one's plane just past its end; they are walls all the same, and a cabinet standing
// against one of them stays an object.
TEST(Structure, RemovesTheWallsOfAnLShapedRoom) {
  Rng rng(7);
  SyntheticRoom room;
  const float h = 2.6f;
  const auto wall = [&](const Vector3f& from, const Vector3f& along) {
    AddRectangle(from, along, Vector3f(0, 0, h), kWallPart, &rng, &room);
  };
  AddRectangle(Vector3f(0, 0, 0), Vector3f(2.5f, 0, 0), Vector3f(0, 5, 0), kFloorPart, &rng, &room);
  AddRectangle(Vector3f(2.5f, 0, 0), Vector3f(1.5f, 0, 0), Vector3f(0, 3, 0), kFloorPart, &rng,
               &room);
  wall(Vector3f(0, 0, 0), Vector3f(4, 0, 0));
  wall(Vector3f(0, 0, 0), Vector3f(0, 5, 0));
  wall(Vector3f(0, 5, 0), Vector3f(2.5f, 0, 0));
  wall(Vector3f(4, 0, 0), Vector3f(0, 3, 0));
  wall(Vector3f(2.5f, 3, 0), Vector3f(0, 2, 0));    // Notch wall x = 2.5.
  wall(Vector3f(2.5f, 3, 0), Vector3f(1.5f, 0, 0));  // Notch wall y = 3.
  // A cabinet 5 cm in front of the notch wall x = 2.5 (its +x face against it).
  AddBox(Vector3f(2.05f, 3.6f, 0), Vector3f(2.45f, 4.4f, 1.2f), kCabinet, true, &rng, &room);
  const Points normals = EstimateNormals(room.points, 16);
  const StructureResult structure = RemoveStructure(room.points, normals, StructureOptions());
  // The notch wall found first marks the other's points (behind it, near its end) as outside:
  // structure all the same.
  EXPECT_GE(structure.walls.size(), 5u);
  EXPECT_GT(ShareWithClass(structure, room.Indices(kWallPart), false), 0.98);
  EXPECT_GT(ShareWithClass(structure, room.Indices(kFloorPart), false), 0.99);
  EXPECT_GT(ShareWithClass(structure, room.Indices(kCabinet), true), 0.9);
  // Without the end trim the notch walls fail the nothing-behind test.
  StructureOptions untrimmed;
  untrimmed.wall_end_trim_m = 0.0;
  const StructureResult before = RemoveStructure(room.points, normals, untrimmed);
  EXPECT_EQ(before.walls.size(), 4u);
  EXPECT_LT(ShareWithClass(before, room.Indices(kWallPart), false), 0.9);
}

TEST(Structure, IsDeterministicAndHandlesEmptyAndTinyInputs) {
  const SyntheticRoom room = MakeSyntheticRoom();
  const Points normals = EstimateNormals(room.points, 16);
  const StructureResult a = RemoveStructure(room.points, normals, StructureOptions());
  const StructureResult b = RemoveStructure(room.points, normals, StructureOptions());
  EXPECT_EQ(a.point_class, b.point_class);
  EXPECT_TRUE(RemoveStructure({}, {}, StructureOptions()).point_class.empty());
  const Points two = {Vector3f(0, 0, 0), Vector3f(1, 0, 0)};
  const StructureResult tiny = RemoveStructure(two, EstimateNormals(two), StructureOptions());
  EXPECT_EQ(tiny.point_class.size(), 2u);
  EXPECT_FALSE(tiny.has_floor);
  StructureOptions bad;
  bad.margin_m = -1;
  EXPECT_THROW(bad.Check(), InputError);
}

TEST(Clustering, SeparatedObjectsBecomeSeparateClusters) {
  const SyntheticRoom room = MakeSyntheticRoom();
  const ClusterProposals proposals = ProposeClusters(room.points, nullptr, SegmenterOptions());
  ASSERT_EQ(proposals.clusters.size(), 3u);
  for (int part : {kBoxA, kBoxB, kCabinet}) {
    double best = 0;
    for (const std::vector<int>& cluster : proposals.clusters) {
      best = std::max(best, IoU(cluster, room.Indices(part)));
    }
    EXPECT_GT(best, 0.85) << "part " << part;
  }
  // With an over-segmentation that makes every object one segment and the floor another, the
  // result is the same; a segmentation of the wrong length is refused.
  Segmentation segmentation;
  segmentation.scene_id = "synthetic";
  segmentation.seg_indices = room.part;
  const ClusterProposals with_segments =
      ProposeClusters(room.points, &segmentation, SegmenterOptions());
  EXPECT_EQ(with_segments.clusters.size(), 3u);
  segmentation.seg_indices.pop_back();
  try {
    ProposeClusters(room.points, &segmentation, SegmenterOptions());
    FAIL() << "expected InputError";
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find("synthetic"), std::string::npos) << error.what();
  }
}

// Step 4 on hand-made clusters: a chair's upper part (seat and back, 0.45-0.9 m) with its legs
// cut off below (0.02-0.3 m) as a "none" fragment, an armrest beside it, a box on the floor next
// to it and a lamp shade above it (both "none" and outside the rules).
TEST(Clustering, FragmentsBelowOrTouchingAnObjectJoinIt) {
  Points points;
  const auto add_box = [&points](Eigen::Vector3f lo, Eigen::Vector3f hi, float step) {
    std::vector<int> vertices;
    for (float x = lo.x(); x <= hi.x() + 1e-6f; x += step) {
      for (float y = lo.y(); y <= hi.y() + 1e-6f; y += step) {
        for (float z = lo.z(); z <= hi.z() + 1e-6f; z += step) {
          vertices.push_back(static_cast<int>(points.size()));
          points.emplace_back(x, y, z);
        }
      }
    }
    return vertices;
  };
  const std::vector<int> upper = add_box({0, 0, 0.45f}, {0.5f, 0.5f, 0.9f}, 0.05f);
  const std::vector<int> legs = add_box({-0.05f, -0.05f, 0.02f}, {0.55f, 0.55f, 0.3f}, 0.1f);
  const std::vector<int> armrest = add_box({0.52f, 0.1f, 0.5f}, {0.54f, 0.4f, 0.6f}, 0.02f);
  const std::vector<int> floor_box = add_box({0.9f, 0, 0.02f}, {1.1f, 0.2f, 0.2f}, 0.05f);
  const std::vector<int> shade = add_box({0.1f, 0.1f, 1.3f}, {0.3f, 0.3f, 1.4f}, 0.05f);
  std::vector<SegmentedInstance> instances = {{upper, "03001627", 0.9, {}},
                                              {legs, "", 0.6, {}},
                                              {armrest, "", 0.7, {}},
                                              {floor_box, "", 0.8, {}},
                                              {shade, "", 0.8, {}}};
  SegmenterOptions options;
  const std::vector<SegmentedInstance> out = AbsorbFragments(points, instances, options);
  ASSERT_EQ(out.size(), 3u);
  std::vector<int> chair = upper;
  chair.insert(chair.end(), legs.begin(), legs.end());
  chair.insert(chair.end(), armrest.begin(), armrest.end());
  std::sort(chair.begin(), chair.end());
  EXPECT_EQ(out[0].vertices, chair);
  EXPECT_EQ(out[0].synset, "03001627");
  EXPECT_EQ(out[1].vertices, floor_box);
  EXPECT_EQ(out[2].vertices, shade);
  // Tighter rules keep the legs (0.15 m below the seat) and the armrest (outside the seat's
  // footprint by 0.04 m) apart.
  options.absorb_below_gap_m = 0.1;
  options.absorb_margin_m = 0.0;
  EXPECT_EQ(AbsorbFragments(points, instances, options).size(), 5u);
}

TEST(Clustering, SegmentsMostlyOnStructureAreDropped) {
  SyntheticRoom room = MakeSyntheticRoom();
  // A thin strip 4 to 5 cm in front of a wall (noise beyond the margin) in the wall's segment.
  Rng rng(3);
  const size_t before = room.points.size();
  AddRectangle(Vector3f(0.045f, 1.0f, 0.5f), Vector3f(0, 1.0f, 0), Vector3f(0, 0, 1.0f), kWallPart,
               &rng, &room);
  EXPECT_GT(room.points.size(), before);
  Segmentation segmentation;
  segmentation.seg_indices = room.part;
  const ClusterProposals without = ProposeClusters(room.points, nullptr, SegmenterOptions());
  const ClusterProposals with = ProposeClusters(room.points, &segmentation, SegmenterOptions());
  EXPECT_EQ(without.clusters.size(), 4u);  // The strip is a cluster of its own...
  EXPECT_EQ(with.clusters.size(), 3u);     // ... unless its segment says it is wall.
}

// --- Random forest --------------------------------------------------------------------------

void MakeXorData(int n, uint64_t seed, std::vector<std::vector<float>>* x, std::vector<int>* y) {
  Rng rng(seed);
  for (int i = 0; i < n; ++i) {
    const float a = static_cast<float>(rng.Uniform(-1, 1));
    const float b = static_cast<float>(rng.Uniform(-1, 1));
    const float noise = static_cast<float>(rng.Uniform(-1, 1));
    x->push_back({a, b, noise});
    y->push_back((a > 0) != (b > 0) ? 1 : (a > 0.5f ? 2 : 0));
  }
}

TEST(Forest, LearnsANonLinearProblemDeterministicallyAndRoundTrips) {
  std::vector<std::vector<float>> x, test_x;
  std::vector<int> y, test_y;
  MakeXorData(600, 1, &x, &y);
  MakeXorData(300, 2, &test_x, &test_y);
  ForestOptions options;
  options.num_trees = 24;
  const RandomForest forest = RandomForest::Train(x, y, 3, options);
  int correct = 0;
  for (size_t i = 0; i < test_x.size(); ++i) {
    const std::vector<float> p = forest.PredictProbabilities(test_x[i]);
    EXPECT_NEAR(p[0] + p[1] + p[2], 1.0, 1e-5);
    correct += std::max_element(p.begin(), p.end()) - p.begin() == test_y[i];
  }
  EXPECT_GT(correct, 0.9 * test_x.size());
  options.num_threads = 2;
  const RandomForest parallel = RandomForest::Train(x, y, 3, options);
  EXPECT_EQ(parallel.ToJsonText(), forest.ToJsonText());
  const RandomForest loaded = RandomForest::FromJsonText(forest.ToJsonText(), "forest.json");
  EXPECT_EQ(loaded.ToJsonText(), forest.ToJsonText());
  for (const auto& row : test_x) {
    EXPECT_EQ(loaded.PredictProbabilities(row), forest.PredictProbabilities(row));
  }
  options.seed = 2;
  EXPECT_NE(RandomForest::Train(x, y, 3, options).ToJsonText(), forest.ToJsonText());
}

// segmenter.json stores each number as its shortest text would read back: a probability of
// exactly 1 as the integer 1 (not 1.0), a threshold as the double of its short decimal.
TEST(Forest, JsonNumbersAreShortest) {
  std::vector<std::vector<float>> x;
  std::vector<int> y;
  MakeXorData(200, 1, &x, &y);
  ForestOptions options;
  options.num_trees = 3;
  options.num_threads = 1;
  const Json json = RandomForest::Train(x, y, 3, options).ToJson();
  EXPECT_EQ(json, Json::parse(json.dump()));
  int integer_probabilities = 0, short_thresholds = 0;
  for (const Json& tree : json["trees"]) {
    for (const Json& leaf : tree["leaves"]) {
      for (size_t k = 1; k < leaf.size(); k += 2) {
        if (leaf[k] == 1) EXPECT_TRUE(leaf[k].is_number_integer()) << leaf.dump();
        integer_probabilities += leaf[k].is_number_integer();
      }
    }
    for (size_t i = 0; i < tree["feature"].size(); ++i) {
      if (tree["feature"][i] < 0) continue;
      const std::string text = tree["threshold"][i].dump();
      short_thresholds += text.size() <= 8;
      EXPECT_EQ(static_cast<float>(tree["threshold"][i].get<double>()),
                std::strtof(text.c_str(), nullptr));
    }
  }
  EXPECT_GT(integer_probabilities, 0);
  EXPECT_GT(short_thresholds, 0);
}

TEST(Forest, MalformedJsonThrowsInputErrorNamingTheFile) {
  std::vector<std::vector<float>> x;
  std::vector<int> y;
  MakeXorData(100, 1, &x, &y);
  ForestOptions options;
  options.num_trees = 2;
  const std::string good = RandomForest::Train(x, y, 3, options).ToJsonText();
  Json json = Json::parse(good);
  std::vector<std::string> bad_texts = {"", "[1,2]", "{\"num_classes\":3}"};
  Json child = json;
  child["trees"][0]["right"][0] = 0;  // A child that is not below its parent: a cycle.
  bad_texts.push_back(child.dump());
  Json leaf = json;
  leaf["trees"][0]["leaves"][0] = {7, 0.5};  // Class out of range.
  bad_texts.push_back(leaf.dump());
  Json feature = json;
  feature["trees"][0]["feature"][0] = 99;
  bad_texts.push_back(feature.dump());
  for (const std::string& text : bad_texts) {
    try {
      RandomForest::FromJsonText(text, "model.json");
      FAIL() << "accepted: " << text.substr(0, 80);
    } catch (const InputError& error) {
      EXPECT_EQ(error.path(), "model.json");
    }
  }
}

// --- Scoring --------------------------------------------------------------------------------

TEST(Score, PerfectIgnoredAndWrongPredictions) {
  SceneTruth truth;
  truth.num_vertices = 100;
  truth.unannotated.assign(100, false);
  for (int v = 90; v < 100; ++v) truth.unannotated[v] = true;
  auto add = [&truth](std::vector<int> vertices, const std::string& synset, bool by_id = true) {
    TruthInstance t;
    t.vertices = std::move(vertices);
    t.synset = synset;
    t.by_id = by_id;
    truth.instances.push_back(std::move(t));
  };
  add({0, 1, 2, 3, 4, 5, 6, 7, 8, 9}, "03001627");            // chair
  add({10, 11, 12, 13, 14, 15, 16, 17, 18, 19}, "04379243");  // table
  add({20, 21, 22, 23, 24}, "");                              // clutter
  // A chair whose annotation has no instance id (resolved by label and box): ignored.
  add({30, 31, 32, 33, 34, 35}, "03001627", /*by_id=*/false);
  std::vector<SegmentedInstance> perfect = {
      {{0, 1, 2, 3, 4, 5, 6, 7, 8, 9}, "03001627", 0.9},
      {{10, 11, 12, 13, 14, 15, 16, 17, 18, 19}, "04379243", 0.8},
      {{20, 21, 22, 23, 24}, "", 0.7},                           // none: not a prediction
      {{90, 91, 92, 93, 94, 95, 96, 97, 98}, "03001627", 0.95},  // on unannotated: ignored
      {{30, 31, 32, 33, 34, 35}, "03001627", 0.97}};             // on the resolved chair: ignored
  SegmentationMetrics m = ScoreSegmentation({truth}, {perfect});
  EXPECT_EQ(m.truth_instances, 2);
  EXPECT_EQ(m.predictions, 4);
  EXPECT_DOUBLE_EQ(m.ap_agnostic, 1.0);
  EXPECT_DOUBLE_EQ(m.ap_class, 1.0);
  EXPECT_DOUBLE_EQ(m.mean_iou_matched, 1.0);
  EXPECT_DOUBLE_EQ(m.category_accuracy, 1.0);
  EXPECT_DOUBLE_EQ(m.proposal_recall, 1.0);

  // The table called a chair, and a false positive on the clutter ranked first.
  std::vector<SegmentedInstance> wrong = {
      {{0, 1, 2, 3, 4, 5, 6, 7, 8}, "03001627", 0.9},  // IoU 0.9
      {{10, 11, 12, 13, 14, 15, 16, 17, 18, 19}, "03001627", 0.8},
      {{20, 21, 22, 23, 24}, "02747177", 0.99}};
  m = ScoreSegmentation({truth}, {wrong});
  EXPECT_NEAR(m.mean_iou_matched, 0.95, 1e-9);
  EXPECT_NEAR(m.category_accuracy, 0.5, 1e-9);
  // Class-agnostic: FP, TP, TP -> AP = 2/3 (precision 2/3 at recall 1).
  EXPECT_NEAR(m.ap_agnostic, 2.0 / 3.0, 1e-9);
  // Chair class: TP (0.9) then FP (full recall at precision 1); table class: no prediction;
  // trash bin: only an FP and no truth (not in the mean).
  EXPECT_NEAR(m.per_class.at("chair").ap, 1.0, 1e-9);
  EXPECT_NEAR(m.per_class.at("table").ap, 0.0, 1e-9);
  EXPECT_EQ(m.per_class.at("trashbin").truth, 0);
  EXPECT_EQ(m.per_class.at("trashbin").predictions, 1);
  EXPECT_NEAR(m.ap_class, 0.5, 1e-9);
  EXPECT_EQ(m.confusion.at("03001627").at("03001627"), 1);
  EXPECT_EQ(m.confusion.at("04379243").at("03001627"), 1);
  EXPECT_NE(m.Summary().find("AP@0.5"), std::string::npos);
  EXPECT_NO_THROW(Json::parse(m.ToJson()));

  // Top-3: the chair called a table with the chair third, the table right.
  SegmentedInstance chair_as_table{{0, 1, 2, 3, 4, 5, 6, 7, 8, 9}, "04379243", 0.5, {}};
  chair_as_table.ranked_synsets = {{"04379243", 0.5}, {"02747177", 0.2}, {"03001627", 0.1}};
  SegmentedInstance table{{10, 11, 12, 13, 14, 15, 16, 17, 18, 19}, "04379243", 0.9, {}};
  table.ranked_synsets = {{"04379243", 0.9}};
  m = ScoreSegmentation({truth}, {{chair_as_table, table}});
  EXPECT_DOUBLE_EQ(m.category_accuracy, 0.5);
  EXPECT_DOUBLE_EQ(m.top3_accuracy, 1.0);
  EXPECT_EQ(m.confusion.at("03001627").at("04379243"), 1);
  const auto errors = m.TopConfusions(5);
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors[0].first, std::make_pair(std::string("03001627"), std::string("04379243")));

  // Missed truth instances by what became of them: the chair split in three parts and the table
  // in no cluster; then both in one cluster with the clutter.
  const std::vector<SegmentedInstance> split = {{{0, 1, 2, 3}, "03001627", 0.9, {}},
                                                {{4, 5, 6, 7}, "03001627", 0.9, {}},
                                                {{8, 9}, "03001627", 0.9, {}}};
  m = ScoreSegmentation({truth}, {split});
  EXPECT_EQ(m.confusion.at("03001627").at("missed:split"), 1);
  EXPECT_EQ(m.confusion.at("04379243").at("missed:lost"), 1);
  std::vector<int> everything(25);
  for (int v = 0; v < 25; ++v) everything[v] = v;
  m = ScoreSegmentation({truth}, {{{everything, "04379243", 0.9, {}}}});
  EXPECT_EQ(m.confusion.at("03001627").at("missed:merged"), 1);
  EXPECT_EQ(m.confusion.at("04379243").at("missed:merged"), 1);
  EXPECT_EQ(m.matched_clusters, 0);

  // At IoU 0.25 both halves of the chair (IoU 0.4 each) reach it: two matched clusters, but the
  // chair is one instance found (proposal recall counts instances, at most 1), the table none.
  const std::vector<SegmentedInstance> halves = {{{0, 1, 2, 3}, "03001627", 0.9, {}},
                                                 {{5, 6, 7, 8}, "03001627", 0.8, {}}};
  m = ScoreSegmentation({truth}, {halves}, /*iou_threshold=*/0.25);
  EXPECT_EQ(m.matched_clusters, 2);
  EXPECT_DOUBLE_EQ(m.proposal_recall, 0.5);
  EXPECT_DOUBLE_EQ(m.per_class.at("chair").proposal_recall, 1.0);
  EXPECT_DOUBLE_EQ(m.per_class.at("table").proposal_recall, 0.0);
}

TEST(Predictions, NyuIdsAndScanNetFormatRoundTrip) {
  EXPECT_EQ(Nyu40IdOfSynset("02933112"), 3);
  EXPECT_EQ(Nyu40IdOfSynset("02818832"), 4);
  EXPECT_EQ(Nyu40IdOfSynset("03001627"), 5);
  EXPECT_EQ(Nyu40IdOfSynset("04256520"), 6);
  EXPECT_EQ(Nyu40IdOfSynset("04379243"), 7);
  EXPECT_EQ(Nyu40IdOfSynset("02871439"), 10);
  EXPECT_EQ(Nyu40IdOfSynset("02808440"), 36);
  EXPECT_EQ(Nyu40IdOfSynset("03636649"), 39);
  const std::vector<SegmentedInstance> instances = {
      {{1, 2, 3}, "03001627", 0.75}, {{4, 5}, "", 0.9}, {{6, 7}, "03636649", 0.5}};
  const std::vector<PredictedInstance> predicted = ToPredictedInstances(instances, "scene0001_00");
  ASSERT_EQ(predicted.size(), 2u);
  EXPECT_EQ(predicted[0].label_id, 5);
  EXPECT_EQ(predicted[1].label_id, 39);
  ScopedTempDir dir;
  WriteInstancePredictions(dir.File("scene0001_00.txt"), predicted, 10);
  const std::vector<PredictedInstance> read =
      ReadInstancePredictions(dir.File("scene0001_00.txt"), 10);
  ASSERT_EQ(read.size(), 2u);
  EXPECT_EQ(read[0].vertices, instances[0].vertices);
  EXPECT_EQ(read[1].vertices, instances[2].vertices);
  EXPECT_NEAR(read[0].confidence, 0.75, 1e-6);
}

// --- On a simulated world: training, segmentation, model files ------------------------------

class SimulatedWorldTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    Progress::SetEnabled(false);
    world_ = new ScopedTempDir();
    WorldOptions options = NamedWorld("tiny", world_->path());
    options.num_scenes = kScenes;
    options.scan.num_frames = 30;
    options.room.fixed_object_count = 10;
    GenerateWorld(options);
    SegmenterTrainOptions train;
    train.world_dir = world_->path();
    train.max_scenes = kTrainScenes;
    train.forest.num_trees = 24;
    train.seed = 5;
    report_ = new SegmenterTrainReport();
    segmenter_ = new InstanceSegmenter(TrainSegmenter(train, report_));
  }
  static void TearDownTestSuite() {
    delete segmenter_;
    delete report_;
    delete world_;
  }
  static ScanNetScene Scene(int k) {
    const std::string id = "scene" + std::to_string(9000 + k) + "_00";
    return ReadScanNetScene(world_->File("scans/" + id), id);
  }
  static SegmenterEvalOptions HeldOut() {
    SegmenterEvalOptions options;
    options.world_dir = world_->path();
    options.first_scene = kTrainScenes;
    return options;
  }
  // Synset -> truth instances with a CAD annotation in scenes [first, end).
  static std::map<std::string, int> TruthCounts(int first, int end) {
    std::map<std::string, int> out;
    for (int k = first; k < end; ++k) {
      const ScanNetScene scene = Scene(k);
      const SceneTruth truth = MakeSceneTruth(
          scene, ReadS2cScene(world_->File("s2c_completion/per_scene/s2c_v2_completion_" +
                                           scene.scene_id + ".json")));
      for (const TruthInstance& t : truth.instances) {
        if (!t.synset.empty()) ++out[t.synset];
      }
    }
    return out;
  }
  static constexpr int kScenes = 8;
  static constexpr int kTrainScenes = 6;

  static ScopedTempDir* world_;
  static SegmenterTrainReport* report_;
  static InstanceSegmenter* segmenter_;
};
ScopedTempDir* SimulatedWorldTest::world_ = nullptr;
SegmenterTrainReport* SimulatedWorldTest::report_ = nullptr;
InstanceSegmenter* SimulatedWorldTest::segmenter_ = nullptr;

TEST_F(SimulatedWorldTest, TruthResolvesModelsWithAndWithoutInstanceIds) {
  int by_id = 0, resolved = 0, without_id = 0;
  for (int k = 0; k < kScenes; ++k) {
    const ScanNetScene scene = Scene(k);
    const ScanAnnotation annotation = ReadS2cScene(
        world_->File("s2c_completion/per_scene/s2c_v2_completion_" + scene.scene_id + ".json"));
    const SceneTruth truth = MakeSceneTruth(scene, annotation);
    std::multiset<std::string> with_id;
    for (const AlignedModel& model : annotation.aligned_models) {
      if (model.scannet_instance_id >= 0) {
        with_id.insert(model.catid_cad);
      } else {
        ++without_id;
      }
    }
    std::multiset<std::string> found;
    for (const TruthInstance& t : truth.instances) {
      if (t.synset.empty()) continue;
      EXPECT_TRUE(LabelAgreesWithSynset(t.label, t.synset)) << t.label << " " << t.synset;
      if (t.by_id) {
        found.insert(t.synset);
        ++by_id;
      } else {
        ++resolved;
      }
    }
    EXPECT_EQ(found, with_id) << scene.scene_id;
  }
  EXPECT_GT(by_id, 20);
  // The models without an id are observed objects with an instance of their own (the
  // simulator keeps every observed instance): nearly all are resolved.
  EXPECT_GT(without_id, 0);
  EXPECT_GE(resolved, 0.8 * without_id);
  EXPECT_LE(resolved, without_id);
}

TEST_F(SimulatedWorldTest, RemovesStructureOfASimulatedScan) {
  const ScanNetScene scene = Scene(kTrainScenes);
  const ClusterProposals proposals =
      ProposeClusters(scene.mesh.vertices, &scene.segmentation, SegmenterOptions());
  std::map<std::string, std::pair<int, int>> kept;  // Label group -> (kept, total).
  for (size_t v = 0; v < scene.mesh.vertices.size(); ++v) {
    const int instance = scene.instances.vertex_instance[v];
    if (instance < 0) continue;
    const std::string& label = scene.instances.instances[instance].label;
    const std::string group =
        label == "wall" || label == "floor" || label == "ceiling" ? label : "object";
    kept[group].second += 1;
    kept[group].first += proposals.structure.point_class[v] == PointClass::kObject;
  }
  ASSERT_GT(kept["floor"].second, 1000);
  ASSERT_GT(kept["wall"].second, 1000);
  EXPECT_LT(kept["floor"].first, 0.01 * kept["floor"].second);
  EXPECT_LT(kept["wall"].first, 0.05 * kept["wall"].second);
  EXPECT_GT(kept["object"].first, 0.85 * kept["object"].second);
}

TEST_F(SimulatedWorldTest, ObjectsOfAHeldOutSceneAreFoundAndClassifiedAboveChance) {
  EXPECT_EQ(report_->scenes, kTrainScenes);
  EXPECT_GT(report_->samples, 50);
  EXPECT_GT(report_->split_samples, 0);
  const SegmentationMetrics metrics = EvaluateSegmenter(*segmenter_, HeldOut());
  std::printf("%s", metrics.Summary().c_str());
  EXPECT_EQ(metrics.scenes, kScenes - kTrainScenes);
  ASSERT_GE(metrics.truth_instances, 6);
  // Most annotated objects have a cluster with IoU > 0.5 (the simulator keeps objects 3 cm
  // apart; objects on tables are split off).
  EXPECT_GE(metrics.proposal_recall, 0.7);
  EXPECT_GT(metrics.mean_iou_matched, 0.7);
  // Chance: always answering the most frequent category of the training truth.
  const std::map<std::string, int> train_count = TruthCounts(0, kTrainScenes);
  const std::map<std::string, int> held_out_count = TruthCounts(kTrainScenes, kScenes);
  std::string majority;
  for (const auto& [synset, count] : train_count) {
    if (majority.empty() || count > train_count.at(majority)) majority = synset;
  }
  const double chance =
      static_cast<double>(held_out_count.count(majority) ? held_out_count.at(majority) : 0) /
      metrics.truth_instances;
  EXPECT_GT(metrics.category_accuracy, chance + 0.1)
      << "accuracy " << metrics.category_accuracy << ", chance " << chance;
  EXPECT_GT(metrics.ap_agnostic, 0.3);
}

TEST_F(SimulatedWorldTest, SaveLoadRoundTripsAndSegmentIsDeterministic) {
  ScopedTempDir dir;
  const std::string path = dir.File("segmenter.json");
  segmenter_->Save(path);
  const InstanceSegmenter loaded = InstanceSegmenter::Load(path);
  EXPECT_EQ(loaded.classes(), segmenter_->classes());
  EXPECT_EQ(loaded.forest().ToJsonText(), segmenter_->forest().ToJsonText());
  EXPECT_EQ(loaded.split_forest().ToJsonText(), segmenter_->split_forest().ToJsonText());
  loaded.Save(dir.File("again.json"));
  EXPECT_EQ(ReadFileToString(dir.File("again.json")), ReadFileToString(path));
  EXPECT_LT(FileSize(path), 2u << 20);

  const ScanNetScene scene = Scene(kTrainScenes);
  const std::vector<SegmentedInstance> a =
      segmenter_->Segment(scene.mesh.vertices, &scene.segmentation);
  const std::vector<SegmentedInstance> b = loaded.Segment(scene.mesh.vertices, &scene.segmentation);
  ASSERT_EQ(a.size(), b.size());
  ASSERT_FALSE(a.empty());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].vertices, b[i].vertices);
    EXPECT_EQ(a[i].synset, b[i].synset);
    EXPECT_EQ(a[i].confidence, b[i].confidence);
    EXPECT_TRUE(std::is_sorted(a[i].vertices.begin(), a[i].vertices.end()));
    EXPECT_GE(a[i].confidence, 0.0);
    EXPECT_LE(a[i].confidence, 1.0);
    // Every CAD class ranked by falling probability, "none" left out; the instance's own class
    // (when it is not none) comes first with its confidence.
    EXPECT_EQ(a[i].ranked_synsets, b[i].ranked_synsets);
    EXPECT_EQ(a[i].ranked_synsets.size(), segmenter_->classes().size() - 1);
    double total = 0.0;
    for (size_t k = 0; k < a[i].ranked_synsets.size(); ++k) {
      EXPECT_FALSE(a[i].ranked_synsets[k].first.empty());
      if (k > 0) EXPECT_LE(a[i].ranked_synsets[k].second, a[i].ranked_synsets[k - 1].second);
      total += a[i].ranked_synsets[k].second;
    }
    EXPECT_LE(total, 1.0 + 1e-5);
    if (!a[i].synset.empty()) {
      EXPECT_EQ(a[i].ranked_synsets.front().first, a[i].synset);
      EXPECT_EQ(a[i].ranked_synsets.front().second, a[i].confidence);
    }
  }
  // Instances are disjoint.
  std::set<int> seen;
  for (const SegmentedInstance& instance : a) {
    for (int v : instance.vertices) EXPECT_TRUE(seen.insert(v).second);
  }
}

// `caoa train segmenter`'s job: the model, and a manifest naming its bytes, digest, command and
// worlds; a world's world.json is recorded without its statistics table, and a malformed one stops
// the job before anything is trained or written.
TEST_F(SimulatedWorldTest, TrainJobWritesTheModelAndItsManifest) {
  ScopedTempDir dir;
  SegmenterTrainJobOptions job;
  job.train.world_dir = world_->path();
  job.train.max_scenes = 1;
  job.train.forest.num_trees = 2;
  job.train.forest.max_depth = 4;
  job.eval = HeldOut();
  job.eval.max_scenes = 1;
  job.out_dir = dir.File("out");
  job.command = "caoa train segmenter --trees 2";
  const std::string world_json = world_->File("world.json");
  WriteFileAtomic(world_json, "{\"seed\": 3, \"statistics_markdown\": \"| table |\"}");
  const SegmenterTrainJobResult result = RunSegmenterTrainJob(job);
  EXPECT_EQ(result.model_path, dir.File("out/segmenter.json"));
  EXPECT_EQ(result.sha256, Sha256OfFile(result.model_path));
  EXPECT_EQ(result.report.scenes, 1);
  EXPECT_EQ(result.metrics.scenes, 1);
  const Json manifest = ReadJsonFile(dir.File("out/manifest.json"));
  EXPECT_EQ(manifest["model"], "segmenter.json");
  EXPECT_EQ(manifest["bytes"].get<uint64_t>(), FileSize(result.model_path));
  EXPECT_EQ(manifest["sha256"], result.sha256);
  EXPECT_EQ(manifest["command"], job.command);
  EXPECT_TRUE(manifest.contains("caoa_version"));
  EXPECT_EQ(manifest["train"]["world_parameters"], Json({{"seed", 3}}));
  EXPECT_EQ(manifest["val"]["metrics"]["scenes"], 1);
  EXPECT_NE(manifest["function"].get<std::string>().find("forest.num_trees=2"), std::string::npos);

  WriteFileAtomic(world_json, "{");
  job.out_dir = dir.File("refused");
  EXPECT_THROW(RunSegmenterTrainJob(job), InputError);
  EXPECT_FALSE(DirectoryExists(job.out_dir));
  std::remove(world_json.c_str());
  job.out_dir = dir.File("no_world_json");
  RunSegmenterTrainJob(job);
  EXPECT_TRUE(ReadJsonFile(dir.File("no_world_json/manifest.json"))["train"]["world_parameters"]
                  .is_null());
}

TEST_F(SimulatedWorldTest, MalformedModelFilesThrowInputErrorNamingTheFile) {
  ScopedTempDir dir;
  const std::string good_path = dir.File("good.json");
  segmenter_->Save(good_path);
  const Json good = Json::parse(ReadFileToString(good_path));
  std::vector<std::pair<std::string, std::string>> cases;  // (name, contents)
  cases.emplace_back("empty.json", "");
  cases.emplace_back("truncated.json", ReadFileToString(good_path).substr(0, 1000));
  cases.emplace_back("array.json", "[]");
  Json format = good;
  format["format"] = "something-else";
  cases.emplace_back("format.json", format.dump());
  Json version = good;
  version["version"] = 99;
  cases.emplace_back("version.json", version.dump());
  Json options = good;
  options["options"]["cluster_radius_m"] = -1.0;
  cases.emplace_back("options.json", options.dump());
  Json missing = good;
  missing["options"].erase("margin_m");
  cases.emplace_back("missing_option.json", missing.dump());
  Json names = good;
  names["feature_names"][0] = "renamed";
  cases.emplace_back("names.json", names.dump());
  Json classes = good;
  classes["classes"].erase(classes["classes"].begin() + 1);
  cases.emplace_back("classes.json", classes.dump());
  Json forest = good;
  forest["forest"]["trees"][0]["right"][0] = 100000000;
  cases.emplace_back("forest.json", forest.dump());
  for (const auto& [name, contents] : cases) {
    const std::string path = dir.File(name);
    WriteTestFile(path, contents);
    try {
      InstanceSegmenter::Load(path);
      FAIL() << name << " was accepted";
    } catch (const InputError& error) {
      EXPECT_EQ(error.path(), path) << name << ": " << error.what();
      EXPECT_NE(std::string(error.what()).find(path), std::string::npos);
    }
  }
  try {
    InstanceSegmenter::Load(dir.File("missing.json"));
    FAIL() << "a missing file was accepted";
  } catch (const InputError& error) {
    EXPECT_EQ(error.path(), dir.File("missing.json"));
  }
}

TEST_F(SimulatedWorldTest, EmptyScansAndBareFloorsGiveNoInstances) {
  EXPECT_TRUE(segmenter_->Segment({}, nullptr).empty());
  EXPECT_TRUE(segmenter_->Segment({Vector3f(0, 0, 0)}, nullptr).empty());
  const SyntheticRoom floor = MakeSyntheticRoom(/*with_objects=*/false, /*with_walls=*/false);
  EXPECT_TRUE(segmenter_->Segment(floor.points, nullptr).empty());
  const SyntheticRoom walls = MakeSyntheticRoom(/*with_objects=*/false, /*with_walls=*/true);
  EXPECT_TRUE(segmenter_->Segment(walls.points, nullptr).empty());
  // The synthetic room's three objects are found (whatever their category).
  const SyntheticRoom room = MakeSyntheticRoom();
  EXPECT_EQ(segmenter_->Segment(room.points, nullptr).size(), 3u);
}

TEST(Options, ChecksThrowInputError) {
  SegmenterOptions options;
  EXPECT_NO_THROW(options.Check());
  options.cluster_radius_m = 0;
  EXPECT_THROW(options.Check(), InputError);
  options = SegmenterOptions();
  options.split.band_m = -1;
  EXPECT_THROW(options.Check(), InputError);
  options = SegmenterOptions();
  options.absorb_radius_m = -0.1;
  EXPECT_THROW(options.Check(), InputError);
  options = SegmenterOptions();
  options.structure.wall_end_trim_m = -0.1;
  EXPECT_THROW(options.Check(), InputError);
  SegmenterTrainOptions train;
  EXPECT_THROW(train.Check(), InputError);  // No world.
  train.world_dir = "/nonexistent/world";
  EXPECT_NO_THROW(train.Check());
  EXPECT_THROW(TrainSegmenter(train), InputError);  // The folder is missing.
  SegmenterEvalOptions eval;
  eval.world_dir = "w";
  eval.iou_threshold = 0;
  EXPECT_THROW(eval.Check(), InputError);
  ForestOptions forest;
  forest.num_trees = 0;
  EXPECT_THROW(forest.Check(), InputError);
}

TEST(Features, AreFiniteAndSeparateAChairFromATable) {
  // A box "chair" (seat at 0.45 m, back to 0.9 m) and a "table" (top at 0.75 m, 1.2 x 0.8 m).
  Rng rng(1);
  SyntheticRoom room;
  AddRectangle(Vector3f(0, 0, 0), Vector3f(5, 0, 0), Vector3f(0, 5, 0), kFloorPart, &rng, &room);
  AddBox(Vector3f(1, 1, 0), Vector3f(1.5f, 1.5f, 0.45f), kBoxA, false, &rng, &room);
  AddRectangle(Vector3f(1, 1.5f, 0.45f), Vector3f(0.5f, 0, 0), Vector3f(0, 0, 0.45f), kBoxA, &rng,
               &room);
  AddRectangle(Vector3f(3, 1, 0.75f), Vector3f(1.2f, 0, 0), Vector3f(0, 0.8f, 0), kBoxB, &rng,
               &room);
  const Points normals = EstimateNormals(room.points);
  const StructureResult structure = RemoveStructure(room.points, normals, StructureOptions());
  ASSERT_TRUE(structure.has_floor);
  const std::vector<float> chair =
      ClusterFeatures(room.points, normals, room.Indices(kBoxA), structure);
  const std::vector<float> table =
      ClusterFeatures(room.points, normals, room.Indices(kBoxB), structure);
  ASSERT_EQ(chair.size(), ClusterFeatureNames().size());
  for (float v : chair) EXPECT_TRUE(std::isfinite(v));
  const auto index = [](const std::string& name) {
    const auto& names = ClusterFeatureNames();
    return std::find(names.begin(), names.end(), name) - names.begin();
  };
  EXPECT_NEAR(chair[index("top_m")], 0.9, 0.05);  // The 99th percentile.
  EXPECT_NEAR(table[index("bottom_m")], 0.75, 0.02);
  EXPECT_NEAR(table[index("length_m")], 1.2, 0.05);
  EXPECT_NEAR(table[index("width_m")], 0.8, 0.05);
  EXPECT_GT(table[index("horizontal_share")], 0.95);

  // Regression: horizontal points only above the 99th height percentile (a real scan's lamp
  // shade) once gave a negative histogram size.
  SyntheticRoom pole;
  AddRectangle(Vector3f(0, 0, 0), Vector3f(5, 0, 0), Vector3f(0, 5, 0), kFloorPart, &rng, &pole);
  AddRectangle(Vector3f(2, 2, 0.1f), Vector3f(1, 0, 0), Vector3f(0, 0, 1), kBoxA, &rng, &pole);
  AddRectangle(Vector3f(2.4f, 2.5f, 1.3f), Vector3f(0.075f, 0, 0), Vector3f(0, 0.075f, 0), kBoxA,
               &rng, &pole);
  const Points pole_normals = EstimateNormals(pole.points);
  const StructureResult pole_structure =
      RemoveStructure(pole.points, pole_normals, StructureOptions());
  const std::vector<float> f =
      ClusterFeatures(pole.points, pole_normals, pole.Indices(kBoxA), pole_structure);
  EXPECT_NEAR(f[index("main_surface_m")], 1.3, 0.05);
}

}  // namespace
}  // namespace caoa
