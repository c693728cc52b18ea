// Plausible real sizes of the Scan2CAD benchmark classes, so that a pose which scales a model to an
// implausible size (a bed-sized segmenter cluster posed as a table 8.7 times its model's size, a
// chair metres tall) is rejected instead of predicted.
#pragma once

#include <string>

#include <Eigen/Core>

#include "caoa/geometry/types.h"

namespace caoa {

// The posed box diagonal (metres) a class's objects may have.
struct DiagonalRange {
  double min_m = 0.0, max_m = 0.0;
};

// The range for the benchmark class of `synset` (unknown synsets: the class "other"): half the 1st
// to 1.5 times the 99th percentile of the diagonals of that class in the real Scan2CAD annotation.
DiagonalRange PlausibleDiagonal(const std::string& synset);

// The diagonal of a model's box (half extents in its CAD frame) scaled by `scale` (per axis).
double PosedDiagonal(const Vector3f& bbox_half_extent, const Eigen::Vector3d& scale);

// Why a model of `synset` posed with `scale` has an implausible size; "" when it is plausible
// (also for a non-finite scale, which the pose's own checks report).
std::string ImplausibleSizeReason(const std::string& synset, const Vector3f& bbox_half_extent,
                                  const Eigen::Vector3d& scale);

}  // namespace caoa
