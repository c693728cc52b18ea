#include "caoa/sim/cad_generator.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "caoa/geometry/chamfer.h"
#include "caoa/geometry/sampling.h"
#include "caoa/io/categories.h"
#include "caoa/sim/cad_shapes.h"
#include "caoa/testing/testing.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"
#include "caoa/util/random.h"
#include "caoa/util/string.h"

namespace caoa {
namespace {

namespace shapes = cad_shapes;

// ----------------------------------------------------------------------------------------------
// Helpers.

// Directed edges without exactly one opposite twin (or used twice in one direction): zero for a
// union of closed, consistently wound surfaces.
int CountOpenOrInconsistentEdges(const TriangleMesh& mesh) {
  std::map<std::pair<int, int>, int> directed;
  for (const Vector3i& f : mesh.faces) {
    for (int k = 0; k < 3; ++k) ++directed[{f[k], f[(k + 1) % 3]}];
  }
  int bad = 0;
  for (const auto& [edge, count] : directed) {
    const auto twin = directed.find({edge.second, edge.first});
    if (count != 1 || twin == directed.end() || twin->second != 1) ++bad;
  }
  return bad;
}

double SmallestTriangleArea(const TriangleMesh& mesh) {
  double smallest = std::numeric_limits<double>::infinity();
  for (const Vector3i& f : mesh.faces) {
    const Vector3d a = mesh.vertices[f[0]].cast<double>();
    const Vector3d ab = mesh.vertices[f[1]].cast<double>() - a;
    const Vector3d ac = mesh.vertices[f[2]].cast<double>() - a;
    smallest = std::min(smallest, 0.5 * ab.cross(ac).norm());
  }
  return smallest;
}

Points RotatedAboutY(const Points& points, double degrees) {
  const Eigen::Matrix3f rotation =
      Eigen::AngleAxisd(degrees * M_PI / 180.0, Eigen::Vector3d::UnitY())
          .toRotationMatrix()
          .cast<float>();
  Points out;
  out.reserve(points.size());
  for (const Vector3f& p : points) out.push_back(rotation * p);
  return out;
}

// How far a rotation about Y is from mapping the surface onto itself: the CD-L1 between the
// rotated sample A and an independent sample B of the same surface, minus the CD-L1 between A and
// B unrotated. The subtraction removes the sampling floor (about the mean point spacing, ~1% of
// the diagonal), so an exact symmetry scores ~0 (|excess| < 3e-4 from sampling noise and
// polygonal circles) and an asymmetry scores its extra distance. Units: the unit diagonal of the
// normalised model.
class SymmetryProbe {
 public:
  SymmetryProbe(const TriangleMesh& mesh, uint64_t seed, size_t count = 5000) {
    Rng rng(seed);
    a_ = SampleSurfaceUniform(mesh, count, &rng);
    b_ = SampleSurfaceUniform(mesh, count, &rng);
    floor_ = ComputeChamfer(a_, b_).l1;
  }
  double Excess(double degrees) const {
    return ComputeChamfer(RotatedAboutY(a_, degrees), b_).l1 - floor_;
  }
  double floor() const { return floor_; }

