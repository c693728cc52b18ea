#include "caoa/sim/world.h"

#include <algorithm>
#include <cstdio>
#include <map>
#include <set>

#include "caoa/io/json.h"
#include "caoa/io/ply.h"
#include "caoa/io/scannet.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"
#include "caoa/util/logging.h"
#include "caoa/util/progress.h"
#include "caoa/util/shuffle.h"
#include "caoa/util/timer.h"

namespace caoa {
namespace {

std::string SceneId(int index) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "scene%04d_00", index);
  return buffer;
}

std::string HexId(uint64_t a, uint64_t b, int digits) {
  char buffer[40];
  std::snprintf(buffer, sizeof(buffer), "%016llx%016llx", static_cast<unsigned long long>(a),
                static_cast<unsigned long long>(b));
  return std::string(buffer).substr(0, digits);
}

std::string S2cPath(const std::string& out_dir, const std::string& scene_id) {
  return JoinPaths(out_dir, "s2c_completion/per_scene/s2c_v2_completion_" + scene_id + ".json");
}

// Scan2CAD's world is the raw scan frame turned Y up: world_from_scan = T * Rx(-90 deg), with T
// placing the world origin at the scan's box centre (as the real files do, up to the offset).
Pose9 WorldFromScan(const TriangleMesh& raw_mesh) {
  const Eigen::Quaterniond turn(Eigen::AngleAxisd(-M_PI / 2, Eigen::Vector3d::UnitX()));
  const Vector3f center = Aabb::FromPoints(raw_mesh.vertices).Center();
  return Pose9(-(turn * center.cast<double>()), turn, Eigen::Vector3d::Ones());
}

}  // namespace

void WorldOptions::Check() const {
  CAOA_CHECK_INPUT(!out_dir.empty(), "--out", "an output folder is required");
  CAOA_CHECK_INPUT(num_scenes >= 1 && num_scenes <= 100000, "--scenes", "must be in [1, 100000]");
  CAOA_CHECK_INPUT(first_scene_index >= 0 && first_scene_index + num_scenes <= 10000,
                   "--first-index", "scene indices must stay within 0..9999");
  CAOA_CHECK_INPUT(cad_split == "train" || cad_split == "test" || cad_split == "all", "--cad-split",
                   "must be train, test or all");
  CAOA_CHECK_INPUT(missing_instance_probability >= 0 && missing_instance_probability < 1,
                   "missing_instance_probability", "must be in [0, 1)");
  CAOA_CHECK_INPUT(min_instance_vertices >= 1, "min_instance_vertices", "must be >= 1");
  library.Check();
  room.Check();
  scan.Check();
}

WorldOptions NamedWorld(const std::string& name, const std::string& out_dir) {
  WorldOptions options;
  options.out_dir = out_dir;
  options.name = name;
  if (name == "train") {
    options.num_scenes = 150;
    options.first_scene_index = 0;
    options.seed = 1001;
    options.cad_split = "train";
  } else if (name == "val") {
    options.num_scenes = 100;
    options.first_scene_index = 1000;
    options.seed = 2002;
    options.cad_split = "test";
  } else if (name == "tiny") {
    options.num_scenes = 3;
    options.first_scene_index = 9000;
    options.seed = 3003;
    options.cad_split = "all";
    options.library.models_per_large_category = 12;
    options.library.models_per_small_category = 4;
    options.room.fixed_object_count = 6;
  } else {
    throw InputError("--world", "unknown world '" + name + "' (train, val or tiny)");
  }
  return options;
}

std::vector<CadModel> SelectSplit(const std::vector<CadModel>& library, const std::string& split) {
  std::vector<CadModel> out;
  for (const CadModel& model : library) {
    if (split == "all" || model.split == split) out.push_back(model);
  }
  CAOA_CHECK(!out.empty()) << "no CAD models in split '" << split << "'";
  return out;
}

