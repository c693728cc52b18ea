// `caoa view`'s page builder (viewer_page.h) on a tiny result written by the align outputs'
// own writer: the embedded data (objects, geometry, ground truth and errors against the
// thresholds), the refusals of missing or malformed result files (InputError naming the file),
// atomic pages, the decimation; and the real scene0000_00 with its ground truth as the result
// (../shared/data/real; skipped when absent).
#include "caoa/pipeline/viewer_page.h"

#include <gtest/gtest.h>

#include <cmath>

#include "caoa/geometry/primitives.h"
#include "caoa/io/cad_library.h"
#include "caoa/io/json.h"
#include "caoa/io/ply.h"
#include "caoa/pipeline/outputs.h"
#include "caoa/pipeline/viewer_script.h"
#include "caoa/testing/testing.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"

namespace caoa {
namespace {

const char* kScan = "scene9000_00";
const char* kChair = "03001627_00000000000000000000000000000c01";
const char* kTable = "04379243_00000000000000000000000000000a01";

CadModel Model(const std::string& key, const Vector3f& half) {
  CadModel model;
  model.synset = key.substr(0, 8);
  model.model_id = key.substr(9);
  model.category = model.synset == "03001627" ? "chair" : "table";
  model.variant = "test box";
  model.mesh = MakeBox(-half, half);
  ComputeModelBox(&model);
  return model;
}

// A grid of `n` x `n` quads on z = 0 (2 n^2 triangles), coloured by position.
TriangleMesh Grid(int n, float size) {
  TriangleMesh mesh;
  for (int y = 0; y <= n; ++y) {
    for (int x = 0; x <= n; ++x) {
      mesh.vertices.emplace_back(size * x / n, size * y / n, 0.0f);
      mesh.vertex_colors.emplace_back(static_cast<float>(x) / n, static_cast<float>(y) / n, 0.5f);
    }
  }
  for (int y = 0; y < n; ++y) {
    for (int x = 0; x < n; ++x) {
      const int a = y * (n + 1) + x;
      mesh.faces.emplace_back(a, a + 1, a + n + 2);
      mesh.faces.emplace_back(a, a + n + 2, a + n + 1);
    }
  }
  return mesh;
}

Pose9 PoseAt(double x, double y, double yaw_deg, double scale) {
  const double half = yaw_deg * M_PI / 360.0;
  // ShapeNet is y-up, the scan z-up: a quarter turn about x, then the yaw about z.
  const Eigen::Quaterniond q = Eigen::Quaterniond(std::cos(half), 0, 0, std::sin(half)) *
                               Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Vector3d::UnitX()));
  return Pose9(Vector3d(x, y, 0.4), q, Vector3d::Constant(scale));
}

// A tiny `caoa align` result: a library of two box models, a 6 x 6 m scan, two objects (a chair
// with a completion, a table), written by WriteSceneAlignment; and an annotation whose chair is
// where the prediction put it and whose table is 0.5 m away.
struct TinyResult {
  ScopedTempDir dir;
  std::string library, scan_dir, result, annotation;
  SceneAlignment alignment;

