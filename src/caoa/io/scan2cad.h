// Scan2CAD annotation files (`full_annotations.json`, `cad_appearances.json`) and the
// S2C-Completion per-scene JSON, which is a Scan2CAD scan record plus `scannet_instance_id`.
//
// Conventions (checked on the real files): every `trs` is {translation, rotation [qw,qx,qy,qz],
// scale}; the scan trs is world_from_scan (raw ScanNet frame, Z up -> Y-up world); a model trs is
// world_from_cad (ShapeNet frame, +Y up); `bbox` is the half extent and `center` the centre of
// the CAD model's axis-aligned box, both in the CAD frame.
#pragma once

#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "caoa/geometry/pose.h"

namespace caoa {

// Scan2CAD symmetry labels.
enum class Symmetry { kNone, kRotate2, kRotate4, kRotateInf };
Symmetry ParseSymmetry(const std::string& label);  // Throws caoa::Error on unknown labels.
const char* SymmetryLabel(Symmetry symmetry);        // "__SYM_NONE", "__SYM_ROTATE_UP_2", ...
// Number of symmetric copies the benchmark tries: 1, 2, 4 or 36.
int SymmetryOrder(Symmetry symmetry);

struct AlignedModel {
  std::string catid_cad;  // ShapeNet synset, e.g. "03001627".
  std::string id_cad;     // ShapeNet model id.
  Pose9 world_from_cad;
  Eigen::Vector3d bbox = Eigen::Vector3d::Ones();   // Half extent, CAD frame.
  Eigen::Vector3d center = Eigen::Vector3d::Zero(); // Box centre, CAD frame.
  Symmetry sym = Symmetry::kNone;
  int scannet_instance_id = -1;  // S2C-Completion only; -1 = no matching ScanNet instance.
  // Keypoints kept verbatim (3 * n numbers) so files round-trip.
  std::vector<double> keypoints_cad;
  std::vector<double> keypoints_scan;

  std::string Key() const { return catid_cad + "_" + id_cad; }  // cad_appearances key.
};

// Of its world_from_cad scale (geometry/pose.h says why real annotations hold flat models).
bool IsFlatModel(const AlignedModel& model);

struct ScanAnnotation {
  std::string id_scan;
  std::string id_alignment;  // S2C-Completion files carry one; may be empty.
  Pose9 world_from_scan;
  std::vector<AlignedModel> aligned_models;
};

// `full_annotations.json`: an array of scan records.
std::vector<ScanAnnotation> ReadFullAnnotations(const std::string& path);
void WriteFullAnnotations(const std::string& path, const std::vector<ScanAnnotation>& scans);

// One S2C-Completion per-scene file (a single scan record).
ScanAnnotation ReadS2cScene(const std::string& path);
void WriteS2cScene(const std::string& path, const ScanAnnotation& scan);
// Reads every `*.json` in a folder of S2C-Completion per-scene files, sorted by file name.
std::vector<ScanAnnotation> ReadS2cFolder(const std::string& dir);
// Whichever of the three `path` is: a folder of per-scene files (InputError when it has none),
// one per-scene file (a JSON object) or a full_annotations.json (a JSON array).
std::vector<ScanAnnotation> ReadScanAnnotations(const std::string& path);

// `cad_appearances.json`: scan id -> ("catid_id" -> count).
using CadAppearances = std::map<std::string, std::map<std::string, int>>;
CadAppearances ReadCadAppearances(const std::string& path);
void WriteCadAppearances(const std::string& path, const CadAppearances& appearances);
// The appearances implied by a set of annotations (each model counted per scan).
CadAppearances AppearancesFromAnnotations(const std::vector<ScanAnnotation>& scans);

// The benchmark's ground-truth pose of a model in the raw scan frame:
// decompose(inverse(world_from_scan) * world_from_cad * T(-center)).
Pose9 BenchmarkPoseInScan(const Pose9& world_from_scan, const AlignedModel& model);
// The benchmark pose of a CAD model placed at `scan_from_cad` (its raw frame) whose box centre is
// `center`: scan_from_cad * T(-center), i.e. t = t0 - R0 S0 center.
Pose9 BenchmarkPoseFromScanFromCad(const Eigen::Matrix4d& scan_from_cad,
                                   const Eigen::Vector3d& center);

}  // namespace caoa