 private:
  Points a_, b_;
  double floor_ = 0.0;
};

// Symmetric within 0.05% of the diagonal; broken when above 0.2% (the weakest asymmetric
// models, washers and cabinets whose fronts are the only asymmetric parts, score about 0.35%;
// chairs score more than 1%).
constexpr double kSymmetryTolerance = 5e-4;
constexpr double kBrokenSymmetry = 2e-3;

std::vector<std::string> CategoryNames() {
  std::vector<std::string> out;
  for (const CadCategory& c : AllCadCategories()) out.push_back(c.name);
  return out;
}

std::vector<std::string> VariantTokens(const std::string& variant) { return Split(variant, '/'); }

// Mean z of the points in the top `share` of the height: the side the tallest parts stand on.
float MeanZOfTopPoints(const Points& points, float share) {
  std::vector<float> ys;
  for (const Vector3f& p : points) ys.push_back(p.y());
  std::sort(ys.begin(), ys.end());
  const float cut = ys[static_cast<size_t>((1.0f - share) * (ys.size() - 1))];
  double sum = 0.0;
  int n = 0;
  for (const Vector3f& p : points) {
    if (p.y() >= cut) {
      sum += p.z();
      ++n;
    }
  }
  return static_cast<float>(sum / std::max(1, n));
}

// The default library, generated once for the tests that inspect it.
const std::vector<CadModel>& DefaultLibrary() {
  static const std::vector<CadModel> library = GenerateCadLibrary(CadLibraryOptions());
  return library;
}

CadLibraryOptions SmallOptions() {
  CadLibraryOptions options;
  options.seed = 17;
  options.models_per_large_category = 2;
  options.models_per_small_category = 1;
  options.test_fraction = 0.5;
  return options;
}

// ----------------------------------------------------------------------------------------------
// Primitives.

TEST(CadShapes, PrimitivesAreClosedOutwardAndNonDegenerate) {
  const std::vector<std::pair<std::string, TriangleMesh>> parts = {
      {"box", shapes::Box({0, 0, 0}, {1, 2, 3})},
      {"oriented box", shapes::OrientedBox({1, 1, 1}, shapes::RotationX(0.3f), {0.1f, 0.2f, 0.3f})},
      {"slab", shapes::Slab({0.5f, 0.3f, 0.1f}, 0.0f, 0.2f, 3)},
      {"bevelled slab", shapes::Slab({0.5f, 0.3f, 0.1f}, 0.0f, 0.2f, 3, 0.05f)},
      {"sharp slab", shapes::Slab({0.5f, 0.3f, 0.0f}, 0.0f, 0.2f, 3)},
      {"cylinder", shapes::Cylinder({0, 0, 0}, 0.2f, 1.0f, 6)},
      {"frustum", shapes::Cylinder({0, 0, 0}, 0.2f, 1.0f, 6, 0.1f)},
      {"panel", shapes::PanelXY({0, 1, 0}, 0.4f, 0.3f, 0.05f, 0.02f, 3, 0.005f)},
      {"tube", shapes::Tube(shapes::RoundedPath({{0, 0, 0}, {0, 1, 0}, {1, 1, 0.5f}}, 0.2f, 4),
                            0.03f, 2)},
      {"rod", shapes::Rod({0, 0, 0}, {0.3f, 0.4f, 0.5f}, 0.02f, 2)},
      {"ring", shapes::Tube({{1, 0, 0}, {0, 0, 1}, {-1, 0, 0}, {0, 0, -1}}, 0.1f, 2, true)},
      {"torus", shapes::Torus({0, 0.5f, 0}, 0.3f, 0.05f, 6, 2)},
      {"sphere", shapes::Sphere({0, 0, 0}, 0.5f, 4)},
      {"container", [] {
         shapes::LoftSection outer_bottom{{0.3f, 0.2f, 0.05f}, 0.0f};
         shapes::LoftSection outer_top{{0.35f, 0.25f, 0.06f}, 0.5f};
         shapes::LoftSection inner_top{{0.33f, 0.23f, 0.04f}, 0.5f};
         shapes::LoftSection inner_bottom{{0.28f, 0.18f, 0.03f}, 0.02f};
         return shapes::Loft({outer_bottom, outer_top, inner_top, inner_bottom}, 3);
       }()},
  };
  for (const auto& [name, part] : parts) {
    SCOPED_TRACE(name);
    ASSERT_NO_THROW(part.Check());
    EXPECT_EQ(CountOpenOrInconsistentEdges(part), 0);
    EXPECT_GT(shapes::SignedVolume(part), 0.0);
    EXPECT_GT(SmallestTriangleArea(part), 1e-9);
  }
}

TEST(CadShapes, PrimitiveVolumesMatchTheirGeometry) {
  EXPECT_NEAR(shapes::SignedVolume(shapes::Box({0, 0, 0}, {1, 2, 3})), 6.0, 1e-9);
  // A 24-gon of radius r has area 12 r^2 sin(2 pi / 24) (vertices on the circle).
  const double r = 0.2, polygon_area = 12 * r * r * std::sin(2 * M_PI / 24);
  EXPECT_NEAR(shapes::SignedVolume(shapes::Cylinder({0, 0, 0}, 0.2f, 1.0f, 6)), polygon_area, 1e-6);
  EXPECT_NEAR(shapes::SignedVolume(shapes::Sphere({0, 0, 0}, 1.0f, 8)), 4.0 / 3.0 * M_PI, 0.15);
  const double torus = 2 * M_PI * M_PI * 0.3 * 0.05 * 0.05;
  EXPECT_NEAR(shapes::SignedVolume(shapes::Torus({0, 0, 0}, 0.3f, 0.05f, 8, 4)), torus,
              0.05 * torus);
}

TEST(CadShapes, RotatedCopiesAreExactAndMirrorsStayOutward) {
  const TriangleMesh part = shapes::Slab({0.5f, 0.3f, 0.1f}, 0.0f, 0.2f, 3, 0.0f, 0.7f, 0.2f);
  TriangleMesh turned = part;
  for (int i = 0; i < 4; ++i) turned = shapes::RotatedY90(turned);
  EXPECT_EQ(turned.vertices, part.vertices);
  const TriangleMesh half = shapes::RotatedY180(part);
  EXPECT_EQ(shapes::RotatedY180(half).vertices, part.vertices);
  EXPECT_FLOAT_EQ(half.vertices[0].x(), -part.vertices[0].x());
  const TriangleMesh mirrored = shapes::MirroredX(part);
  EXPECT_NEAR(shapes::SignedVolume(mirrored), shapes::SignedVolume(part), 1e-9);
  // A round outline is exactly 4-fold: the quarter turn permutes its points.
  const Points ring = shapes::OutlineRing(shapes::RoundedRect::Circle(1.0f), 0.0f, 5);
  std::set<std::pair<float, float>> original, quarter;
  for (const Vector3f& p : ring) {
    original.insert({p.x(), p.z()});
    quarter.insert({p.z(), -p.x()});
  }
  EXPECT_EQ(original, quarter);
}

// ----------------------------------------------------------------------------------------------
// Categories.

TEST(CadCategories, CoverTheNineBenchmarkGroupsWithRealSynsets) {
  const std::vector<CadCategory>& categories = AllCadCategories();
  std::set<std::string> names, synsets;
  std::set<BenchmarkClass> classes;
  for (const CadCategory& c : categories) {
    names.insert(c.name);
    synsets.insert(c.synset);
    classes.insert(BenchmarkClassOfSynset(c.synset));
    EXPECT_EQ(c.synset.size(), 8u) << c.name;
    EXPECT_TRUE((c.median_extent_m.array() > 0.0f).all()) << c.name;
    EXPECT_TRUE((c.extent_spread.array() > 0.0f).all() && (c.extent_spread.array() <= 0.5f).all())
        << c.name;
    EXPECT_EQ(&FindCadCategory(c.name), &c);
  }
  EXPECT_EQ(names.size(), categories.size());
  EXPECT_EQ(synsets.size(), categories.size());
  EXPECT_EQ(static_cast<int>(classes.size()), kNumBenchmarkClasses);
  EXPECT_EQ(FindCadCategory("chair").synset, "03001627");
  EXPECT_EQ(FindCadCategory("trashbin").synset, "02747177");
  EXPECT_EQ(BenchmarkClassOfSynset(FindCadCategory("bed").synset), BenchmarkClass::kOther);
  // The calibration of the README: chair 0.53 / 0.84 / 0.56 m.
  EXPECT_TRUE(FindCadCategory("chair").median_extent_m.isApprox(Vector3f(0.53f, 0.84f, 0.56f)));
  EXPECT_THROW(FindCadCategory("spaceship"), Error);
  EXPECT_THROW(GenerateCadModel("spaceship", 1), Error);
}

// ----------------------------------------------------------------------------------------------
// Single models.

TEST(CadModel, SameSeedGivesTheSameModelAndDifferentSeedsDiffer) {
  for (const std::string& name : CategoryNames()) {
    SCOPED_TRACE(name);
    const CadModel a = GenerateCadModel(name, 42);
    const CadModel b = GenerateCadModel(name, 42);
    const CadModel c = GenerateCadModel(name, 43);
    EXPECT_EQ(a.model_id, b.model_id);
    EXPECT_EQ(a.variant, b.variant);
    EXPECT_EQ(a.symmetry, b.symmetry);
    EXPECT_EQ(a.mesh.vertices, b.mesh.vertices);
    EXPECT_EQ(a.mesh.faces, b.mesh.faces);
    EXPECT_NE(a.model_id, c.model_id);
    EXPECT_NE(a.mesh.vertices, c.mesh.vertices);
    EXPECT_EQ(a.synset, FindCadCategory(name).synset);
    EXPECT_EQ(a.category, name);
  }
  EXPECT_NE(GenerateCadModel("chair", 5).model_id, GenerateCadModel("table", 5).model_id);
}

TEST(CadModel, IdsAre32LowercaseHexDigits) {
  const CadModel model = GenerateCadModel("sofa", 9);
  ASSERT_EQ(model.model_id.size(), 32u);
  for (char c : model.model_id) {
    EXPECT_TRUE((c >= '0' && c <= '9') || (c >= 'a' && c <= 'f')) << c;
  }
  EXPECT_EQ(model.Key(), "04256520_" + model.model_id);
}

TEST(CadModel, EveryCategoryGivesValidClosedNormalisedMeshes) {
  for (const std::string& name : CategoryNames()) {
    for (uint64_t seed = 0; seed < 25; ++seed) {
      SCOPED_TRACE(StrCat(name, " seed ", seed));
      const CadModel model = GenerateCadModel(name, seed);
      ASSERT_NO_THROW(model.mesh.Check());  // Faces in range, finite vertices.
      EXPECT_EQ(CountOpenOrInconsistentEdges(model.mesh), 0);
      EXPECT_GT(SmallestTriangleArea(model.mesh), 1e-10);
      EXPECT_GT(shapes::SignedVolume(model.mesh), 0.0);
      EXPECT_GE(model.mesh.NumFaces(), 24u);
      EXPECT_LE(model.mesh.NumFaces(), 6000u);
      const Aabb box = Aabb::FromPoints(model.mesh.vertices);
      EXPECT_NEAR(box.Extent().norm(), 1.0, 1e-5);
      EXPECT_LT(box.Center().norm(), 1e-5);
      EXPECT_TRUE(model.bbox_half_extent.isApprox(0.5f * box.Extent(), 1e-6f));
      EXPECT_LT((model.bbox_center - box.Center()).norm(), 1e-6);
      EXPECT_EQ(VariantTokens(model.variant).front(), name);
      EXPECT_EQ(model.split, "train");
    }
  }
}

// Checks the label against the geometry: rotations the label claims map the surface onto
// itself, and the next stronger symmetry does not hold (so the label is not an understatement).
void ExpectSymmetryLabelIsTrue(const CadModel& model, uint64_t seed) {
  SCOPED_TRACE(StrCat(model.variant, " ", SymmetryLabel(model.symmetry)));
  const SymmetryProbe probe(model.mesh, seed);
  switch (model.symmetry) {
    case Symmetry::kRotateInf:
      for (double angle : {23.0, 90.0, 137.0, 251.0}) {
        EXPECT_LT(probe.Excess(angle), kSymmetryTolerance) << angle << " degrees";
      }
      break;
    case Symmetry::kRotate4:
      for (double angle : {90.0, 180.0, 270.0}) {
        EXPECT_LT(probe.Excess(angle), kSymmetryTolerance) << angle << " degrees";
      }
      EXPECT_GT(probe.Excess(37.0), kBrokenSymmetry) << "4-fold model is rotation-invariant";
      break;
    case Symmetry::kRotate2:
      EXPECT_LT(probe.Excess(180.0), kSymmetryTolerance);
      EXPECT_GT(probe.Excess(90.0), kBrokenSymmetry) << "2-fold model is 4-fold";
      break;
    case Symmetry::kNone:
      EXPECT_GT(probe.Excess(180.0), kBrokenSymmetry) << "asymmetric model is 2-fold";
      break;
  }
}

TEST(CadModel, SymmetryLabelsAreTrue) {
  // Four models of every (category, label) pair that occurs in the default library. (Run over
  // all 2100 default models once, the worst symmetric excess was 2.4e-4, the weakest broken
  // symmetry 2.7e-3 and the weakest asymmetric model 3.4e-3.)
  std::map<std::pair<std::string, Symmetry>, int> tested;
  int count = 0;
  for (const CadModel& model : DefaultLibrary()) {
    int& n = tested[{model.category, model.symmetry}];
    if (n >= 4) continue;
    ++n;
    ExpectSymmetryLabelIsTrue(model, 1000 + count++);
  }
  EXPECT_GE(tested.size(), 26u);
  EXPECT_GE(count, 90);
}

TEST(CadModel, SymmetryProbeSeparatesSymmetricFromAsymmetricShapes) {
  // The probe itself: a centred box is 2-fold, a box with a block on one side is not.
  TriangleMesh box = shapes::Box({-0.4f, 0, -0.2f}, {0.4f, 0.5f, 0.2f});
  NormalizeToShapeNetFrame(&box);
  const SymmetryProbe symmetric(box, 1);
  EXPECT_LT(std::abs(symmetric.Excess(180.0)), kSymmetryTolerance);
  EXPECT_GT(symmetric.Excess(90.0), kBrokenSymmetry);
  TriangleMesh lopsided = shapes::Box({-0.4f, 0, -0.2f}, {0.4f, 0.5f, 0.2f});
  lopsided.Append(shapes::Box({-0.4f, 0.5f, 0.1f}, {0.4f, 0.9f, 0.2f}));
  NormalizeToShapeNetFrame(&lopsided);
  EXPECT_GT(SymmetryProbe(lopsided, 2).Excess(180.0), kBrokenSymmetry);
}

TEST(CadModel, BacksAndHeadboardsAreTowardsPlusZ) {
  int checked = 0;
  for (const CadModel& model : DefaultLibrary()) {
    const std::vector<std::string> tokens = VariantTokens(model.variant);
    const auto has = [&](const std::string& t) {
      return std::find(tokens.begin(), tokens.end(), t) != tokens.end();
    };
    const bool backed = (model.category == "chair" && !has("stool")) ||
                        (model.category == "sofa" && !has("ottoman")) ||
                        (model.category == "bed" && !has("no_headboard"));
    if (!backed) continue;
    Rng rng(checked);
    const Points points = SampleSurfaceUniform(model.mesh, 3000, &rng);
    EXPECT_GT(MeanZOfTopPoints(points, 0.1f), 0.05f) << model.variant;
    ++checked;
  }
  EXPECT_GT(checked, 500);
}

// The frame the procedural models follow is that of the real ShapeNet models: a real chair's
// backrest is at +Z too.
TEST(CadModel, RealChairBacksAreTowardsPlusZ) {
  CAOA_REQUIRE_REAL_DATA();
  int chairs = 0;
  for (const CadLibraryEntry& entry : ListCadLibrary(RealDataDir() + "/shapenet")) {
    if (entry.synset != "03001627") continue;
    SCOPED_TRACE(entry.Key());
    ++chairs;
    Rng rng(3);
    const Points points = SampleSurfaceUniform(LoadCadModel(entry).mesh, 3000, &rng);
    EXPECT_GT(MeanZOfTopPoints(points, 0.1f), 0.05f);
  }
  EXPECT_EQ(chairs, 4);
}

// ----------------------------------------------------------------------------------------------
// The library.

TEST(CadLibrary, DefaultLibraryIsFastLargeAndSplitByModel) {
  const auto start = std::chrono::steady_clock::now();
  const std::vector<CadModel> library = GenerateCadLibrary(CadLibraryOptions());
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  size_t faces = 0;
  for (const CadModel& m : library) faces += m.mesh.NumFaces();
  std::printf("[ cad ] default library: %zu models in %.2f s, %zu faces per model on average\n",
              library.size(), seconds, faces / library.size());  // Timing logged only.

  const CadLibraryOptions options;
  std::map<std::string, int> per_category, test_per_category;
  std::set<std::string> keys;
  for (const CadModel& m : library) {
    ++per_category[m.category];
    if (m.split == "test") ++test_per_category[m.category];
    EXPECT_TRUE(m.split == "test" || m.split == "train");
    keys.insert(m.Key());
  }
  EXPECT_EQ(keys.size(), library.size());
  for (const CadCategory& c : AllCadCategories()) {
    const bool large = c.name == "chair" || c.name == "table" || c.name == "cabinet" ||
                       c.name == "sofa" || c.name == "bookshelf";
    const int expected =
        large ? options.models_per_large_category : options.models_per_small_category;
    EXPECT_EQ(per_category[c.name], expected) << c.name;
    EXPECT_EQ(test_per_category[c.name], std::lround(options.test_fraction * expected)) << c.name;
  }
  // The same options give the same library, split included.
  ASSERT_EQ(DefaultLibrary().size(), library.size());
  for (size_t i = 0; i < library.size(); ++i) {
    ASSERT_EQ(library[i].Key(), DefaultLibrary()[i].Key());
    ASSERT_EQ(library[i].split, DefaultLibrary()[i].split);
  }
  // A different seed gives different models.
  CadLibraryOptions other = SmallOptions();
  other.seed = options.seed + 1;
  EXPECT_EQ(keys.count(GenerateCadLibrary(other).front().Key()), 0u);
}

TEST(CadLibrary, DistinctModelsHaveDistinctGeometryAndProportions) {
  std::set<std::vector<float>> boxes;
  std::map<std::string, std::vector<float>> aspect;
  for (const CadModel& m : DefaultLibrary()) {
    boxes.insert({m.bbox_half_extent.x(), m.bbox_half_extent.y(), m.bbox_half_extent.z(),
                  static_cast<float>(m.mesh.NumFaces())});
    aspect[m.category].push_back(m.bbox_half_extent.x() / m.bbox_half_extent.y());
  }
  EXPECT_EQ(boxes.size(), DefaultLibrary().size());
  for (const auto& [category, values] : aspect) {
    const auto [lo, hi] = std::minmax_element(values.begin(), values.end());
    EXPECT_GT(*hi / *lo, 1.5f) << category << ": proportions barely vary";
  }
}

TEST(CadLibrary, CategoriesContainTheirVariants) {
  std::map<std::string, std::set<std::string>> tokens;
  for (const CadModel& m : DefaultLibrary()) {
    for (const std::string& t : VariantTokens(m.variant)) tokens[m.category].insert(t);
  }
  const std::map<std::string, std::vector<std::string>> required = {
      {"chair",
       {"arms", "no_arms", "legs", "swivel", "sled", "pedestal", "solid", "padded", "slatted",
        "ladder", "stool", "casters", "cushion"}},
      {"table",
       {"rectangular", "oval", "square", "round", "legs", "pedestal", "panel_ends", "twin_pedestal",
        "cross_base", "tripod", "desk", "drawer_pedestal", "corner_desk", "shelf", "apron",
        "stretcher"}},
      {"sofa",
       {"straight", "l_shaped", "ottoman", "arms", "no_arms", "back_cushions", "rolled_arms",
        "box_arms", "legs", "1_seats", "4_seats"}},
      {"bookshelf",
       {"closed", "closed_plinth", "open", "frame", "cubes", "ladder", "back_panel", "1_dividers"}},
      {"cabinet",
       {"tall", "low", "plinth", "legs", "no_base", "top_slab", "1_doors", "2_doors",
        "drawers_over_doors", "open_over_doors", "drawer_columns", "upstand"}},
      {"display", {"monitor", "tv_feet", "tv_pedestal", "wall_mounted", "crt", "round_foot"}},
      {"trashbin",
       {"round", "rectangular", "square", "oval", "open", "flat_lid", "dome_lid", "side_handles",
        "open_lid", "pedal", "tapered"}},
      {"bathtub", {"built_in", "freestanding", "freestanding_offset", "claw_feet", "plinth"}},
      {"bed",
       {"single", "double", "king", "platform", "legs", "no_headboard", "panel_headboard",
        "padded_headboard", "slatted_headboard", "footboard", "blanket"}},
      {"file_cabinet", {"vertical", "lateral", "mobile_pedestal", "labels"}},
      {"lamp", {"table", "floor", "square", "rectangular", "desk_arm", "vase_base"}},
      {"box",
       {"rectangular", "square", "round", "oval", "arch_handle", "four_handles", "open_lid",
        "side_handles"}},
      {"bag", {"backpack", "messenger", "tote"}},
      {"printer", {"laser", "inkjet", "multifunction"}},
      {"washer", {"front_loader", "top_loader", "stacked"}},
  };
  for (const auto& [category, needed] : required) {
    for (const std::string& t : needed) {
      EXPECT_TRUE(tokens[category].count(t)) << category << " lacks variant '" << t << "'";
    }
  }
}

TEST(CadLibrary, SymmetryFrequenciesArePlausible) {
  std::map<std::string, std::map<Symmetry, double>> share;
  std::map<std::string, int> count;
  for (const CadModel& m : DefaultLibrary()) {
    share[m.category][m.symmetry] += 1.0;
    ++count[m.category];
  }
  for (auto& [category, shares] : share) {
    for (auto& [symmetry, value] : shares) value /= count[category];
  }
  // Real tables (2615): 48% 2-fold, 16% 4-fold, 5% rotation-invariant, 31% asymmetric.
  EXPECT_NEAR(share["table"][Symmetry::kRotate2], 0.48, 0.1);
  EXPECT_NEAR(share["table"][Symmetry::kRotate4], 0.16, 0.07);
  EXPECT_NEAR(share["table"][Symmetry::kRotateInf], 0.05, 0.04);
  EXPECT_NEAR(share["table"][Symmetry::kNone], 0.31, 0.1);
  EXPECT_GT(share["chair"][Symmetry::kNone], 0.9);     // Real: 98%.
  EXPECT_LT(share["trashbin"][Symmetry::kNone], 0.3);  // Real: 12%.
  EXPECT_GT(share["trashbin"][Symmetry::kRotateInf], 0.08);
  EXPECT_GT(share["lamp"][Symmetry::kRotateInf], 0.5);              // Real: 67%.
  EXPECT_NEAR(share["bookshelf"][Symmetry::kRotate2], 0.17, 0.08);  // Real: 16%.
  for (const char* category : {"cabinet", "display", "printer", "washer", "bag", "file_cabinet"}) {
    EXPECT_EQ(share[category][Symmetry::kNone], 1.0) << category;
  }
}

TEST(CadLibrary, RegeneratedLibraryIsByteIdenticalOnDisk) {
  ScopedTempDir dir;
  WriteCadLibrary(dir.path(), GenerateCadLibrary(SmallOptions()));
  const std::vector<CadLibraryEntry> entries = ListCadLibrary(dir.path());
  ASSERT_EQ(entries.size(), 5u * 2 + 10u * 1);
  // Regenerating and rewriting gives byte-identical files.
  ScopedTempDir again;
  WriteCadLibrary(again.path(), GenerateCadLibrary(SmallOptions()));
  EXPECT_EQ(ReadFileToString(dir.File("caoa_library.json")),
            ReadFileToString(again.File("caoa_library.json")));
  for (const CadLibraryEntry& entry : entries) {
    const std::string relative = entry.obj_path.substr(dir.path().size());
    EXPECT_EQ(ReadFileToString(entry.obj_path), ReadFileToString(again.path() + relative));
  }
}

TEST(CadLibrary, OptionsAreChecked) {
  CadLibraryOptions options = SmallOptions();
  options.test_fraction = 1.5;
  EXPECT_THROW(GenerateCadLibrary(options), InputError);
  options = SmallOptions();
  options.models_per_small_category = 0;
  EXPECT_THROW(options.Check(), InputError);
  options = SmallOptions();
  options.test_fraction = 0.0;
  for (const CadModel& m : GenerateCadLibrary(options)) EXPECT_EQ(m.split, "train");
}

}  // namespace
}  // namespace caoa