  TinyResult() {
    library = dir.File("library");
    WriteCadLibrary(library, {Model(kChair, Vector3f(0.3f, 0.45f, 0.3f)),
                              Model(kTable, Vector3f(0.6f, 0.4f, 0.4f))});
    scan_dir = dir.File(std::string("scans/") + kScan);
    CreateDirectories(scan_dir);
    const TriangleMesh scan = Grid(60, 6.0f);
    WritePlyMesh(JoinPaths(scan_dir, std::string(kScan) + "_vh_clean_2.ply"), scan);
    CadPool pool(library);
    alignment.scan_id = kScan;
    for (const auto& [key, pose] : {std::pair<std::string, Pose9>{kChair, PoseAt(1, 1, 30, 1)},
                                    std::pair<std::string, Pose9>{kTable, PoseAt(4, 3, 0, 1)}}) {
      ObjectAlignment object;
      object.instance_id = static_cast<int>(alignment.objects.size()) + 5;
      object.label = key == kChair ? "chair" : "table";
      object.catid_cad = key.substr(0, 8);
      object.id_cad = key.substr(9);
      object.scan_from_cad = pose;
      object.benchmark_pose =
          BenchmarkPoseFromScanFromCad(pose.Matrix(), pool.Model(key)->bbox_center.cast<double>());
      object.retrieval_similarity = 0.9;
      object.num_object_points = 100;
      if (key == kChair) {
        for (int i = 0; i < 50; ++i) object.completed.emplace_back(1.0f, 1.0f, 0.01f * i);
      }
      alignment.objects.push_back(object);
    }
    result = dir.File("result");
    SceneOutputOptions outputs;
    outputs.write_render = false;
    outputs.settings =
        Json{{"masks", "gt"}, {"context", true}, {"context_radius_m", 1.0}, {"library", library}};
    WriteSceneAlignment(result, alignment, scan, pool, "caoa", outputs);

    ScanAnnotation truth;
    truth.id_scan = kScan;
    for (size_t i = 0; i < alignment.objects.size(); ++i) {
      const ObjectAlignment& object = alignment.objects[i];
      const CadModel& model = *pool.Model(object.catid_cad + "_" + object.id_cad);
      AlignedModel aligned;
      aligned.catid_cad = object.catid_cad;
      aligned.id_cad = object.id_cad;
      aligned.world_from_cad = object.scan_from_cad;
      if (i == 1) aligned.world_from_cad.translation.x() += 0.5;
      aligned.bbox = model.bbox_half_extent.cast<double>();
      aligned.center = model.bbox_center.cast<double>();
      truth.aligned_models.push_back(aligned);
    }
    annotation = dir.File("full_annotations.json");
    WriteFullAnnotations(annotation, {truth});
  }
  std::string AlignmentJson() const {
    return JoinPaths(result, std::string("scans/") + kScan + "/alignment.json");
  }
  std::string Csv() const {
    return JoinPaths(result, std::string("predictions/") + kScan + ".csv");
  }
  std::string Completion() const {
    return JoinPaths(result, std::string("scans/") + kScan + "/completed/instance_5.ply");
  }
};

size_t DecodedBytes(const std::string& base64) {
  size_t padding = 0;
  if (!base64.empty() && base64.back() == '=') ++padding;
  if (base64.size() > 1 && base64[base64.size() - 2] == '=') ++padding;
  return base64.size() / 4 * 3 - padding;
}

// The page's data element, parsed.
Json PageData(const std::string& html) {
  const std::string open = "<script id=\"caoa-data\" type=\"application/json\">";
  const size_t begin = html.find(open);
  EXPECT_NE(begin, std::string::npos);
  const size_t end = html.find("</script>", begin);
  EXPECT_NE(end, std::string::npos);
  return Json::parse(html.substr(begin + open.size(), end - begin - open.size()));
}

