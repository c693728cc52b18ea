// Nearest-neighbour search in 3D (a k-d tree from nanoflann, hidden behind this interface).
// This one kernel serves Chamfer evaluation, dataset association and the training losses.
#pragma once

#include <memory>
#include <vector>

#include "caoa/geometry/types.h"

namespace caoa {

class KdTree {
 public:
  // Copies `points`; an empty set is allowed (every query then returns index -1).
  explicit KdTree(Points points);
  ~KdTree();
  KdTree(KdTree&&) noexcept;
  KdTree& operator=(KdTree&&) noexcept;

  size_t size() const;
  const Points& points() const;

  // Index and squared distance of the closest point.
  int Nearest(const Vector3f& query, float* squared_distance = nullptr) const;
  // Nearest neighbour of every query (OpenMP-parallel). Either output may be null.
  void NearestAll(const Points& queries, std::vector<int>* indices,
                  std::vector<float>* squared_distances) const;
  // Only neighbours closer than `max_distance`: -1 and infinity where there is none. The same
  // nearest point as NearestAll where one is that close, found faster because the search prunes
  // every branch beyond the distance (a trimmed ICP needs nothing farther).
  void NearestAllWithin(const Points& queries, float max_distance, std::vector<int>* indices,
                        std::vector<float>* squared_distances) const;
  // The k closest points, closest first.
  std::vector<int> KNearest(const Vector3f& query, int k,
                            std::vector<float>* squared_distances = nullptr) const;
  // All points within `radius` (not squared), closest first.
  std::vector<int> WithinRadius(const Vector3f& query, float radius) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Squared distance from each of `queries` to its nearest point in `reference` (brute force
// below a few hundred points, k-d tree above).
std::vector<float> NearestSquaredDistances(const Points& queries, const Points& reference);

}  // namespace caoa
