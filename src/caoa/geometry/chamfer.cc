#include "caoa/geometry/chamfer.h"

#include <cmath>

#include "caoa/geometry/knn.h"
#include "caoa/util/check.h"

namespace caoa {

ChamferDistances ComputeChamfer(const Points& a, const Points& b) {
  CAOA_CHECK(!a.empty() && !b.empty()) << "Chamfer distance of an empty point set";
  const std::vector<float> a_to_b = NearestSquaredDistances(a, b);
  const std::vector<float> b_to_a = NearestSquaredDistances(b, a);
  double l1_ab = 0.0, l2_ab = 0.0, l1_ba = 0.0, l2_ba = 0.0;
  for (float d : a_to_b) {
    l1_ab += std::sqrt(static_cast<double>(d));
    l2_ab += d;
  }
  for (float d : b_to_a) {
    l1_ba += std::sqrt(static_cast<double>(d));
    l2_ba += d;
  }
  ChamferDistances result;
  result.a_to_b_l1 = l1_ab / a.size();
  result.b_to_a_l1 = l1_ba / b.size();
  result.l1 = 0.5 * (result.a_to_b_l1 + result.b_to_a_l1);
  result.l2 = l2_ab / a.size() + l2_ba / b.size();
  return result;
}

}  // namespace caoa
