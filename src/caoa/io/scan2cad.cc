#include "caoa/io/scan2cad.h"

#include <fstream>

#include <cmath>

#include "caoa/io/json.h"
#include "caoa/util/check.h"
#include "caoa/util/enum_names.h"
#include "caoa/util/file.h"

namespace caoa {

namespace {

constexpr EnumName<Symmetry> kSymmetryLabels[] = {
    {Symmetry::kNone, "__SYM_NONE"},
    {Symmetry::kRotate2, "__SYM_ROTATE_UP_2"},
    {Symmetry::kRotate4, "__SYM_ROTATE_UP_4"},
    {Symmetry::kRotateInf, "__SYM_ROTATE_UP_INF"},
};

}  // namespace

bool IsFlatModel(const AlignedModel& model) { return IsFlatScale(model.world_from_cad.scale); }

Symmetry ParseSymmetry(const std::string& label) {
  if (const auto symmetry = FindEnum(kSymmetryLabels, label)) return *symmetry;
  throw Error("unknown symmetry label '" + label + "'");
}

const char* SymmetryLabel(Symmetry symmetry) {
  return EnumNameOr(kSymmetryLabels, symmetry, "__SYM_NONE");
}

int SymmetryOrder(Symmetry symmetry) {
  switch (symmetry) {
    case Symmetry::kNone:
      return 1;
    case Symmetry::kRotate2:
      return 2;
    case Symmetry::kRotate4:
      return 4;
    case Symmetry::kRotateInf:
      return 36;
  }
  return 1;
}

namespace {

Pose9 ParseTrs(const Json& trs, const std::string& path, const std::string& where) {
  const Eigen::Vector3d t =
      RequireVector<3>(RequireField(trs, "translation", path, where), path, where + ".translation");
  const Eigen::Vector4d q =
      RequireVector<4>(RequireField(trs, "rotation", path, where), path, where + ".rotation");
  const Eigen::Vector3d s =
      RequireVector<3>(RequireField(trs, "scale", path, where), path, where + ".scale");
  CAOA_CHECK_INPUT(q.norm() > 1e-9, path, where << ".rotation: zero quaternion");
  CAOA_CHECK_INPUT(std::isfinite(q.norm()), path,
                   where << ".rotation: quaternion too large (its norm overflows)");
  CAOA_CHECK_INPUT((s.array() != 0.0).all(), path, where << ".scale: zero scale");
  return Pose9::FromWxyz(t, {q[0], q[1], q[2], q[3]}, s);
}

Json TrsToJson(const Pose9& pose) {
  const auto q = pose.RotationWxyz();
  return {{"translation", {pose.translation.x(), pose.translation.y(), pose.translation.z()}},
          {"rotation", {q[0], q[1], q[2], q[3]}},
          {"scale", {pose.scale.x(), pose.scale.y(), pose.scale.z()}}};
}

std::vector<double> ParseKeypoints(const Json& model, const char* key, const std::string& path,
                                   const std::string& where) {
  std::vector<double> out;
  if (!model.contains(key)) return out;
  const Json& keypoints = model[key];
  if (!keypoints.is_object() || !keypoints.contains("position")) return out;
  const Json& position = keypoints["position"];
  CAOA_CHECK_INPUT(position.is_array() && position.size() % 3 == 0, path,
                   where << "." << key << ".position: expected 3n numbers");
  for (const Json& v : position) out.push_back(RequireNumber(v, path, where + "." + key));
  return out;
}

ScanAnnotation ParseScan(const Json& record, const std::string& path, const std::string& where) {
  ScanAnnotation scan;
  scan.id_scan =
      RequireString(RequireField(record, "id_scan", path, where), path, where + ".id_scan");
  if (record.contains("id_alignment") && record["id_alignment"].is_string()) {
    scan.id_alignment = record["id_alignment"];
  }
  scan.world_from_scan = ParseTrs(RequireField(record, "trs", path, where), path, where + ".trs");
  const Json& models = RequireField(record, "aligned_models", path, where);
  CAOA_CHECK_INPUT(models.is_array(), path, where << ".aligned_models: expected an array");
  for (size_t i = 0; i < models.size(); ++i) {
    const std::string at = StrCat(where, ".aligned_models[", i, "]");
    const Json& m = models[i];
    AlignedModel model;
    model.catid_cad =
        RequireString(RequireField(m, "catid_cad", path, at), path, at + ".catid_cad");
    model.id_cad = RequireString(RequireField(m, "id_cad", path, at), path, at + ".id_cad");
    model.world_from_cad = ParseTrs(RequireField(m, "trs", path, at), path, at + ".trs");
    model.bbox = RequireVector<3>(RequireField(m, "bbox", path, at), path, at + ".bbox");
    model.center = RequireVector<3>(RequireField(m, "center", path, at), path, at + ".center");
    const std::string sym = RequireString(RequireField(m, "sym", path, at), path, at + ".sym");
    try {
      model.sym = ParseSymmetry(sym);
    } catch (const Error&) {
      throw InputError(path, at + ".sym: unknown symmetry label '" + sym + "'");
    }
    if (m.contains("scannet_instance_id")) {
      model.scannet_instance_id =
          RequireInt(m["scannet_instance_id"], path, at + ".scannet_instance_id", -1);
    }
    model.keypoints_cad = ParseKeypoints(m, "keypoints_cad", path, at);
    model.keypoints_scan = ParseKeypoints(m, "keypoints_scan", path, at);
    scan.aligned_models.push_back(std::move(model));
  }
  if (record.contains("n_aligned_models")) {
    const long long n =
        RequireInteger(record["n_aligned_models"], path, where + ".n_aligned_models");
    CAOA_CHECK_INPUT(n == static_cast<long long>(scan.aligned_models.size()), path,
                     where << ".n_aligned_models is " << n << " but aligned_models has "
                           << scan.aligned_models.size() << " entries");
  }
  return scan;
}

Json ScanToJson(const ScanAnnotation& scan, bool with_instance_ids) {
  Json models = Json::array();
  for (const AlignedModel& model : scan.aligned_models) {
    Json m = {{"trs", TrsToJson(model.world_from_cad)},
              {"bbox", {model.bbox.x(), model.bbox.y(), model.bbox.z()}},
              {"center", {model.center.x(), model.center.y(), model.center.z()}},
              {"sym", SymmetryLabel(model.sym)},
              {"id_cad", model.id_cad},
              {"catid_cad", model.catid_cad}};
    if (!model.keypoints_cad.empty()) {
      m["keypoints_cad"] = {{"n_keypoints", model.keypoints_cad.size() / 3},
                            {"position", model.keypoints_cad}};
    }
    if (!model.keypoints_scan.empty()) {
      m["keypoints_scan"] = {{"n_keypoints", model.keypoints_scan.size() / 3},
                             {"position", model.keypoints_scan}};
    }
    if (with_instance_ids) m["scannet_instance_id"] = model.scannet_instance_id;
    models.push_back(std::move(m));
  }
  Json record = {{"id_scan", scan.id_scan},
                 {"trs", TrsToJson(scan.world_from_scan)},
                 {"n_aligned_models", scan.aligned_models.size()},
                 {"aligned_models", models}};
  if (!scan.id_alignment.empty()) record["id_alignment"] = scan.id_alignment;
  return record;
}

}  // namespace

std::vector<ScanAnnotation> ReadFullAnnotations(const std::string& path) {
  const Json json = ReadJsonFile(path);
  CAOA_CHECK_INPUT(json.is_array(), path, "expected an array of scan records");
  std::vector<ScanAnnotation> scans;
  scans.reserve(json.size());
  for (size_t i = 0; i < json.size(); ++i) {
    scans.push_back(ParseScan(json[i], path, StrCat("[", i, "]")));
  }
  return scans;
}

void WriteFullAnnotations(const std::string& path, const std::vector<ScanAnnotation>& scans) {
  Json json = Json::array();
  for (const ScanAnnotation& scan : scans) json.push_back(ScanToJson(scan, false));
  WriteJsonFile(path, json, -1);
}

ScanAnnotation ReadS2cScene(const std::string& path) {
  return ParseScan(ReadJsonFile(path), path, "root");
}

void WriteS2cScene(const std::string& path, const ScanAnnotation& scan) {
  WriteJsonFile(path, ScanToJson(scan, true), 1);
}

std::vector<ScanAnnotation> ReadS2cFolder(const std::string& dir) {
  std::vector<ScanAnnotation> scans;
  for (const std::string& file : ListFiles(dir, ".json")) scans.push_back(ReadS2cScene(file));
  return scans;
}

CadAppearances ReadCadAppearances(const std::string& path) {
  const Json json = ReadJsonFile(path);
  CAOA_CHECK_INPUT(json.is_object(), path, "expected an object keyed by scan id");
  CadAppearances appearances;
  for (const auto& [scan, models] : json.items()) {
    CAOA_CHECK_INPUT(models.is_object(), path, scan << ": expected an object of counts");
    for (const auto& [key, count] : models.items()) {
      appearances[scan][key] = RequireInt(count, path, scan + "." + key, 0);
    }
  }
  return appearances;
}

void WriteCadAppearances(const std::string& path, const CadAppearances& appearances) {
  Json json = Json::object();
  for (const auto& [scan, models] : appearances) {
    json[scan] = Json::object();
    for (const auto& [key, count] : models) json[scan][key] = count;
  }
  WriteJsonFile(path, json, 1);
}

CadAppearances AppearancesFromAnnotations(const std::vector<ScanAnnotation>& scans) {
  CadAppearances appearances;
  for (const ScanAnnotation& scan : scans) {
    auto& models = appearances[scan.id_scan];
    for (const AlignedModel& model : scan.aligned_models) ++models[model.Key()];
  }
  return appearances;
}

Pose9 BenchmarkPoseInScan(const Pose9& world_from_scan, const AlignedModel& model) {
  const Eigen::Matrix4d scan_from_world = world_from_scan.Matrix().inverse();
  return Pose9::FromMatrix(scan_from_world * model.world_from_cad.MatrixCentered(model.center));
}

Pose9 BenchmarkPoseFromScanFromCad(const Eigen::Matrix4d& scan_from_cad,
                                   const Eigen::Vector3d& center) {
  Eigen::Matrix4d shift = Eigen::Matrix4d::Identity();
  shift.topRightCorner<3, 1>() = -center;
  return Pose9::FromMatrix(scan_from_cad * shift);
}

std::vector<ScanAnnotation> ReadScanAnnotations(const std::string& path) {
  if (DirectoryExists(path)) {
    std::vector<ScanAnnotation> scans = ReadS2cFolder(path);
    CAOA_CHECK_INPUT(!scans.empty(), path, "no *.json annotation files in the folder");
    return scans;
  }
  CAOA_CHECK_INPUT(FileExists(path), path, "annotations not found");
  std::ifstream in(path, std::ios::binary);
  char first = 0;
  in >> first;  // Skips white space.
  if (first == '[') return ReadFullAnnotations(path);
  return {ReadS2cScene(path)};
}

}  // namespace caoa