TEST(ViewerPage, DataOfATinyResultHasEveryObjectItsGeometryAndItsErrors) {
  const TinyResult tiny;
  CadPool pool(tiny.library);
  const std::vector<ScanAnnotation> annotations = ReadScanAnnotations(tiny.annotation);
  ViewJobOptions options;
  options.result_dir = tiny.result;
  ViewerPage page;
  const Json data = Json::parse(
      ViewerSceneJson(tiny.result, kScan, tiny.scan_dir, pool, &annotations[0], options, &page));
  EXPECT_EQ(data["format"], "caoa-viewer-1");
  EXPECT_EQ(data["masks"], "gt");
  ASSERT_EQ(data["objects"].size(), 2u);
  EXPECT_EQ(page.objects, 2);
  EXPECT_TRUE(page.has_scan);
  // The scan: 61 x 61 vertices, 7,200 triangles, float32 xyz, uint32 indices, uint8 rgb.
  const Json& scan = data["scan"];
  EXPECT_EQ(scan["num_faces"], 7200);
  EXPECT_EQ(DecodedBytes(scan["vertices"]), 61u * 61u * 12u);
  EXPECT_EQ(DecodedBytes(scan["faces"]), 7200u * 12u);
  EXPECT_EQ(DecodedBytes(scan["colors"]), 61u * 61u * 3u);

  const Json& chair = data["objects"][0];
  EXPECT_EQ(chair["row"], 0);
  EXPECT_EQ(chair["instance_id"], 5);
  EXPECT_EQ(chair["category"], "chair");
  EXPECT_EQ(chair["catid_cad"].get<std::string>() + "_" + chair["id_cad"].get<std::string>(),
            kChair);
  EXPECT_EQ(chair["sym"], "__SYM_NONE");
  EXPECT_EQ(chair["color"], Json({0, 114, 189}));  // PaletteColor(0), as in render.png.
  EXPECT_NEAR(chair["scores"]["retrieval_similarity"].get<double>(), 0.9, 1e-12);
  EXPECT_TRUE(chair["has_mesh"].get<bool>());
  EXPECT_EQ(chair["model"], kChair);
  ASSERT_EQ(chair["matrix"].size(), 16u);  // Column-major: the translation is entries 12-14.
  EXPECT_NEAR(chair["matrix"][12].get<double>(), 1.0, 1e-12);
  EXPECT_NEAR(chair["matrix"][13].get<double>(), 1.0, 1e-12);
  // Each model once, in its CAD frame (MakeBox: 8 vertices, 12 triangles).
  ASSERT_EQ(data["models"].size(), 2u);
  EXPECT_EQ(DecodedBytes(data["models"][kChair]["vertices"]), 8u * 12u);
  EXPECT_EQ(DecodedBytes(data["models"][kChair]["faces"]), 12u * 12u);
  EXPECT_EQ(chair["completion"]["count"], 50);
  EXPECT_EQ(chair["context_box"]["source"], "model");  // The scan has no aggregation.
  EXPECT_EQ(chair["context_box"]["corners"].size(), 24u);
  EXPECT_TRUE(data["objects"][1]["completion"].is_null());

  // The chair is where the annotation has it: counted, zero errors. The table is 0.5 m off.
  EXPECT_TRUE(chair["truth"]["counted"].get<bool>());
  EXPECT_EQ(chair["truth"]["model_index"], 0);
  EXPECT_NEAR(chair["truth"]["errors"]["translation_m"].get<double>(), 0.0, 1e-6);
  EXPECT_TRUE(chair["truth"]["pass"]["rotation"].get<bool>());
  const Json& table = data["objects"][1]["truth"];
  EXPECT_FALSE(table["counted"].get<bool>());
  EXPECT_EQ(table["model_index"], 1);
  EXPECT_NEAR(table["errors"]["translation_m"].get<double>(), 0.5, 1e-6);
  EXPECT_FALSE(table["pass"]["translation"].get<bool>());
  EXPECT_TRUE(table["pass"]["rotation"].get<bool>());
  EXPECT_TRUE(table["pass"]["scale"].get<bool>());
  EXPECT_EQ(data["ground_truth"]["aligned"], 1);
  ASSERT_EQ(data["ground_truth"]["models"].size(), 2u);
  EXPECT_TRUE(data["ground_truth"]["models"][0]["aligned"].get<bool>());
  EXPECT_EQ(data["ground_truth"]["models"][0]["prediction_row"], 0);
  EXPECT_FALSE(data["ground_truth"]["models"][1]["aligned"].get<bool>());
  EXPECT_EQ(page.ground_truth_aligned, 1);

  // Without a scan and an annotation: no scan layer, no truth.
  const Json bare = Json::parse(ViewerSceneJson(tiny.result, kScan, "", pool, nullptr, options));
  EXPECT_TRUE(bare["scan"].is_null());
  EXPECT_TRUE(bare["ground_truth"].is_null());
  EXPECT_TRUE(bare["objects"][0]["truth"].is_null());
}

