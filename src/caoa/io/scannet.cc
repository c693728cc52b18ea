#include "caoa/io/scannet.h"

#include <cmath>
#include <sstream>
#include <utility>

#include "caoa/io/json.h"
#include "caoa/io/ply.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"
#include "caoa/util/logging.h"
#include "caoa/util/string.h"

namespace caoa {

Aggregation ReadAggregation(const std::string& path) {
  const Json json = ReadJsonFile(path);
  Aggregation aggregation;
  if (json.contains("sceneId")) aggregation.scene_id = RequireString(json["sceneId"], path, "sceneId");
  if (json.contains("appId") && json["appId"].is_string()) aggregation.app_id = json["appId"];
  const Json& groups = RequireField(json, "segGroups", path, "root");
  CAOA_CHECK_INPUT(groups.is_array(), path, "segGroups: expected an array");
  for (size_t i = 0; i < groups.size(); ++i) {
    const std::string where = StrCat("segGroups[", i, "]");
    const Json& g = groups[i];
    SegGroup group;
    group.id = RequireInt(RequireField(g, "id", path, where), path, where + ".id");
    group.object_id =
        g.contains("objectId") ? RequireInt(g["objectId"], path, where + ".objectId") : group.id;
    group.label = RequireString(RequireField(g, "label", path, where), path, where + ".label");
    const Json& segments = RequireField(g, "segments", path, where);
    CAOA_CHECK_INPUT(segments.is_array(), path, where << ".segments: expected an array");
    group.segments.reserve(segments.size());
    for (const Json& s : segments) {
      group.segments.push_back(RequireInt(s, path, where + ".segments"));
    }
    aggregation.seg_groups.push_back(std::move(group));
  }
  return aggregation;
}

void WriteAggregation(const std::string& path, const Aggregation& aggregation) {
  Json groups = Json::array();
  for (const SegGroup& g : aggregation.seg_groups) {
    groups.push_back(
        {{"id", g.id}, {"objectId", g.object_id}, {"segments", g.segments}, {"label", g.label}});
  }
  Json json = {{"sceneId", aggregation.scene_id},
               {"appId", aggregation.app_id},
               {"segGroups", groups},
               {"segmentsFile", "segs/" + aggregation.scene_id + "_vh_clean_2.0.010000.segs.json"}};
  WriteJsonFile(path, json, 1);
}

Segmentation ReadSegmentation(const std::string& path) {
  const Json json = ReadJsonFile(path);
  Segmentation segmentation;
  if (json.contains("sceneId") && json["sceneId"].is_string()) segmentation.scene_id = json["sceneId"];
  const Json& indices = RequireField(json, "segIndices", path, "root");
  CAOA_CHECK_INPUT(indices.is_array(), path, "segIndices: expected an array");
  segmentation.seg_indices.reserve(indices.size());
  for (size_t i = 0; i < indices.size(); ++i) {
    segmentation.seg_indices.push_back(RequireInt(indices[i], path, StrCat("segIndices[", i, "]")));
  }
  return segmentation;
}

void WriteSegmentation(const std::string& path, const Segmentation& segmentation) {
  Json json = {{"params",
                {{"kThresh", "0.0001"}, {"segMinVerts", "20"}, {"minPoints", "750"},
                 {"maxPoints", "30000"}, {"thinThresh", "0.05"}, {"flatThresh", "0.001"},
                 {"minLength", "0.02"}, {"maxLength", "1"}}},
               {"sceneId", segmentation.scene_id},
               {"segIndices", segmentation.seg_indices}};
  WriteJsonFile(path, json, -1);
}

SceneMeta ReadSceneMeta(const std::string& path) {
  const std::string text = ReadFileToString(path, 1 << 20);
  SceneMeta meta;
  std::istringstream lines(text);
  std::string line;
  int line_number = 0;
  while (std::getline(lines, line)) {
    ++line_number;
    if (Trim(line).empty()) continue;
    const size_t eq = line.find('=');
    CAOA_CHECK_INPUT(eq != std::string::npos, path,
                     "line " << line_number << ": expected 'key = value'");
    meta.values[Trim(line.substr(0, eq))] = Trim(line.substr(eq + 1));
  }
  auto number = [&](const char* key, double* out) {
    const auto it = meta.values.find(key);
    if (it == meta.values.end()) return;
    const auto value = ParseDouble(it->second);
    CAOA_CHECK_INPUT(value.has_value(), path, key << ": not a number: '" << it->second << "'");
    *out = *value;
  };
  double width = meta.depth_width, height = meta.depth_height;
  number("depthWidth", &width);
  number("depthHeight", &height);
  // Checked before the conversion to int (a NaN or 1e30 width would be undefined behaviour).
  for (const auto& [key, value] : {std::pair<const char*, double>{"depthWidth", width},
                                   std::pair<const char*, double>{"depthHeight", height}}) {
    CAOA_CHECK_INPUT(value >= 1 && value <= 100000 && value == std::floor(value), path,
                     key << ": expected a whole number of pixels in [1, 100000], got " << value);
  }
  meta.depth_width = static_cast<int>(width);
  meta.depth_height = static_cast<int>(height);
  number("fx_depth", &meta.fx_depth);
  number("fy_depth", &meta.fy_depth);
  number("mx_depth", &meta.mx_depth);
  number("my_depth", &meta.my_depth);
  CAOA_CHECK_INPUT(std::isfinite(meta.fx_depth) && std::isfinite(meta.fy_depth) &&
                       meta.fx_depth > 0 && meta.fy_depth > 0,
                   path, "fx_depth / fy_depth: expected finite positive focal lengths");
  CAOA_CHECK_INPUT(std::isfinite(meta.mx_depth) && std::isfinite(meta.my_depth), path,
                   "mx_depth / my_depth: expected finite numbers");
  if (meta.values.count("sceneType")) meta.scene_type = meta.values["sceneType"];
  const auto axis = meta.values.find("axisAlignment");
  if (axis != meta.values.end()) {
    const std::vector<std::string> fields = SplitWhitespace(axis->second);
    CAOA_CHECK_INPUT(fields.size() == 16, path,
                     "axisAlignment: expected 16 numbers, got " << fields.size());
    Eigen::Matrix4d m;
    for (int i = 0; i < 16; ++i) {
      const auto value = ParseDouble(fields[i]);
      CAOA_CHECK_INPUT(value && std::isfinite(*value), path, "axisAlignment: bad number");
      m(i / 4, i % 4) = *value;  // Row-major, as ScanNet writes it.
    }
    meta.axis_alignment = m;
  }
  return meta;
}

void WriteSceneMeta(const std::string& path, const SceneMeta& meta) {
  std::map<std::string, std::string> values = meta.values;
  auto set = [&values](const std::string& key, double v) {
    char buffer[64];
    std::snprintf(buffer, sizeof(buffer), "%.6f", v);
    values[key] = buffer;
  };
  values["depthWidth"] = std::to_string(meta.depth_width);
  values["depthHeight"] = std::to_string(meta.depth_height);
  set("fx_depth", meta.fx_depth);
  set("fy_depth", meta.fy_depth);
  set("mx_depth", meta.mx_depth);
  set("my_depth", meta.my_depth);
  if (!meta.scene_type.empty()) values["sceneType"] = meta.scene_type;
  if (meta.axis_alignment) {
    std::ostringstream out;
    out.precision(9);
    for (int i = 0; i < 16; ++i) out << (i ? " " : "") << (*meta.axis_alignment)(i / 4, i % 4);
    values["axisAlignment"] = out.str();
  }
  std::string text;
  for (const auto& [key, value] : values) text += key + " = " + value + "\n";
  WriteFileAtomic(path, text);
}

const std::set<std::string>& DefaultStuffLabels() {
  static const std::set<std::string> kStuff = {"wall", "walls", "floor", "floors"};
  return kStuff;
}

const ScanInstance* ScanInstances::FindByNostuffIndex(int scannet_instance_id) const {
  if (scannet_instance_id < 0) return nullptr;
  for (const ScanInstance& instance : instances) {
    if (instance.nostuff_index == scannet_instance_id) return &instance;
  }
  return nullptr;
}

ScanInstances BuildInstances(const Aggregation& aggregation, const Segmentation& segmentation,
                             const std::string& path, const std::set<std::string>& stuff_labels) {
  std::map<int, std::vector<int>> vertices_of_segment;
  for (size_t v = 0; v < segmentation.seg_indices.size(); ++v) {
    vertices_of_segment[segmentation.seg_indices[v]].push_back(static_cast<int>(v));
  }
  ScanInstances result;
  result.vertex_instance.assign(segmentation.seg_indices.size(), -1);
  std::set<int> unknown;
  int nostuff = 0;
  for (size_t g = 0; g < aggregation.seg_groups.size(); ++g) {
    const SegGroup& group = aggregation.seg_groups[g];
    ScanInstance instance;
    instance.seg_group_index = static_cast<int>(g);
    instance.object_id = group.object_id;
    instance.label = group.label;
    instance.nostuff_index = stuff_labels.count(ToLower(group.label)) ? -1 : nostuff++;
    for (int segment : group.segments) {
      CAOA_CHECK_INPUT(segment >= 0, path, "segGroups[" << g << "]: negative segment id");
      const auto it = vertices_of_segment.find(segment);
      if (it == vertices_of_segment.end()) {
        unknown.insert(segment);
        continue;
      }
      for (int v : it->second) result.vertex_instance[v] = static_cast<int>(g);
    }
    result.instances.push_back(std::move(instance));
  }
  for (size_t v = 0; v < result.vertex_instance.size(); ++v) {
    const int g = result.vertex_instance[v];
    if (g >= 0) result.instances[g].vertices.push_back(static_cast<int>(v));
  }
  result.unknown_segments.assign(unknown.begin(), unknown.end());
  if (!unknown.empty()) {
    std::string ids;
    for (size_t i = 0; i < result.unknown_segments.size() && i < 10; ++i) {
      ids += (i ? ", " : "") + std::to_string(result.unknown_segments[i]);
    }
    if (unknown.size() > 10) ids += StrCat(", ... (", unknown.size(), " in all)");
    LOG(WARNING) << path << ": segment ids not in the segmentation (a segs file of another "
                 << "scan or version?), their groups lose those segments: " << ids;
  }
  return result;
}

ScanNetPaths ScanNetPaths::ForScene(const std::string& scene_dir, const std::string& scene_id) {
  ScanNetPaths paths;
  paths.mesh = JoinPaths(scene_dir, scene_id + "_vh_clean_2.ply");
  paths.segs = JoinPaths(scene_dir, scene_id + "_vh_clean_2.0.010000.segs.json");
  paths.aggregation = JoinPaths(scene_dir, scene_id + ".aggregation.json");
  paths.meta = JoinPaths(scene_dir, scene_id + ".txt");
  return paths;
}

ScanNetScene ReadScanNetScene(const std::string& scene_dir, const std::string& scene_id_in) {
  CAOA_CHECK_INPUT(DirectoryExists(scene_dir), scene_dir, "scene folder does not exist");
  std::string dir = scene_dir;
  while (dir.size() > 1 && dir.back() == '/') dir.pop_back();
  ScanNetScene scene;
  scene.scene_id = scene_id_in.empty() ? Basename(dir) : scene_id_in;
  const ScanNetPaths paths = ScanNetPaths::ForScene(dir, scene.scene_id);
  scene.mesh = ReadPlyMesh(paths.mesh);
  if (FileExists(paths.meta)) scene.meta = ReadSceneMeta(paths.meta);
  const bool has_segs = FileExists(paths.segs);
  const bool has_aggregation = FileExists(paths.aggregation);
  CAOA_CHECK_INPUT(has_segs || !has_aggregation, paths.segs,
                   "missing: the aggregation " << paths.aggregation << " needs this segmentation");
  if (has_segs) {
    scene.segmentation = ReadSegmentation(paths.segs);
    CAOA_CHECK_INPUT(scene.segmentation.seg_indices.size() == scene.mesh.NumVertices(), paths.segs,
                     "has " << scene.segmentation.seg_indices.size() << " segIndices but the mesh "
                            << paths.mesh << " has " << scene.mesh.NumVertices() << " vertices");
  }
  // A segmentation without an aggregation is a ScanNet test scan: segments, no instances.
  if (has_aggregation) {
    scene.aggregation = ReadAggregation(paths.aggregation);
    scene.instances = BuildInstances(scene.aggregation, scene.segmentation, paths.aggregation);
  }
  return scene;
}

}  // namespace caoa
