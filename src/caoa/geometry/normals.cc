#include "caoa/geometry/normals.h"

#include <algorithm>
#include <vector>

#include <Eigen/Eigenvalues>

#include "caoa/geometry/knn.h"
#include "caoa/util/check.h"

namespace caoa {

Points EstimateNormals(const Points& points, int neighbors) {
  CAOA_CHECK_GE(neighbors, 3);
  Points normals(points.size(), Vector3f::UnitZ());
  if (points.size() < 3) return normals;
  const KdTree tree(points);
  const int k = std::min<int>(neighbors, static_cast<int>(points.size()));
  const int n = static_cast<int>(points.size());
#pragma omp parallel for schedule(static) if (n > 4096)
  for (int i = 0; i < n; ++i) {
    const std::vector<int> near = tree.KNearest(points[i], k);
    if (near.size() < 3) continue;
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (int j : near) mean += points[j].cast<double>();
    mean /= static_cast<double>(near.size());
    Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
    for (int j : near) {
      const Eigen::Vector3d d = points[j].cast<double>() - mean;
      covariance += d * d.transpose();
    }
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(covariance);
    if (solver.info() != Eigen::Success || solver.eigenvalues()(1) <= 0) continue;
    normals[i] = solver.eigenvectors().col(0).normalized().cast<float>();
  }
  return normals;
}

}  // namespace caoa
