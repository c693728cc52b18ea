// Box-level scoring of an alignment against an S2C-Completion / Scan2CAD annotation whose CAD
// meshes are not available (the real scene0000_00 in shared/data/real): for every annotated
// object with a ScanNet instance that was aligned, the posed box of the retrieved model is compared
// with the annotated box:
//   centre distance <= max_center_m, heading error <= max_yaw_deg modulo the annotated symmetry,
//   and every extent within max_extent_ratio (height compared directly; the two horizontal
//   extents as a sorted pair, since a model turned by 90 degrees swaps them).
#pragma once

#include <string>
#include <vector>

#include "caoa/io/scan2cad.h"
#include "caoa/io/scannet.h"
#include "caoa/pipeline/aligner.h"
#include "caoa/pipeline/cad_pool.h"

namespace caoa {

struct BoxCriteria {
  double max_center_m = 0.20;
  double max_yaw_deg = 20.0;
  double max_extent_ratio = 0.20;
};

// The box of a CAD model posed in the raw scan frame.
struct PosedBox {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  Eigen::Vector3d extent = Eigen::Vector3d::Zero();  // Full side lengths along the CAD axes (x
                                                     // width, y height, z depth).
  double yaw = 0.0;                                  // Heading about the scan's up axis (+Z).
};

// The annotated box of `model`: inverse(world_from_scan) * world_from_cad applied to the CAD box.
// Finite for every real annotated model, flat ones included (their extent is ~0 along the flat
// axis, so that no prediction passes the extent test, as none passes the benchmark's scale test).
PosedBox AnnotatedBox(const ScanAnnotation& annotation, const AlignedModel& model);

struct BoxOutcome {
  int model_index = 0;  // In the annotation.
  std::string catid_cad;
  int instance_object_id = -1;  // Aggregation objectId of its instance; -1 none.
  bool aligned = false;         // An alignment exists for that instance.
  double center_m = 0.0, yaw_deg = 0.0, extent_error = 0.0;  // When aligned.
  Eigen::Vector3d predicted_extent = Eigen::Vector3d::Zero(), true_extent = Eigen::Vector3d::Zero();
  bool passes = false;
};

struct BoxEvaluation {
  std::vector<BoxOutcome> outcomes;  // Annotated objects with an instance.
  int with_instance = 0, aligned = 0, passed = 0;
  std::string ToMarkdown() const;  // One row per outcome + totals.
};

// `instances` are the scan's ground-truth instances (to map scannet_instance_id to objectId, which
// ObjectAlignment::instance_id holds for ground-truth masks).
BoxEvaluation EvaluateBoxes(const SceneAlignment& alignment, const ScanAnnotation& annotation,
                            const ScanInstances& instances, CadPool& library,
                            const BoxCriteria& criteria = BoxCriteria());

}  // namespace caoa
