// ScanNet scans exported as labelled points (the VoteNet / mmdetection3d layout), as in
// ../shared/data/real/scannet_points/<scene>/:
//   <scene>_vert_all.npy       (N, 6) float32: x, y, z (m, the axis-aligned ScanNet frame), r, g, b
//                              (0..255): the `_vh_clean_2.ply` vertices in file order with the
//                              scan's axisAlignment applied
//   <scene>_ins_label_all.npy  (N,) uint32 instance id, 0 = unannotated
//   <scene>_sem_label_all.npy  (N,) uint32 NYU40 class id, 0 = unannotated
//   <scene>_bbox.npy           (M, 7) float64 (cx, cy, cz, dx, dy, dz, nyu40): the axis-aligned
//                              box of each instance of the 18 detection classes, ascending id
// A scan without a mesh: readers of this format give per-point ground truth for segmenter
// evaluation (no faces, no segments, no aggregation).
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "caoa/geometry/types.h"

namespace caoa {

// The ScanNet detection benchmark's 18 NYU40 classes (the classes `_bbox.npy` has rows for).
const std::vector<int>& ScanNetDetectionNyu40Classes();

struct ScanNetPointBox {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  Eigen::Vector3d size = Eigen::Vector3d::Zero();  // Full side lengths.
  int nyu40 = 0;
};

struct ScanNetPointCloud {
  std::string scene_id;
  Points positions;
  Points colors;                       // RGB in [0, 1].
  std::vector<int> instance;           // Per point, 0 = unannotated.
  std::vector<int> nyu40;              // Per point, 0 = unannotated.
  std::vector<ScanNetPointBox> boxes;  // Empty when the scan has no `_bbox.npy`.

  // Instance id -> its NYU40 class (the most frequent one of its points; the export gives each
  // instance one class). Ids with no point are absent.
  std::vector<std::pair<int, int>> InstanceClasses() const;
};

// Reads the three per-point arrays (required) and the boxes (optional) of `scene_id` (default: the
// folder's name). Throws InputError naming the file: missing arrays, wrong dtype or shape, arrays
// of different lengths, non-finite coordinates, colours outside 0..255, a box row with a
// non-finite value, a negative size or a class outside 1..40.
ScanNetPointCloud ReadScanNetPoints(const std::string& dir, const std::string& scene_id = "");

}  // namespace caoa