SimulatedScene SimulateScene(const std::string& scene_id, const std::vector<CadModel>& library,
                             const WorldOptions& options, uint64_t scene_seed) {
  Rng rng(scene_seed);
  SimulatedScene scene;
  scene.scene_id = scene_id;
  scene.layout = GenerateRoomLayout(library, options.room, &rng);
  const SceneGeometry geometry = BuildSceneGeometry(scene.layout, library);
  scene.scan = ScanScene(geometry, options.scan, &rng);

  // The raw ScanNet frame: Z up, arbitrary yaw and offset.
  scene.raw_from_room = Eigen::Matrix4d::Identity();
  scene.raw_from_room.topLeftCorner<3, 3>() =
      Eigen::AngleAxisd(rng.Uniform(0, 2 * M_PI), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  scene.raw_from_room.topRightCorner<3, 1>() =
      Eigen::Vector3d(rng.Uniform(-1.0, 4.0), rng.Uniform(-1.0, 4.0), 0.0);
  TransformMesh(scene.raw_from_room, &scene.scan.mesh);
  for (Eigen::Matrix4d& pose : scene.scan.camera_poses) pose = scene.raw_from_room * pose;

  // Instances that the scan observed well enough to be annotated.
  const int num_instances = static_cast<int>(geometry.instance_labels.size());
  std::vector<std::vector<int>> vertices_of(num_instances);
  for (size_t v = 0; v < scene.scan.vertex_instance.size(); ++v) {
    const int instance = scene.scan.vertex_instance[v];
    if (instance >= 0) vertices_of[instance].push_back(static_cast<int>(v));
  }
  // Every observed instance has a ScanNet aggregation group (ScanNet's annotators labelled almost
  // every object). Like the real S2C-Completion, some annotated objects are nevertheless not
  // matched to their instance: their scannet_instance_id is -1 (missing_id).
  std::vector<bool> observed(num_instances), has_group(num_instances), missing_id(num_instances);
  for (int i = 0; i < num_instances; ++i) {
    observed[i] = static_cast<int>(vertices_of[i].size()) >= options.min_instance_vertices;
    has_group[i] = observed[i];
    const bool annotated_object =
        i < static_cast<int>(scene.layout.objects.size()) && scene.layout.objects[i].annotated;
    missing_id[i] = annotated_object && rng.Bernoulli(options.missing_instance_probability);
  }

  // Aggregation groups in a shuffled order (ScanNet's annotation order is arbitrary).
  std::vector<int> order;
  for (int i = 0; i < num_instances; ++i) {
    if (has_group[i]) order.push_back(i);
  }
  Shuffle(&order, &rng);
  scene.aggregation.scene_id = scene_id;
  std::vector<int> nostuff_index(num_instances, -1);
  int nostuff = 0;
  for (size_t g = 0; g < order.size(); ++g) {
    const int instance = order[g];
    SegGroup group;
    group.id = static_cast<int>(g);
    group.object_id = static_cast<int>(g);
    group.label = geometry.instance_labels[instance];
    std::set<int> segments;
    for (int v : vertices_of[instance]) segments.insert(scene.scan.seg_indices[v]);
    group.segments.assign(segments.begin(), segments.end());
    if (!DefaultStuffLabels().count(group.label)) nostuff_index[instance] = nostuff++;
    scene.aggregation.seg_groups.push_back(std::move(group));
  }
  scene.segmentation.scene_id = scene_id;
  scene.segmentation.seg_indices = scene.scan.seg_indices;

  // The Scan2CAD / S2C-Completion annotation.
  ScanAnnotation& annotation = scene.annotation;
  annotation.id_scan = scene_id;
  annotation.id_alignment = HexId(MixBits(scene_seed), MixBits(scene_seed + 1), 24);
  annotation.world_from_scan = WorldFromScan(scene.scan.mesh);
  const Eigen::Matrix4d world_from_room = annotation.world_from_scan.Matrix() * scene.raw_from_room;
  for (size_t i = 0; i < scene.layout.objects.size(); ++i) {
    const PlacedObject& object = scene.layout.objects[i];
    if (!object.annotated || !observed[i]) continue;
    const CadModel& model = library.at(object.library_index);
    AlignedModel aligned;
    aligned.catid_cad = model.synset;
    aligned.id_cad = model.model_id;
    aligned.world_from_cad = Pose9::FromMatrix(world_from_room * object.room_from_cad);
    aligned.bbox = model.bbox_half_extent.cast<double>();
    aligned.center = model.bbox_center.cast<double>();
    aligned.sym = model.symmetry;
    aligned.scannet_instance_id = missing_id[i] ? -1 : nostuff_index[i];
    annotation.aligned_models.push_back(std::move(aligned));
  }

  scene.meta.depth_width = options.scan.intrinsics.width;
  scene.meta.depth_height = options.scan.intrinsics.height;
  scene.meta.fx_depth = options.scan.intrinsics.fx;
  scene.meta.fy_depth = options.scan.intrinsics.fy;
  scene.meta.mx_depth = options.scan.intrinsics.cx;
  scene.meta.my_depth = options.scan.intrinsics.cy;
  scene.meta.scene_type = scene.layout.room_type;
  scene.meta.axis_alignment = scene.raw_from_room.inverse();
  scene.meta.values["numDepthFrames"] = std::to_string(scene.scan.camera_poses.size());
  return scene;
}

void WriteSimulatedScene(const std::string& out_dir, const SimulatedScene& scene) {
  const std::string dir = JoinPaths(out_dir, "scans/" + scene.scene_id);
  CreateDirectories(dir);
  CreateDirectories(JoinPaths(out_dir, "s2c_completion/per_scene"));
  const ScanNetPaths paths = ScanNetPaths::ForScene(dir, scene.scene_id);
  // A marker of an earlier run must not vouch for the files about to be replaced: a kill before
  // the new marker leaves the scene incomplete, so that --resume regenerates it.
  std::remove(S2cPath(out_dir, scene.scene_id).c_str());
  PlyWriteOptions ply;
  ply.comment = "caoa simulated scan";
  WritePlyMesh(paths.mesh, scene.scan.mesh, {}, ply);
  WriteSegmentation(paths.segs, scene.segmentation);
  WriteAggregation(paths.aggregation, scene.aggregation);
  WriteSceneMeta(paths.meta, scene.meta);
  // Written last: its presence marks the scene complete (used by --resume).
  WriteS2cScene(S2cPath(out_dir, scene.scene_id), scene.annotation);
}

std::vector<SceneSummary> GenerateWorld(const WorldOptions& options) {
  options.Check();
  CreateDirectories(options.out_dir);
  Timer timer;
  const std::vector<CadModel> library = GenerateCadLibrary(options.library);
  LOG(INFO) << "CAD library: " << library.size() << " models in " << timer.ElapsedSeconds() << " s";
  if (options.write_library && options.shard.index == 0) {
    WriteCadLibrary(JoinPaths(options.out_dir, "shapenet"), library);
  }
  const std::vector<CadModel> furnishing = SelectSplit(library, options.cad_split);
  std::vector<int> mine;
  for (int k = 0; k < options.num_scenes; ++k) {
    if (options.shard.Owns(k)) mine.push_back(options.first_scene_index + k);
  }
  std::vector<SceneSummary> summaries;
  Progress progress("simulate " + options.name, mine.size());
  for (int index : mine) {
    const std::string scene_id = SceneId(index);
    if (options.resume && FileExists(S2cPath(options.out_dir, scene_id))) {
      progress.Advance(1, scene_id + " (done before, kept)");
      continue;
    }
    Timer scene_timer;
    const SimulatedScene scene =
        SimulateScene(scene_id, furnishing, options, DeriveSeed(options.seed, "scene", index));
    WriteSimulatedScene(options.out_dir, scene);
    SceneSummary summary;
    summary.scene_id = scene_id;
    summary.room_type = scene.layout.room_type;
    summary.annotated_objects = static_cast<int>(scene.annotation.aligned_models.size());
    summary.placed_objects = static_cast<int>(scene.layout.objects.size());
    summary.vertices = static_cast<int>(scene.scan.mesh.NumVertices());
    summary.faces = static_cast<int>(scene.scan.mesh.NumFaces());
    summary.seconds = scene_timer.ElapsedSeconds();
    summaries.push_back(summary);
    progress.Advance(1, StrCat(scene_id, " ", summary.annotated_objects, " objects ",
                               summary.vertices, " vertices"));
  }
  progress.Finish();
  return summaries;
}

int FinalizeWorld(const std::string& out_dir) {
  const std::string per_scene = JoinPaths(out_dir, "s2c_completion/per_scene");
  const std::vector<ScanAnnotation> scans = ReadS2cFolder(per_scene);
  CAOA_CHECK_INPUT(!scans.empty(), per_scene, "no per-scene annotation files");
  CreateDirectories(JoinPaths(out_dir, "scan2cad"));
  WriteFullAnnotations(JoinPaths(out_dir, "scan2cad/full_annotations.json"), scans);
  WriteCadAppearances(JoinPaths(out_dir, "scan2cad/cad_appearances.json"),
                      AppearancesFromAnnotations(scans));
  return static_cast<int>(scans.size());
}

}  // namespace caoa
