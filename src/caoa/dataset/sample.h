// One point cloud completion sample, the unit of every completion dataset in caoa
// (S2C-Completion, SN-Indoor, PCN style, ShapeNet-55/34 style).
//
// Network input features are (x, y, z, +1) for object points and (x, y, z, -1) for context
// points, as in the CAOA paper; MakeInputFeatures() builds them.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "caoa/geometry/pose.h"
#include "caoa/geometry/types.h"
#include "caoa/io/scan2cad.h"

namespace caoa {

enum class DatasetKind { kS2cCompletion, kSnIndoor, kPcn, kShapeNet55, kShapeNet34 };
const char* DatasetKindName(DatasetKind kind);  // "s2c", "sn-indoor", "pcn", "shapenet55", ...
DatasetKind ParseDatasetKind(const std::string& name);  // Throws InputError on unknown names.

struct CompletionSample {
  DatasetKind kind = DatasetKind::kS2cCompletion;
  std::string sample_id;     // Unique within a dataset, e.g. "scene0000_00/3" or a model key.
  std::string scene_id;      // Empty for object-only datasets.
  std::string catid_cad;     // ShapeNet synset.
  std::string id_cad;        // ShapeNet model id.
  Symmetry symmetry = Symmetry::kNone;
  std::string split = "train";  // "train" or "test".
  // Frame of all three point sets: the scan frame (metres) for S2C-Completion; the ShapeNet
  // normalised model frame for the synthetic datasets.
  Points object;   // Partial observation (flag +1).
  Points context;  // Surrounding scene points (flag -1); empty for the synthetic datasets.
  Points target;   // Uniform samples of the complete (posed) CAD surface.
  // S2C-Completion: the pose that maps CAD model coordinates into the scan frame
  // (inverse(world_from_scan) * world_from_cad, no -center shift; BenchmarkPoseFromScanFromCad
  // gives the benchmark convention) and the CAD box (half extent, centre; CAD frame).
  // Identity / the model's own box for synthetic samples.
  Pose9 scan_from_cad;
  Eigen::Vector3d cad_bbox = Eigen::Vector3d::Constant(0.5);
  Eigen::Vector3d cad_center = Eigen::Vector3d::Zero();
  int scannet_instance_id = -1;  // S2C-Completion only.
  bool association_ambiguous = false;  // S2C builder: resolved by best score, not accepted clearly.
};

// Row-major N x 4 features: object points with +1, then context points with -1.
std::vector<float> MakeInputFeatures(const CompletionSample& sample);

}  // namespace caoa
