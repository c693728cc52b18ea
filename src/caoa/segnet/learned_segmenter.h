// The learned instance segmenter (issue #22): learned merging of over-segments.
//
// ScanNet's instances are unions of the scan's over-segments (the aggregation is built from the
// `.segs.json` segments), so a correct merge of segments can reach every annotated object; the
// ScanNet twin's segments are made by the same graph segmentation. The segmenter
//   1. over-segments the scan (segment_graph.h: the segs file, the mesh segmentation or, for a
//      point cloud, the same rule on a k-NN graph);
//   2. embeds every cluster (a union of segments) with a small point network: a shared MLP on up
//      to `points_per_cluster` sampled points (offsets from the centroid in metres, height above
//      the floor, normal, colour), max-pooled, joined with cheap descriptors (size, extent,
//      height range, mean colour, verticality);
//   3. scores every pair of adjacent clusters with an affinity MLP on both embeddings (symmetric)
//      and pair features (distances, contact size, colour / normal difference, height overlap);
//   4. merges agglomeratively in batched rounds: pairs above `merge_threshold` by falling
//      affinity, each cluster at most once per round, the merged clusters embedded again and
//      their affinities recomputed, until no adjacent pair exceeds the threshold;
//   5. classifies every final cluster: "none" (no CAD object), one of the CAD synsets, or
//      structure (wall, floor, ceiling: dropped from the output).
// Torch-free header; the network lives in the .cc (LibTorch).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "caoa/geometry/types.h"
#include "caoa/io/scannet.h"
#include "caoa/segment/segment.h"
#include "caoa/segnet/segment_graph.h"

namespace caoa {

constexpr char kLearnedSegmenterKind[] = "segmenter";
constexpr char kStructureClass[] = "structure";

struct LearnedSegmenterOptions {
  // The network (fixed when it is built; stored in the model file).
  int points_per_cluster = 64;  // Points sampled of each cluster for the point network.
  int point_width = 128;        // Width of the point MLP (and of the embedding).
  int hidden_width = 128;       // Width of the affinity and category heads.
  // Classes: [0] "" (none), then CAD synsets, then "structure" (kStructureClass).
  std::vector<std::string> classes;
  // Inference (stored in the file too; chosen on the twin's validation scans by training).
  SegmentGraphOptions graph;
  double merge_threshold = 0.5;  // Merge adjacent clusters with affinity above this.
  int max_rounds = 200;          // Merge rounds at most.
  int min_instance_points = 40;  // Final clusters with fewer vertices are dropped.
  void Check() const;            // Throws InputError.
};

class LearnedSegmenter {
 public:
  // A network with fresh weights (seeded).
  LearnedSegmenter(LearnedSegmenterOptions options, uint64_t seed);
  ~LearnedSegmenter();
  LearnedSegmenter(LearnedSegmenter&&) noexcept;
  LearnedSegmenter& operator=(LearnedSegmenter&&) noexcept;

  // Throws InputError naming the file when it is missing, not a network file, of another kind,
  // or its options or tensors do not fit.
  static LearnedSegmenter Load(const std::string& path);
  void Save(const std::string& path) const;  // Atomic (nn/checkpoint.h).

  // Every final cluster of the scan but structure, "none" ones included (synset ""), ordered by
  // smallest vertex. `scan` may have no faces (a point cloud) and no colours; `file_segments`
  // may be null. Deterministic. Throws InputError naming `scene_id` for bad input.
  std::vector<SegmentedInstance> Segment(const std::string& scene_id, const TriangleMesh& scan,
                                         const Segmentation* file_segments) const;
  // The same on a built graph, with a merge threshold (threshold < 0: the options').
  std::vector<SegmentedInstance> SegmentGraphed(const SegmentGraph& graph,
                                                double threshold = -1.0) const;

  const LearnedSegmenterOptions& options() const;
  LearnedSegmenterOptions& mutable_options();
  struct Impl;
  Impl& impl() const { return *impl_; }

 private:
  explicit LearnedSegmenter(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// Whether `path` holds a learned segmenter (a network file of kind "segmenter") rather than the
// rule segmenter's JSON: by its content, not its name.
bool IsLearnedSegmenterFile(const std::string& path);

}  // namespace caoa
