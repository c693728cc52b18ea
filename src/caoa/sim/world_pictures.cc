#include "caoa/sim/world_pictures.h"

#include <map>
#include <set>

#include "caoa/io/scannet.h"
#include "caoa/render/color.h"
#include "caoa/render/montage.h"
#include "caoa/render/raster.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"
#include "caoa/util/logging.h"
#include "caoa/util/random.h"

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

namespace {

Vector3f UnitColor(Rgb c) { return Vector3f(c.r, c.g, c.b) / 255.0f; }

// Vertex colours by aggregation group (stuff grey, unlabelled dark) and by segment.
TriangleMesh ColoredByInstance(const ScanNetScene& scan) {
  TriangleMesh mesh = scan.mesh;
  mesh.vertex_colors.assign(mesh.NumVertices(), Vector3f::Constant(0.15f));
  for (size_t v = 0; v < mesh.NumVertices(); ++v) {
    const int i = scan.instances.vertex_instance.empty() ? -1 : scan.instances.vertex_instance[v];
    if (i < 0) continue;
    const ScanInstance& instance = scan.instances.instances[i];
    mesh.vertex_colors[v] = instance.nostuff_index < 0
                                ? UnitColor(colors::kLightGray)
                                : UnitColor(PaletteColor(instance.nostuff_index));
  }
  return mesh;
}

TriangleMesh ColoredBySegment(const ScanNetScene& scan) {
  TriangleMesh mesh = scan.mesh;
  mesh.vertex_colors.assign(mesh.NumVertices(), Vector3f::Constant(0.15f));
  for (size_t v = 0; v < mesh.NumVertices() && v < scan.segmentation.seg_indices.size(); ++v) {
    const uint64_t h = MixBits(static_cast<uint64_t>(scan.segmentation.seg_indices[v]));
    mesh.vertex_colors[v] = UnitColor(PaletteColor(static_cast<int>(h % 1000)));
  }
  return mesh;
}

}  // namespace

Image RenderTwinScan(const std::string& twin_scene_dir, const std::string& real_scene_dir) {
  const ScanNetScene twin = ReadScanNetScene(twin_scene_dir);
  const Eigen::Matrix4d aligned_from_raw =
      twin.meta.axis_alignment ? *twin.meta.axis_alignment : Eigen::Matrix4d::Identity();
  std::vector<const ScanNetScene*> rows;
  ScanNetScene real;
  if (!real_scene_dir.empty()) {
    real = ReadScanNetScene(real_scene_dir);
    rows.push_back(&real);
  }
  rows.push_back(&twin);
  Aabb bounds;
  for (const ScanNetScene* scan : rows) {
    TriangleMesh mesh = scan->mesh;
    TransformMesh(aligned_from_raw, &mesh);
    bounds.Extend(Aabb::FromPoints(mesh.vertices));
  }
  const Camera camera = AutoFrame(bounds, 30.0f, 60.0f, 560, 440);
  // Seen from above, a ceiling hides the room: faces within 0.15 m of the top are left out.
  const float cut_z = bounds.max.z() - 0.15f;
  auto without_ceiling = [cut_z](TriangleMesh mesh) {
    std::vector<Vector3i> kept;
    for (const Vector3i& f : mesh.faces) {
      if (mesh.vertices[f[0]].z() < cut_z || mesh.vertices[f[1]].z() < cut_z ||
          mesh.vertices[f[2]].z() < cut_z) {
        kept.push_back(f);
      }
    }
    mesh.faces = std::move(kept);
    return mesh;
  };
  std::vector<Image> images;
  std::vector<std::string> captions;
  for (const ScanNetScene* scan : rows) {
    const std::string who = scan == &twin ? "twin" : "real";
    const int groups = static_cast<int>(scan->aggregation.seg_groups.size());
    std::set<int> segments(scan->segmentation.seg_indices.begin(),
                           scan->segmentation.seg_indices.end());
    const std::vector<std::pair<TriangleMesh, std::string>> views = {
        {scan->mesh, StrCat(who, ": ", scan->mesh.NumVertices(), " vertices")},
        {ColoredByInstance(*scan), StrCat(who, ": ", groups, " aggregation groups")},
        {ColoredBySegment(*scan), StrCat(who, ": ", segments.size(), " segments")}};
    for (const auto& [mesh, caption] : views) {
      TriangleMesh aligned = mesh;
      TransformMesh(aligned_from_raw, &aligned);
      RenderScene scene;
      scene.AddMeshWithVertexColors(without_ceiling(std::move(aligned)));
      images.push_back(scene.Render(camera));
      captions.push_back(caption);
    }
  }
  MontageOptions montage;
  montage.columns = 3;
  montage.title = twin.scene_id + (rows.size() > 1 ? ": real (top) vs twin (bottom), same viewpoint"
                                                   : ": twin scan");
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
