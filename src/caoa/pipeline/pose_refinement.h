// Gravity-aware refinement of a network pose (not in the CAOA paper; `--no-refine` turns it off).
//
// Indoor objects stand upright: the CAD model's up axis (+Y) maps to the scan's up axis (+Z), so
// the rotation of a Scan2CAD pose is, up to small tilts, a heading about +Z. OCAM regresses a full
// 3x3 rotation, and its heading is its weakest output (scale and translation are much better).
// The refinement keeps OCAM's scale, snaps its rotation upright, and tries `yaw_candidates`
// headings (OCAM's own and evenly spaced ones); each is polished by a few iterations of a
// heading + translation ICP and scored by a trimmed two-term Chamfer distance:
//   observed points -> posed CAD surface      (the scan must lie on the model), plus
//   posed CAD surface -> completed points     (the model must not stick out of the completion;
//                                               only when a completion is given).
// The search runs on fewer points (search_points); its best few headings are fitted and scored
// again with all points, and the best of them is polished further and returned. Everything is
// deterministic.
#pragma once

#include "caoa/geometry/pose.h"
#include "caoa/geometry/types.h"

namespace caoa {

struct PoseRefinementOptions {
  int yaw_candidates = 12;       // Evenly spaced headings tried besides the network's (30 deg).
  int candidate_iterations = 3;  // ICP iterations per candidate before scoring.
  int final_iterations = 10;     // ICP iterations of the best candidate.
  int max_points = 384;          // Per point set (deterministic subsampling).
  // Per point set during the heading search (0 = max_points). The search was four fifths of the
  // work; with 128 points and the best `search_finalists` headings fitted and scored again with
  // max_points the refinement is 1.8x faster at the same accuracy on the val world (GT masks
  // 93.43% vs 93.74% searching on 384 points, segmenter masks 74.34% vs 73.54%;
  // docs/end-to-end.md, step 7).
  int search_points = 128;
  int search_finalists = 3;
  // Distances are clipped here (metres) so that clutter inside a mask and unobserved parts do not
  // dominate; pairs beyond it do not pull the ICP.
  float trim_distance_m = 0.15f;
  float completion_weight = 1.0f;  // Weight of the CAD -> completion term.
  // Ours, off by default (0). The front / back ambiguity of box-like models: when the returned
  // pose's front (CAD -Z) faces away from `facing_point` (RefinePoseUpright) and the pose turned
  // by 180 degrees, polished the same way, scores at most (1 + front_prior_tolerance) times as
  // much, the turned pose is returned. In the real S2C-Completion annotation the front of 96% of
  // the cabinets, 94% of the bookshelves and 88% of the sofas without symmetry faces the centroid
  // of the scan's other objects (docs/end-to-end.md, "Real scene0000_00, 9-DoF").
  float front_prior_tolerance = 0.0f;
  void Check() const;  // Throws caoa::Error.
};

struct RefinedPose {
  Pose9 pose;
  double score = 0.0;          // Of the returned pose (metres, lower is better).
  double network_score = 0.0;  // Of the network's pose snapped upright, after its ICP.
};

// `observed`: the object's scan points (scan frame, +Z up); `completed`: CAPCM's completion
// (may be empty); `cad`: CAD points in the CAD frame (+Y up); `initial`: the network's
// scan_from_cad. Throws caoa::Error on empty inputs or a non-positive scale.
// `facing_point` (scan frame; null = none): where fronts face, for front_prior_tolerance.
RefinedPose RefinePoseUpright(const Points& observed, const Points& completed, const Points& cad,
                              const Pose9& initial,
                              const PoseRefinementOptions& options = PoseRefinementOptions(),
                              const Eigen::Vector3d* facing_point = nullptr);

// The rotation that takes the CAD frame (+Y up, front -Z) upright into the scan frame (+Z up)
// with heading `yaw` (the CAD's +Z axis turned to (cos yaw, sin yaw, 0)).
Eigen::Matrix3d UprightRotation(double yaw);
// The heading of a rotation's image of the CAD +Z axis in the scan's XY plane.
double HeadingOf(const Eigen::Matrix3d& scan_from_cad_rotation);

}  // namespace caoa