TEST(ViewerPage, ReadsBackWhatTheAlignOutputsWrite) {
  const TinyResult tiny;
  std::string method, settings;
  const SceneAlignment read = ReadSceneAlignmentJson(tiny.AlignmentJson(), &method, &settings);
  EXPECT_EQ(method, "caoa");
  EXPECT_NE(settings.find("\"masks\":\"gt\""), std::string::npos);
  ASSERT_EQ(read.objects.size(), tiny.alignment.objects.size());
  for (size_t i = 0; i < read.objects.size(); ++i) {
    const ObjectAlignment& a = read.objects[i];
    const ObjectAlignment& b = tiny.alignment.objects[i];
    EXPECT_EQ(a.instance_id, b.instance_id);
    EXPECT_EQ(a.id_cad, b.id_cad);
    EXPECT_TRUE(a.scan_from_cad.Matrix().isApprox(b.scan_from_cad.Matrix(), 1e-12));
    EXPECT_TRUE(a.benchmark_pose.Matrix().isApprox(b.benchmark_pose.Matrix(), 1e-12));
  }
}

// The InputError of `call`, whose path must be `path`.
template <typename F>
void ExpectInputErrorNaming(F call, const std::string& path, const std::string& part = "") {
  try {
    call();
    ADD_FAILURE() << "no error; expected one naming " << path;
  } catch (const InputError& error) {
    EXPECT_EQ(error.path(), path) << error.what();
    if (!part.empty()) {
      EXPECT_NE(std::string(error.what()).find(part), std::string::npos) << error.what();
    }
  }
}

TEST(ViewerPage, MissingOrMalformedResultFilesNameTheFile) {
  const TinyResult tiny;
  CadPool pool(tiny.library);
  ViewJobOptions options;
  options.result_dir = tiny.result;
  const auto build = [&] {
    ViewerSceneJson(tiny.result, kScan, tiny.scan_dir, pool, nullptr, options);
  };
  const auto build_other = [&] {
    ViewerSceneJson(tiny.result, "scene9999_00", "", pool, nullptr, options);
  };
  ExpectInputErrorNaming(build_other, JoinPaths(tiny.result, "scans/scene9999_00/alignment.json"),
                         "no alignment");

  const std::string json = ReadFileToString(tiny.AlignmentJson());
  WriteTestFile(tiny.AlignmentJson(), json.substr(0, json.size() / 2));
  ExpectInputErrorNaming(build, tiny.AlignmentJson());
  Json document = Json::parse(json);
  document["objects"][1]["sym"] = "__SYM_ROTATE_UP_7";
  WriteTestFile(tiny.AlignmentJson(), document.dump());
  ExpectInputErrorNaming(build, tiny.AlignmentJson(), "objects[1].sym");
  document = Json::parse(json);
  document["objects"][0]["scan_from_cad"]["rotation"] = {0, 0, 0, 0};
  WriteTestFile(tiny.AlignmentJson(), document.dump());
  ExpectInputErrorNaming(build, tiny.AlignmentJson(), "zero quaternion");
  WriteTestFile(tiny.AlignmentJson(), json);

  const std::string csv = ReadFileToString(tiny.Csv());
  WriteTestFile(tiny.Csv(), csv.substr(0, csv.rfind('\n', csv.size() - 2) + 1));  // One row less.
  ExpectInputErrorNaming(build, tiny.Csv(), "1 rows");
  std::remove(tiny.Csv().c_str());
  ExpectInputErrorNaming(build, tiny.Csv());
  WriteTestFile(tiny.Csv(), csv);

  WriteTestFile(tiny.Completion(), "ply\nformat ascii 1.0\nelement vertex 3\nend_header\n1 2\n");
  ExpectInputErrorNaming(build, tiny.Completion());
  std::remove(tiny.Completion().c_str());
  EXPECT_NO_THROW(build());  // A missing completion is no error: the object has none.

  options.annotation = tiny.dir.File("none.json");
  ExpectInputErrorNaming([&] { options.Check(); }, options.annotation, "not found");
  options.annotation.clear();
  options.result_dir = tiny.library;  // No scans/ folder.
  ExpectInputErrorNaming([&] { options.Check(); }, tiny.library, "not a `caoa align`");
}

