#include "caoa/sim/world_pictures.h"

#include <map>

#include "caoa/io/scannet.h"
#include "caoa/render/color.h"
#include "caoa/render/montage.h"
#include "caoa/render/raster.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"
#include "caoa/util/logging.h"

namespace caoa {

Image RenderScanAndLayout(const std::string& world_dir, const std::string& scene_id) {
  const ScanNetScene scan = ReadScanNetScene(JoinPaths(world_dir, "scans/" + scene_id));
  const ScanAnnotation annotation = ReadS2cScene(JoinPaths(
      world_dir, "s2c_completion/per_scene/s2c_v2_completion_" + scene_id + ".json"));
  std::map<std::string, CadLibraryEntry> entries;
  for (const CadLibraryEntry& entry : ListCadLibrary(JoinPaths(world_dir, "shapenet"))) {
    entries[entry.Key()] = entry;
  }
  // Render in the axis-aligned frame (ScanNet's axisAlignment) so that the room's walls are
  // parallel to the picture's box.
  const Eigen::Matrix4d aligned_from_scan =
      scan.meta.axis_alignment ? *scan.meta.axis_alignment : Eigen::Matrix4d::Identity();
  TriangleMesh scan_mesh = scan.mesh;
  TransformMesh(aligned_from_scan, &scan_mesh);
  RenderScene scan_scene;
  scan_scene.AddMeshWithVertexColors(scan_mesh);
  RenderScene cad_scene;
  RenderScene overlay_scene;  // Scan points in grey with the posed CAD models.
  overlay_scene.AddPoints(scan_mesh.vertices, colors::kLightGray, 1.0f);
  const Eigen::Matrix4d scan_from_world = annotation.world_from_scan.Matrix().inverse();
  for (size_t i = 0; i < annotation.aligned_models.size(); ++i) {
    const AlignedModel& model = annotation.aligned_models[i];
    const auto it = entries.find(model.Key());
    if (it == entries.end()) {
      LOG(WARNING) << scene_id << ": CAD model " << model.Key() << " not in the library";
      continue;
    }
    TriangleMesh mesh = LoadCadModel(it->second).mesh;
    TransformMesh(aligned_from_scan * scan_from_world * model.world_from_cad.Matrix(), &mesh);
    cad_scene.AddMesh(mesh, PaletteColor(static_cast<int>(i)));
    overlay_scene.AddMesh(mesh, PaletteColor(static_cast<int>(i)));
  }
  // The floor outline of the scan in light grey, so both views share a frame.
  const Aabb bounds = Aabb::FromPoints(scan_mesh.vertices);
  for (RenderScene* scene : {&scan_scene, &cad_scene, &overlay_scene}) {
    scene->AddBox(bounds, colors::kLightGray, 1.0f);
  }
  // Steep enough that the near walls hide little of the room.
  const Camera camera = AutoFrame(bounds, 30.0f, 72.0f, 640, 480);
  MontageOptions montage;
  montage.title = scene_id + ": simulated scan | ground-truth CAD layout | both";
  return Compose({scan_scene.Render(camera), cad_scene.Render(camera), overlay_scene.Render(camera)},
                 {"scan (_vh_clean_2.ply)",
                  StrCat(annotation.aligned_models.size(), " annotated CAD models"),
                  "scan vertices + CAD models"},
                 montage);
}

Image RenderCadLibraryOverview(const std::string& library_root, int per_category) {
  std::map<std::string, std::vector<CadLibraryEntry>> by_category;
  for (const CadLibraryEntry& entry : ListCadLibrary(library_root)) {
    auto& list = by_category[entry.category];
    if (static_cast<int>(list.size()) < per_category) list.push_back(entry);
  }
  CAOA_CHECK_INPUT(!by_category.empty(), library_root, "no CAD models");
  std::vector<Image> images;
  std::vector<std::string> captions;
  FramingOptions framing;
  framing.up = Eigen::Vector3f::UnitY();
  for (const auto& [category, entries] : by_category) {
    for (const CadLibraryEntry& entry : entries) {
      const CadModel model = LoadCadModel(entry);
      RenderScene scene;
      scene.AddMesh(model.mesh, colors::kGray);
      // The front faces -Z: look from the front-left, slightly above.
      const Aabb box = Aabb::FromPoints(model.mesh.vertices);
      images.push_back(scene.Render(AutoFrame(box, 60.0f, 25.0f, 220, 220, framing)));
      captions.push_back(entry.variant.empty() ? category : entry.variant);
    }
  }
  MontageOptions montage;
  montage.columns = per_category * 2;
  montage.caption_scale = 1;
  montage.title = "Simulated CAD library (ShapeNet frame: +Y up, front -Z)";
  return Compose(images, captions, montage);
}

std::vector<std::string> WriteWorldPictures(const WorldOptions& world,
                                            const std::vector<SceneSummary>& summaries, int count) {
  std::vector<std::string> written;
  const std::string dir = JoinPaths(world.out_dir, "pictures");
  CreateDirectories(dir);
  for (int i = 0; i < count && i < static_cast<int>(summaries.size()); ++i) {
    const std::string path = JoinPaths(dir, summaries[i].scene_id + "_scan_vs_cad.png");
    WritePng(path, RenderScanAndLayout(world.out_dir, summaries[i].scene_id));
    written.push_back(path);
  }
  if (world.shard.index == 0 && world.write_library) {
    const std::string path = JoinPaths(dir, "cad_library.png");
    WritePng(path, RenderCadLibraryOverview(JoinPaths(world.out_dir, "shapenet"), 3));
    written.push_back(path);
  }
  return written;
}

}  // namespace caoa
