#include "caoa/geometry/sampling.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <unordered_map>

#include "caoa/util/check.h"

namespace caoa {

Points SampleSurfaceUniform(const TriangleMesh& mesh, size_t count, Rng* rng,
                            std::vector<int>* face_ids) {
  CAOA_CHECK(!mesh.faces.empty()) << "cannot sample an empty mesh";
  std::vector<double> cumulative(mesh.faces.size());
  double total = 0.0;
  for (size_t i = 0; i < mesh.faces.size(); ++i) {
    const Vector3i& f = mesh.faces[i];
    const Vector3d a = mesh.vertices[f[0]].cast<double>();
    const Vector3d b = mesh.vertices[f[1]].cast<double>();
    const Vector3d c = mesh.vertices[f[2]].cast<double>();
    total += 0.5 * (b - a).cross(c - a).norm();
    cumulative[i] = total;
  }
  CAOA_CHECK(total > 0.0 && std::isfinite(total)) << "mesh has zero or non-finite area";
  Points samples;
  samples.reserve(count);
  if (face_ids) face_ids->clear();
  for (size_t k = 0; k < count; ++k) {
    const double target = rng->Uniform() * total;
    size_t face = std::upper_bound(cumulative.begin(), cumulative.end(), target) -
                  cumulative.begin();
    face = std::min(face, mesh.faces.size() - 1);
    double u = rng->Uniform();
    double v = rng->Uniform();
    if (u + v > 1.0) {  // Reflect into the triangle: uniform barycentric coordinates.
      u = 1.0 - u;
      v = 1.0 - v;
    }
    const Vector3i& f = mesh.faces[face];
    const Vector3d a = mesh.vertices[f[0]].cast<double>();
    const Vector3d b = mesh.vertices[f[1]].cast<double>();
    const Vector3d c = mesh.vertices[f[2]].cast<double>();
    samples.push_back((a + u * (b - a) + v * (c - a)).cast<float>());
    if (face_ids) face_ids->push_back(static_cast<int>(face));
  }
  return samples;
}

std::vector<int> VoxelDownsampleIndices(const Points& points, float voxel_size) {
  CAOA_CHECK(voxel_size > 0.0f) << "voxel size must be positive";
  struct Cell {
    Vector3d sum = Vector3d::Zero();
    int count = 0;
    int order = 0;
    std::vector<int> members;
  };
  auto key_of = [voxel_size](const Vector3f& p) {
    const int64_t x = static_cast<int64_t>(std::floor(p.x() / voxel_size));
    const int64_t y = static_cast<int64_t>(std::floor(p.y() / voxel_size));
    const int64_t z = static_cast<int64_t>(std::floor(p.z() / voxel_size));
    return (x * 73856093) ^ (y * 19349663) ^ (z * 83492791) ^ ((x & 0xFFFF) << 40);
  };
  // Hash collisions would merge voxels; the exact integer key is kept to separate them.
  std::unordered_map<int64_t, std::vector<std::pair<Eigen::Matrix<int64_t, 3, 1>, Cell>>> cells;
  int order = 0;
  for (size_t i = 0; i < points.size(); ++i) {
    const Vector3f& p = points[i];
    const Eigen::Matrix<int64_t, 3, 1> exact(static_cast<int64_t>(std::floor(p.x() / voxel_size)),
                                             static_cast<int64_t>(std::floor(p.y() / voxel_size)),
                                             static_cast<int64_t>(std::floor(p.z() / voxel_size)));
    auto& bucket = cells[key_of(p)];
    Cell* cell = nullptr;
    for (auto& entry : bucket) {
      if (entry.first == exact) cell = &entry.second;
    }
    if (cell == nullptr) {
      bucket.push_back({exact, Cell{}});
      cell = &bucket.back().second;
      cell->order = order++;
    }
    cell->sum += p.cast<double>();
    ++cell->count;
    cell->members.push_back(static_cast<int>(i));
  }
  std::vector<int> chosen(order, -1);
  for (const auto& bucket : cells) {
    for (const auto& entry : bucket.second) {
      const Cell& cell = entry.second;
      const Vector3d mean = cell.sum / cell.count;
      int best = cell.members.front();
      double best_distance = std::numeric_limits<double>::infinity();
      for (int member : cell.members) {
        const double d = (points[member].cast<double>() - mean).squaredNorm();
        if (d < best_distance) {
          best_distance = d;
          best = member;
        }
      }
      chosen[cell.order] = best;
    }
  }
  return chosen;
}

Points VoxelDownsample(const Points& points, float voxel_size) {
  Points out;
  for (int i : VoxelDownsampleIndices(points, voxel_size)) out.push_back(points[i]);
  return out;
}

std::vector<int> FarthestPointSampleIndices(const Points& points, size_t count, int start_index) {
  const size_t n = points.size();
  if (count >= n) {
    std::vector<int> all(n);
    std::iota(all.begin(), all.end(), 0);
    return all;
  }
  CAOA_CHECK(start_index >= 0 && static_cast<size_t>(start_index) < n) << "bad start index";
  std::vector<float> distance(n, std::numeric_limits<float>::infinity());
  std::vector<int> chosen;
  chosen.reserve(count);
  int current = start_index;
  for (size_t k = 0; k < count; ++k) {
    chosen.push_back(current);
    const Vector3f& c = points[current];
    int farthest = 0;
    float farthest_distance = -1.0f;
    for (size_t i = 0; i < n; ++i) {
      const float d = (points[i] - c).squaredNorm();
      if (d < distance[i]) distance[i] = d;
      if (distance[i] > farthest_distance) {
        farthest_distance = distance[i];
        farthest = static_cast<int>(i);
      }
    }
    current = farthest;
  }
  return chosen;
}

std::vector<int> ResampleIndices(size_t size, size_t count, Rng* rng) {
  CAOA_CHECK(size > 0) << "cannot resample an empty set";
  std::vector<int> indices(size);
  std::iota(indices.begin(), indices.end(), 0);
  // Fisher-Yates with our own generator (std::shuffle differs between standard libraries).
  for (size_t i = size; i > 1; --i) {
    const size_t j = static_cast<size_t>(rng->UniformInt(0, static_cast<int>(i - 1)));
    std::swap(indices[i - 1], indices[j]);
  }
  if (count <= size) {
    indices.resize(count);
    return indices;
  }
  while (indices.size() < count) indices.push_back(rng->UniformInt(0, static_cast<int>(size) - 1));
  return indices;
}

}  // namespace caoa