TEST(ViewerPage, PageInlinesDataAndScriptAndEscapesTheDataElement) {
  const std::string html =
      ViewerPageHtml("caoa view: <a&b>", "{\"label\":\"</script><b>\"}", "var x = 1;");
  EXPECT_NE(html.find("<title>caoa view: &lt;a&amp;b&gt;</title>"), std::string::npos);
  EXPECT_EQ(PageData(html)["label"], "</script><b>");  // "<\/" in the page, the same string.
  EXPECT_NE(html.find("<script>\nvar x = 1;\n</script>"), std::string::npos);
}

TEST(ViewerPage, JobWritesOnePageAtomicallyWithThreeJsInside) {
  if (*ViewerScriptText() == '\0') {
    GTEST_SKIP() << "this build has no viewer script (web/node_modules missing at configure)";
  }
  const TinyResult tiny;
  ViewJobOptions options;
  options.result_dir = tiny.result;
  options.scans = {tiny.scan_dir};
  options.annotation = tiny.annotation;
  // No --library and a result without summary.json: the error says what to do.
  ExpectInputErrorNaming([&] { RunViewJob(options); }, JoinPaths(tiny.result, "summary.json"),
                         "--library");
  WriteTestFile(JoinPaths(tiny.result, "summary.json"),
                Json{{"settings", {{"library", tiny.library}}}}.dump());
  const ViewJobReport report = RunViewJob(options);
  ASSERT_EQ(report.pages.size(), 1u);
  const std::string page = JoinPaths(tiny.result, std::string("view/") + kScan + ".html");
  EXPECT_EQ(report.pages[0].path, page);
  const std::string html = ReadFileToString(page);
  EXPECT_EQ(html.size(), report.pages[0].bytes);
  EXPECT_EQ(PageData(html)["objects"].size(), 2u);
  EXPECT_NE(html.find("Three.js Authors"), std::string::npos);  // three.js's licence header.
  EXPECT_NE(html.find("Permission is hereby granted"), std::string::npos);
  EXPECT_EQ(html.find("<script src"), std::string::npos);  // Nothing is fetched.
  EXPECT_EQ(ListFiles(Dirname(page)).size(), 1u);

  // A malformed file of the result: an error naming it, the earlier page untouched, no
  // temporary file left.
  WriteTestFile(tiny.Completion(), "not a ply");
  ExpectInputErrorNaming([&] { RunViewJob(options); }, tiny.Completion());
  EXPECT_EQ(ReadFileToString(page), html);
  EXPECT_EQ(ListFiles(Dirname(page)).size(), 1u);
}

TEST(ViewerPage, DecimationKeepsTheSurfaceAndItsColours) {
  const TriangleMesh grid = Grid(100, 5.0f);                        // 20,000 triangles.
  EXPECT_EQ(DecimateForBrowser(grid, 20000).faces.size(), 20000u);  // Already small enough.
  const TriangleMesh small = DecimateForBrowser(grid, 5000);
  EXPECT_LE(small.faces.size(), 5000u);
  EXPECT_GE(small.faces.size(), 1000u);
  ASSERT_EQ(small.vertex_colors.size(), small.vertices.size());
  const Aabb before = Aabb::FromPoints(grid.vertices), after = Aabb::FromPoints(small.vertices);
  EXPECT_LT((before.min - after.min).norm(), 0.2f);
  EXPECT_LT((before.max - after.max).norm(), 0.2f);
  // Colours are averages of neighbours: the red ramp still runs along x.
  for (size_t v = 0; v < small.vertices.size(); ++v) {
    EXPECT_NEAR(small.vertex_colors[v].x(), small.vertices[v].x() / 5.0f, 0.08f);
  }
  TriangleMesh cloud;
  cloud.vertices = grid.vertices;
  EXPECT_LE(DecimateForBrowser(cloud, 1000).vertices.size(), 1000u);
}

