#include "caoa/geometry/knn.h"

#include <limits>
#include <nanoflann.hpp>

#include "caoa/util/check.h"

namespace caoa {
namespace {

struct PointsAdaptor {
  const Points* points;
  size_t kdtree_get_point_count() const { return points->size(); }
  float kdtree_get_pt(size_t index, size_t dim) const { return (*points)[index][dim]; }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;
  }
};

using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, PointsAdaptor>,
                                                 PointsAdaptor, 3, size_t>;
}  // namespace

struct KdTree::Impl {
  Points points;
  PointsAdaptor adaptor;
  std::unique_ptr<Tree> tree;
};

KdTree::KdTree(Points points) : impl_(std::make_unique<Impl>()) {
  impl_->points = std::move(points);
  impl_->adaptor.points = &impl_->points;
  if (!impl_->points.empty()) {
    impl_->tree =
        std::make_unique<Tree>(3, impl_->adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(16));
    impl_->tree->buildIndex();
  }
}

KdTree::~KdTree() = default;
KdTree::KdTree(KdTree&&) noexcept = default;
KdTree& KdTree::operator=(KdTree&&) noexcept = default;

size_t KdTree::size() const { return impl_->points.size(); }
const Points& KdTree::points() const { return impl_->points; }

int KdTree::Nearest(const Vector3f& query, float* squared_distance) const {
  if (!impl_->tree) {
    if (squared_distance) *squared_distance = std::numeric_limits<float>::infinity();
    return -1;
  }
  size_t index = 0;
  float distance = 0.0f;
  nanoflann::KNNResultSet<float, size_t> result(1);
  result.init(&index, &distance);
  impl_->tree->findNeighbors(result, query.data(), nanoflann::SearchParams());
  if (squared_distance) *squared_distance = distance;
  return static_cast<int>(index);
}

void KdTree::NearestAll(const Points& queries, std::vector<int>* indices,
                        std::vector<float>* squared_distances) const {
  const int64_t n = static_cast<int64_t>(queries.size());
  if (indices) indices->assign(n, -1);
  if (squared_distances) squared_distances->assign(n, std::numeric_limits<float>::infinity());
#pragma omp parallel for schedule(static) if (n > 2048)
  for (int64_t i = 0; i < n; ++i) {
    float d = 0.0f;
    const int index = Nearest(queries[i], &d);
    if (indices) (*indices)[i] = index;
    if (squared_distances) (*squared_distances)[i] = d;
  }
}

namespace {
// One nearest neighbour closer than a bound: nanoflann's result-set interface with the bound as
// the initial worst distance, so the search never descends farther.
class BoundedNearestResult {
 public:
  explicit BoundedNearestResult(float squared_bound) : distance_(squared_bound) {}
  float worstDist() const { return distance_; }
  bool full() const { return true; }
  bool addPoint(float distance, size_t index) {
    if (distance < distance_) {
      distance_ = distance;
      index_ = static_cast<int>(index);
    }
    return true;
  }
  int index() const { return index_; }
  float distance() const { return distance_; }

 private:
  float distance_;
  int index_ = -1;
};
}  // namespace

void KdTree::NearestAllWithin(const Points& queries, float max_distance, std::vector<int>* indices,
                              std::vector<float>* squared_distances) const {
  CAOA_CHECK(max_distance > 0.0f) << "NearestAllWithin: max distance " << max_distance;
  const size_t n = queries.size();
  if (indices) indices->assign(n, -1);
  if (squared_distances) squared_distances->assign(n, std::numeric_limits<float>::infinity());
  if (!impl_->tree) return;
  const nanoflann::SearchParams params;
  for (size_t i = 0; i < n; ++i) {
    BoundedNearestResult result(max_distance * max_distance);
    impl_->tree->findNeighbors(result, queries[i].data(), params);
    if (result.index() < 0) continue;
    if (indices) (*indices)[i] = result.index();
    if (squared_distances) (*squared_distances)[i] = result.distance();
  }
}

std::vector<int> KdTree::KNearest(const Vector3f& query, int k,
                                  std::vector<float>* squared_distances) const {
  CAOA_CHECK(k >= 0) << "negative k";
  const size_t count = std::min<size_t>(k, size());
  std::vector<size_t> found(count);
  std::vector<float> distances(count);
  if (count > 0) {
    const size_t got = impl_->tree->knnSearch(query.data(), count, found.data(), distances.data());
    found.resize(got);
    distances.resize(got);
  }
  if (squared_distances) *squared_distances = distances;
  return std::vector<int>(found.begin(), found.end());
}

std::vector<int> KdTree::WithinRadius(const Vector3f& query, float radius) const {
  std::vector<int> out;
  if (!impl_->tree) return out;
  std::vector<std::pair<size_t, float>> matches;
  nanoflann::SearchParams params;
  params.sorted = true;
  impl_->tree->radiusSearch(query.data(), radius * radius, matches, params);
  out.reserve(matches.size());
  for (const auto& m : matches) out.push_back(static_cast<int>(m.first));
  return out;
}

std::vector<float> NearestSquaredDistances(const Points& queries, const Points& reference) {
  std::vector<float> result(queries.size(), std::numeric_limits<float>::infinity());
  if (reference.empty()) return result;
  if (reference.size() <= 256) {
    for (size_t i = 0; i < queries.size(); ++i) {
      float best = std::numeric_limits<float>::infinity();
      for (const Vector3f& r : reference) best = std::min(best, (queries[i] - r).squaredNorm());
      result[i] = best;
    }
    return result;
  }
  KdTree tree(reference);
  tree.NearestAll(queries, nullptr, &result);
  return result;
}

}  // namespace caoa
