// Chamfer distances in the conventions of the point cloud completion literature (PCN, PoinTr,
// ODGNet and the CAOA paper's Table 2):
//   CD-L1 = (mean_x min_y |x - y| + mean_y min_x |y - x|) / 2
//   CD-L2 = mean_x min_y |x - y|^2 + mean_y min_x |y - x|^2
// Papers report both multiplied by 1000 (ChamferDistances::ReportedL1 / ReportedL2).
#pragma once

#include "caoa/geometry/types.h"

namespace caoa {

struct ChamferDistances {
  double l1 = 0.0;          // CD-L1 in metres (or model units).
  double l2 = 0.0;          // CD-L2 in squared units.
  double a_to_b_l1 = 0.0;   // mean_x min_y |x - y| (accuracy of a against b).
  double b_to_a_l1 = 0.0;   // mean_y min_x |y - x| (completeness).
  double ReportedL1() const { return 1000.0 * l1; }
  double ReportedL2() const { return 1000.0 * l2; }
};

// Both sets must be non-empty (throws caoa::Error otherwise).
ChamferDistances ComputeChamfer(const Points& a, const Points& b);

}  // namespace caoa