// The real scene0000_00 with its S2C annotation as the result (every object at its annotated
// pose): the real mesh decimated, every annotated object counted with zero errors, the annotated
// models of the real ShapeNet sample drawn as meshes and the others as boxes.
TEST(ViewerPage, RealSceneWithItsGroundTruthAsTheResult) {
  CAOA_REQUIRE_REAL_DATA();
  const std::string real = RealDataDir();
  const std::string scan = JoinPaths(real, "scannet/scene0000_00");
  const std::vector<ScanAnnotation> annotations = ReadScanAnnotations(
      JoinPaths(real, "s2c_completion/per_scene/s2c_v2_completion_scene0000_00.json"));
  ASSERT_EQ(annotations.size(), 1u);
  const ScanAnnotation& truth = annotations[0];
  CadPool pool(JoinPaths(real, "shapenet_extra"));
  SceneAlignment alignment;
  alignment.scan_id = "scene0000_00";
  const Eigen::Matrix4d scan_from_world = truth.world_from_scan.InverseMatrix();
  for (const AlignedModel& model : truth.aligned_models) {
    ObjectAlignment object;
    object.instance_id = static_cast<int>(alignment.objects.size());
    object.label = "annotated";
    object.catid_cad = model.catid_cad;
    object.id_cad = model.id_cad;
    object.symmetry = model.sym;
    object.scan_from_cad = Pose9::FromMatrix(scan_from_world * model.world_from_cad.Matrix());
    object.benchmark_pose = BenchmarkPoseInScan(truth.world_from_scan, model);
    alignment.objects.push_back(object);
  }
  const ScopedTempDir dir;
  SceneOutputOptions outputs;
  outputs.write_render = false;
  outputs.write_scene_mesh = false;
  WriteSceneAlignment(dir.path(), alignment, TriangleMesh(), pool, "annotation", outputs);
  ViewJobOptions options;
  options.result_dir = dir.path();
  options.max_scan_faces = 40000;
  ViewerPage page;
  const Json data =
      Json::parse(ViewerSceneJson(dir.path(), "scene0000_00", scan, pool, &truth, options, &page));
  EXPECT_EQ(page.scan_original_faces, 153'587);  // The real _vh_clean_2.ply.
  EXPECT_LE(page.scan_faces, 40000);
  EXPECT_GE(page.scan_faces, 10000);
  ASSERT_EQ(data["objects"].size(), truth.aligned_models.size());
  EXPECT_EQ(page.ground_truth_aligned, static_cast<int>(truth.aligned_models.size()));
  int with_mesh = 0;
  for (const Json& object : data["objects"]) {
    EXPECT_TRUE(object["truth"]["counted"].get<bool>()) << object["row"];
    EXPECT_NEAR(object["truth"]["errors"]["translation_m"].get<double>(), 0.0, 1e-5);
    EXPECT_NEAR(object["truth"]["errors"]["rotation_deg"].get<double>(), 0.0, 0.1);
    EXPECT_NEAR(object["truth"]["errors"]["scale_percent"].get<double>(), 0.0, 1e-4);
    with_mesh += object["has_mesh"].get<bool>() ? 1 : 0;
  }
  int boxes = 0;
  for (const Json& model : data["ground_truth"]["models"]) boxes += model.contains("box_corners");
  EXPECT_GT(with_mesh, 0);
  EXPECT_EQ(boxes, static_cast<int>(truth.aligned_models.size()) - with_mesh);
}

}  // namespace
}  // namespace caoa
