#include "caoa/pipeline/outputs.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "caoa/io/categories.h"
#include "caoa/io/json.h"
#include "caoa/io/ply.h"
#include "caoa/io/prediction_csv.h"
#include "caoa/render/color.h"
#include "caoa/render/draw.h"
#include "caoa/render/font.h"
#include "caoa/render/montage.h"
#include "caoa/render/raster.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"

namespace caoa {

namespace {

Json PoseJson(const Pose9& pose) {
  const std::array<double, 4> q = pose.RotationWxyz();
  return Json{{"translation", {pose.translation.x(), pose.translation.y(), pose.translation.z()}},
              {"rotation", {q[0], q[1], q[2], q[3]}},
              {"scale", {pose.scale.x(), pose.scale.y(), pose.scale.z()}}};
}

Rgb ObjectColor(size_t index) { return PaletteColor(static_cast<int>(index)); }

}  // namespace

std::string SceneAlignmentJson(const SceneAlignment& alignment, const std::string& method,
                               const Json& settings) {
  Json objects = Json::array();
  for (const ObjectAlignment& object : alignment.objects) {
    objects.push_back(
        {{"instance_id", object.instance_id},
         {"label", object.label},
         {"category", BenchmarkClassName(BenchmarkClassOfSynset(object.catid_cad))},
         {"catid_cad", object.catid_cad},
         {"id_cad", object.id_cad},
         {"sym", SymmetryLabel(object.symmetry)},
         {"retrieval_similarity", object.retrieval_similarity},
         {"mask_confidence", object.confidence},
         {"registration_fitness", object.registration_fitness},
         {"num_object_points", object.num_object_points},
         {"num_context_points", object.num_context_points},
         {"scan_from_cad", PoseJson(object.scan_from_cad)},
         {"benchmark_pose", PoseJson(object.benchmark_pose)},
         {"network_pose", PoseJson(object.network_pose)},
         {"refinement_score", object.refinement_score},
         {"models_tried", object.models_tried},
         {"fallback", object.fallback},
         {"cad_center", {object.cad_center.x(), object.cad_center.y(), object.cad_center.z()}}});
  }
  Json skipped = Json::array();
  for (const SkippedObject& s : alignment.skipped) {
    skipped.push_back({{"instance_id", s.instance_id}, {"label", s.label}, {"reason", s.reason}});
  }
  const StageSeconds& t = alignment.seconds;
  Json document = {{"scan_id", alignment.scan_id},
                         {"method", method},
                         {"objects", objects},
                         {"skipped", skipped},
                         {"seconds",
                          {{"extraction", t.extraction},
                           {"completion", t.completion},
                           {"retrieval", t.retrieval},
                           {"symmetry", t.symmetry},
                           {"alignment", t.alignment},
                           {"refinement", t.refinement},
                           {"total", t.total}}}};
  if (!settings.is_null()) document["settings"] = settings;
  return document.dump(1);
}

namespace {

// The retrieved model's mesh moved into the scan frame; false when the model cannot be read.
bool PosedModelMesh(const ObjectAlignment& object, CadPool& library, TriangleMesh* mesh) {
  const CadModel* model = library.Model(object.catid_cad + "_" + object.id_cad);
  if (model == nullptr) return false;
  *mesh = model->mesh;
  TransformMesh(object.scan_from_cad.Matrix(), mesh);
  return true;
}

}  // namespace

TriangleMesh MergeAlignedModels(const SceneAlignment& alignment, CadPool& library) {
  TriangleMesh merged;
  for (size_t i = 0; i < alignment.objects.size(); ++i) {
    TriangleMesh mesh;
    if (!PosedModelMesh(alignment.objects[i], library, &mesh)) continue;
    const Rgb color = ObjectColor(i);
    mesh.vertex_colors.assign(mesh.vertices.size(),
                              Vector3f(color.r / 255.0f, color.g / 255.0f, color.b / 255.0f));
    merged.Append(mesh);
  }
  return merged;
}

namespace {

constexpr float kViewAzimuthDeg = 30.0f, kViewElevationDeg = 65.0f;

// Renders `scenes` from one view that fills the panel with `focus` (the scan's points). AutoFrame
// fits the corners of the scan's box, whose projection is much larger than the room's (a room
// then filled 300 of 650 pixels): the view is rendered up to three times larger and cropped
// around the projection of the points.
std::vector<Image> RenderFilled(const std::vector<const RenderScene*>& scenes, const Points& focus,
                                int width, int height, float elevation_deg = kViewElevationDeg) {
  const Aabb bounds = Aabb::FromPoints(focus);
  const Camera camera = AutoFrame(bounds, kViewAzimuthDeg, elevation_deg, width, height);
  float min_x = width, min_y = height, max_x = 0.0f, max_y = 0.0f;
  const size_t stride = std::max<size_t>(1, focus.size() / 200000);
  for (size_t i = 0; i < focus.size(); i += stride) {
    Eigen::Vector2f pixel;
    if (!camera.Project(focus[i], &pixel)) continue;
    min_x = std::min(min_x, pixel.x());
    max_x = std::max(max_x, pixel.x());
    min_y = std::min(min_y, pixel.y());
    max_y = std::max(max_y, pixel.y());
  }
  float zoom = 1.0f;
  if (max_x > min_x && max_y > min_y) {
    constexpr float kMargin = 1.04f;
    zoom = std::clamp(std::min(width / (max_x - min_x), height / (max_y - min_y)) / kMargin, 1.0f,
                      3.0f);
  }
  const int big_width = static_cast<int>(std::lround(width * zoom));
  const int big_height = static_cast<int>(std::lround(height * zoom));
  const Camera big = AutoFrame(bounds, kViewAzimuthDeg, elevation_deg, big_width, big_height);
  const float center_x = 0.5f * (min_x + max_x) * big_width / width;
  const float center_y = 0.5f * (min_y + max_y) * big_height / height;
  const int x0 = std::clamp(static_cast<int>(std::lround(center_x - 0.5f * width)), 0,
                            big_width - width);
  const int y0 = std::clamp(static_cast<int>(std::lround(center_y - 0.5f * height)), 0,
                            big_height - height);
  std::vector<Image> images;
  for (const RenderScene* scene : scenes) {
    images.push_back(scene->Render(big).Cropped(x0, y0, width, height));
  }
  return images;
}

// The CSV row of object i is row i (WriteSceneAlignment writes them in this order).
std::string ObjectTag(size_t row) { return StrCat("#", row); }

// One square picture per object: the posed model in the object's colour and the scan points
// inside its posed CAD box (grey), filling the picture.
Image ObjectThumbnail(const ObjectAlignment& object, size_t row, const TriangleMesh& scan_mesh,
                      CadPool& library, int size) {
  TriangleMesh mesh;
  const CadModel* model = library.Model(object.catid_cad + "_" + object.id_cad);
  if (model == nullptr || !PosedModelMesh(object, library, &mesh)) {
    Image missing(size, size, colors::kLightGray);
    DrawTextAnchored(&missing, "unreadable", size / 2, size / 2, colors::kBlack, 1,
                     TextAlign::kCenter);
    return missing;
  }
  const Eigen::Matrix4d cad_from_scan = object.scan_from_cad.Matrix().inverse();
  const Eigen::Vector3d half = 1.15 * model->bbox_half_extent.cast<double>();
  const Eigen::Vector3d center = model->bbox_center.cast<double>();
  Points inside;
  for (const Vector3f& p : scan_mesh.vertices) {
    const Eigen::Vector3d q = (cad_from_scan * p.cast<double>().homogeneous()).head<3>();
    if (((q - center).cwiseAbs() - half).maxCoeff() <= 0.0) inside.push_back(p);
  }
  RenderScene scene;
  scene.AddMesh(mesh, ObjectColor(row));
  if (!inside.empty()) scene.AddPoints(inside, colors::kGray, 0.7f);
  Points focus = mesh.vertices;
  focus.insert(focus.end(), inside.begin(), inside.end());
  return RenderFilled({&scene}, focus, size, size, 35.0f)[0];
}

// The legend: for each object its colour, CSV row, instance id, category and model.
Image Legend(const SceneAlignment& alignment, int width) {
  constexpr int kScale = 2, kPadding = 10, kSwatch = 14;
  const int line = LineHeight(kScale) + 6;
  const int column_width = kSwatch + 8 + TextWidth(std::string(36, 'x'), kScale) + kPadding;
  const int columns = std::max(1, (width - kPadding) / column_width);
  const int count = static_cast<int>(alignment.objects.size());
  const int rows = std::max(1, (count + columns - 1) / columns);
  Image legend(width, LineHeight(kScale) + 2 * kPadding + rows * line, colors::kWhite);
  DrawText(&legend, "legend: colour, CSV row (predictions/<scan>.csv), instance id, category, model",
           kPadding, kPadding / 2, colors::kBlack, kScale);
  for (int i = 0; i < count; ++i) {
    const ObjectAlignment& object = alignment.objects[i];
    const int x = kPadding + (i / rows) * column_width;
    const int y = LineHeight(kScale) + kPadding + (i % rows) * line;
    FillRect(&legend, x, y, kSwatch, kSwatch, ObjectColor(i));
    const std::string text =
        StrCat(ObjectTag(i), " inst ", object.instance_id, " ",
               BenchmarkClassName(BenchmarkClassOfSynset(object.catid_cad)), " ",
               object.catid_cad, "_", object.id_cad.substr(0, 6), object.fallback ? " (fb)" : "");
    DrawText(&legend, FitText(text, column_width - kSwatch - 8 - kPadding, kScale),
             x + kSwatch + 8, y, colors::kBlack, kScale);
  }
  return legend;
}

// Images one below the other, left-aligned on a white background as wide as the widest.
Image Stacked(const std::vector<Image>& images) {
  int width = 0, height = 0;
  for (const Image& image : images) {
    width = std::max(width, image.width());
    height += image.height();
  }
  Image stacked(width, height, colors::kWhite);
  int y = 0;
  for (const Image& image : images) {
    stacked.Paste(image, 0, y);
    y += image.height();
  }
  return stacked;
}

}  // namespace

Image RenderSceneAlignment(const SceneAlignment& alignment, const TriangleMesh& scan_mesh,
                           CadPool& library, int panel_width) {
  CAOA_CHECK(!scan_mesh.vertices.empty()) << "cannot render an empty scan";
  RenderScene scan_scene, completion_scene, cad_scene;
  if (scan_mesh.vertex_colors.size() == scan_mesh.vertices.size() && !scan_mesh.faces.empty()) {
    scan_scene.AddMeshWithVertexColors(scan_mesh);
  } else if (!scan_mesh.faces.empty()) {
    scan_scene.AddMesh(scan_mesh, colors::kGray);
  } else {
    scan_scene.AddPoints(scan_mesh.vertices, colors::kGray, 1.0f);
  }
  completion_scene.AddPoints(scan_mesh.vertices, colors::kLightGray, 1.0f);
  cad_scene.AddPoints(scan_mesh.vertices, colors::kLightGray, 1.0f);
  for (size_t i = 0; i < alignment.objects.size(); ++i) {
    const ObjectAlignment& object = alignment.objects[i];
    if (!object.completed.empty())
      completion_scene.AddPoints(object.completed, ObjectColor(i), 1.2f);
    TriangleMesh mesh;
    if (PosedModelMesh(object, library, &mesh)) cad_scene.AddMesh(mesh, ObjectColor(i));
  }
  MontageOptions montage;
  montage.title = StrCat(alignment.scan_id, ": ", alignment.objects.size(), " aligned objects");
  const Image panels =
      Compose(RenderFilled({&scan_scene, &completion_scene, &cad_scene}, scan_mesh.vertices,
                           panel_width, panel_width * 3 / 4),
              {"scan", "completions (CAPCM)", "aligned CAD models"}, montage);
  if (alignment.objects.empty()) return panels;
  // The strip of per-object pictures, in CSV row order, as many per row as fit.
  constexpr int kThumbnail = 150, kPadding = 10;
  std::vector<Image> thumbnails;
  std::vector<std::string> captions;
  for (size_t i = 0; i < alignment.objects.size(); ++i) {
    thumbnails.push_back(ObjectThumbnail(alignment.objects[i], i, scan_mesh, library, kThumbnail));
    captions.push_back(StrCat(ObjectTag(i), " ",
                              BenchmarkClassName(BenchmarkClassOfSynset(alignment.objects[i].catid_cad))));
  }
  MontageOptions strip;
  strip.columns = std::max(1, (panels.width() - kPadding) / (kThumbnail + kPadding));
  strip.padding = kPadding;
  strip.caption_scale = 2;
  return Stacked({panels, Compose(thumbnails, captions, strip), Legend(alignment, panels.width())});
}

SceneOutputPaths WriteSceneAlignment(const std::string& out_dir, const SceneAlignment& alignment,
                                     const TriangleMesh& scan_mesh, CadPool& library,
                                     const std::string& method, const SceneOutputOptions& options) {
  CAOA_CHECK_INPUT(!alignment.scan_id.empty(), out_dir, "scan without an id");
  const std::string scan_dir = JoinPaths(out_dir, "scans/" + alignment.scan_id);
  CreateDirectories(scan_dir);
  CreateDirectories(JoinPaths(out_dir, "predictions"));
  SceneOutputPaths paths;
  // An alignment.json of an earlier run must not mark this scan complete while its other files
  // are being replaced: a kill before the new one is written leaves the scan to --resume.
  std::remove(JoinPaths(scan_dir, "alignment.json").c_str());

  std::vector<PredictionRow> rows;
  for (const ObjectAlignment& object : alignment.objects) {
    PredictionRow row;
    row.catid_cad = object.catid_cad;
    row.id_cad = object.id_cad;
    row.pose = object.benchmark_pose;
    rows.push_back(row);
  }
  paths.csv = JoinPaths(out_dir, "predictions/" + alignment.scan_id + ".csv");
  WritePredictionCsv(paths.csv, rows);

  if (options.write_completions) {
    for (const ObjectAlignment& object : alignment.objects) {
      if (object.completed.empty()) continue;
      CreateDirectories(JoinPaths(scan_dir, "completed"));
      PointCloud cloud;
      cloud.points = object.completed;
      WritePlyPointCloud(
          JoinPaths(scan_dir, StrCat("completed/instance_", object.instance_id, ".ply")), cloud);
    }
  }
  if (options.write_scene_mesh) {
    paths.scene_mesh = JoinPaths(scan_dir, "aligned_cad.ply");
    WritePlyMesh(paths.scene_mesh, MergeAlignedModels(alignment, library));
  }
  if (options.write_render && !scan_mesh.vertices.empty()) {
    paths.render = JoinPaths(scan_dir, "render.png");
    WritePng(paths.render,
             RenderSceneAlignment(alignment, scan_mesh, library, options.render_width));
  }
  // Last, so that a scan folder with alignment.json is complete (resume relies on it).
  paths.json = JoinPaths(scan_dir, "alignment.json");
  WriteFileAtomic(paths.json, SceneAlignmentJson(alignment, method, options.settings) + "\n");
  return paths;
}

}  // namespace caoa
