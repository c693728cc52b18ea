// Point sampling: uniform area-weighted surface sampling, voxel down-sampling, farthest points.
#pragma once

#include <vector>

#include "caoa/geometry/types.h"
#include "caoa/util/random.h"

namespace caoa {

// `count` points uniformly distributed over the surface of `mesh` (each triangle chosen with
// probability proportional to its area, then a uniform barycentric point). With `face_ids`, the
// index of the source face of each point is returned too. An empty or zero-area mesh throws.
Points SampleSurfaceUniform(const TriangleMesh& mesh, size_t count, Rng* rng,
                            std::vector<int>* face_ids = nullptr);

// One representative per occupied voxel of side `voxel_size`: the point closest to the mean of
// the voxel's points. Returns indices into `points`, ordered by first occurrence.
std::vector<int> VoxelDownsampleIndices(const Points& points, float voxel_size);
Points VoxelDownsample(const Points& points, float voxel_size);

// Farthest-point sampling of `count` points (all of them when count >= size), starting from
// `start_index`. O(size * count).
std::vector<int> FarthestPointSampleIndices(const Points& points, size_t count,
                                            int start_index = 0);

// Exactly `count` points: a random subset when there are more, random repeats when fewer (the
// fixed-size resampling used to batch point clouds). Requires a non-empty input.
std::vector<int> ResampleIndices(size_t size, size_t count, Rng* rng);

}  // namespace caoa
