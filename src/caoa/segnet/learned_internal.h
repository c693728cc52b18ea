// The learned segmenter's network and features (LibTorch), shared by inference and training.
#pragma once

#include <torch/torch.h>

#include <vector>

#include "caoa/nn/checkpoint.h"
#include "caoa/segnet/learned_segmenter.h"
#include "caoa/segnet/segment_graph.h"

namespace caoa {
namespace segnet {

constexpr int kPointFeatures = 10;    // Offset (3), height above floor, normal (3), colour (3).
constexpr int kClusterFeatures = 13;  // ClusterDescriptor.
constexpr int kPairFeatures = 13;     // PairFeatures.

struct SegmenterNetImpl : torch::nn::Module {
  SegmenterNetImpl(int point_width, int hidden_width, int num_classes);
  // points [B, N, kPointFeatures], descriptors [B, kClusterFeatures] -> [B, point_width].
  torch::Tensor Embed(const torch::Tensor& points, const torch::Tensor& descriptors);
  // Embeddings [P, W] of both sides and pair features [P, kPairFeatures] -> logits [P].
  torch::Tensor Affinity(const torch::Tensor& a, const torch::Tensor& b, const torch::Tensor& pair);
  // Embeddings [B, W] -> class logits [B, C].
  torch::Tensor Classify(const torch::Tensor& embeddings);
  torch::nn::Sequential point_mlp{nullptr}, embed_mlp{nullptr}, affinity_mlp{nullptr},
      class_mlp{nullptr};
};
TORCH_MODULE(SegmenterNet);

// A cluster: its segments and their summed statistics.
struct Cluster {
  std::vector<int> segments;
  ClusterStats stats;
};

// Network inputs of clusters: points [B, N, kPointFeatures] and descriptors [B, kClusterFeatures].
// The N points are drawn by systematic sampling over the segments' samples, each weighted by
// its segment's share of the cluster's vertices (deterministic).
std::pair<torch::Tensor, torch::Tensor> ClusterInputs(const SegmentGraph& graph,
                                                      const std::vector<const Cluster*>& clusters,
                                                      int points_per_cluster);
// Pair features [kPairFeatures] of two clusters joined by `contact` graph edges.
void PairFeatures(const SegmentGraph& graph, const ClusterStats& a, const ClusterStats& b,
                  int contact, float* out);

NetworkOptionValues OptionValues(const LearnedSegmenterOptions& options);
LearnedSegmenterOptions OptionsFromValues(const NetworkOptionValues& values,
                                          const std::string& path);

}  // namespace segnet

struct LearnedSegmenter::Impl {
  LearnedSegmenterOptions options;
  segnet::SegmenterNet net{nullptr};
};

}  // namespace caoa
