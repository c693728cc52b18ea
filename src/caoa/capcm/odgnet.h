// ODGNet for CAPCM (Cai et al., "Orthogonal Dictionary Guided Shape Completion Network for Point
// Cloud", AAAI 2024), on LibTorch. Internal to capcm/ (CapcmNetImpl owns one when
// CapcmNetworkOptions::architecture is kOdgnet); pulls in torch/torch.h.
//
// Structure, after the paper and its public code (the facts, not the code):
//   encoder    set abstraction (farthest-point centres on the object, k-NN among object and
//              context points, PointNet MLP + max), a vector-attention point transformer over the
//              centres' k-NN, a second set abstraction + transformer, a grouped-all set
//              abstraction -> the shape code;
//   seeds      the shape code expanded to num_seeds / 16 features, two x2 transposed expansions,
//              each followed by attention over a learned dictionary (DictionaryRefine), the second
//              set abstraction's features joined in between; the features are decoded to
//              num_seeds / 2 seed points and merged with the num_seeds / 2 input centres;
//   upsampler  one stage per up factor: the seeds' features interpolated at the points (3-NN),
//              two upsampling transformers (the second expands every point to `factor`
//              children), tanh offsets added to the repeated parents.
// All tensors are channels-last (B x N x C).
#pragma once

#include <torch/torch.h>

#include <cstdint>
#include <vector>

#include "caoa/capcm/capcm_options.h"

namespace caoa {

// Multiply-adds of the linear layers and attention products of one forward pass, when enabled.
struct MacCounter {
  bool enabled = false;
  int64_t count = 0;
  void Add(int64_t macs) {
    if (enabled) count += macs;
  }
};

// layer(x), counting rows x in x out multiply-adds.
torch::Tensor ApplyLinear(torch::nn::Linear& layer, const torch::Tensor& x, MacCounter* counter);

// ||normalize_columns(D)^T normalize_columns(D) - I||^2 / atoms^2 for a dictionary D (dim x atoms,
// one atom per column): zero when the atoms are orthogonal, positive otherwise. ODGNet's
// orthogonality constraint (the mean squared error of the atoms' Gram matrix to the identity).
torch::Tensor OrthogonalityLoss(const torch::Tensor& dictionary);

// Two-layer MLP with a linear shortcut: fc2(relu(fc1(x))) + shortcut(x).
class ResidualMlpImpl : public torch::nn::Module {
 public:
  ResidualMlpImpl(int64_t in, int64_t hidden, int64_t out);
  torch::Tensor forward(const torch::Tensor& x, MacCounter* counter);

 private:
  torch::nn::Linear fc1_{nullptr}, fc2_{nullptr}, shortcut_{nullptr};
};
TORCH_MODULE(ResidualMlp);

// Linear -> BatchNorm (over the last dimension) -> ReLU -> Linear, applied to every row.
class NormMlpImpl : public torch::nn::Module {
 public:
  NormMlpImpl(int64_t in, int64_t hidden, int64_t out);
  torch::Tensor forward(const torch::Tensor& x, MacCounter* counter);

 private:
  torch::nn::Linear fc1_{nullptr}, fc2_{nullptr};
  torch::nn::BatchNorm1d norm_{nullptr};
};
TORCH_MODULE(NormMlp);

// PointNet set abstraction over given neighbourhoods: max_k fc2(relu(fc1([p_j - c, f_j]))). The
// first layer is split into a per-point term (computed once for all N points) and a per-centre
// term (the same numbers as the concatenation, with N instead of S x k rows).
class SetAbstractionImpl : public torch::nn::Module {
 public:
  SetAbstractionImpl(int64_t in_features, int64_t hidden, int64_t out);
  // points B x N x 3, features B x N x C, centers B x S x 3, neighbors B x S x k (into N).
  torch::Tensor forward(const torch::Tensor& points, const torch::Tensor& features,
                        const torch::Tensor& centers, const torch::Tensor& neighbors,
                        MacCounter* counter);
  // All N points as one group around the origin: B x out.
  torch::Tensor GroupAll(const torch::Tensor& points, const torch::Tensor& features,
                         MacCounter* counter);

 private:
  torch::nn::Linear feature_{nullptr}, offset_{nullptr}, out_{nullptr};
};
TORCH_MODULE(SetAbstraction);

// Point-transformer vector attention over k-NN with a residual: y_i = x_i + W_end sum_j
// softmax_j(mlp(q_i - k_j + pe_ij)) (.) (v_j + pe_ij), pe_ij = mlp(p_i - p_j).
class PointTransformerImpl : public torch::nn::Module {
 public:
  PointTransformerImpl(int64_t in, int64_t dim, int64_t hidden_multiplier);
  // x B x S x in, points B x S x 3, neighbors B x S x k (into S).
  torch::Tensor forward(const torch::Tensor& x, const torch::Tensor& points,
                        const torch::Tensor& neighbors, MacCounter* counter);

 private:
  torch::nn::Linear start_{nullptr}, query_{nullptr}, key_{nullptr}, value_{nullptr}, end_{nullptr};
  NormMlp position_{nullptr}, attention_{nullptr};
};
TORCH_MODULE(PointTransformer);

// Orthogonal-dictionary refinement: every feature attends over the learned atoms (scaled
// dot-product of projected features and projected atoms) and is averaged with what it reads.
class DictionaryRefineImpl : public torch::nn::Module {
 public:
  DictionaryRefineImpl(int64_t dim, int64_t atoms, int64_t hidden);
  torch::Tensor forward(const torch::Tensor& features, MacCounter* counter);  // B x N x dim
  const torch::Tensor& dictionary() const { return dictionary_; }             // dim x atoms

 private:
  torch::Tensor dictionary_;
  torch::nn::Linear query_{nullptr}, key_{nullptr};
};
TORCH_MODULE(DictionaryRefine);

// Upsampling transformer: vector attention over the k-NN of the points whose attention MLP ends
// in `factor` x dim outputs, one attention per child (a transposed convolution over the point
// axis), so that every point becomes `factor` feature rows (parent i -> rows i * factor + c).
class UpTransformerImpl : public torch::nn::Module {
 public:
  UpTransformerImpl(int64_t channels, int64_t dim, int64_t hidden_multiplier, int64_t factor);
  // points B x N x 3; key, query, up_features B x N x channels; neighbors B x N x k.
  // Returns B x (N * factor) x channels.
  torch::Tensor forward(const torch::Tensor& points, const torch::Tensor& key,
                        const torch::Tensor& query, const torch::Tensor& up_features,
                        const torch::Tensor& neighbors, MacCounter* counter);

 private:
  int64_t factor_;
  ResidualMlp value_mlp_{nullptr};
  torch::nn::Linear key_{nullptr}, query_{nullptr}, value_{nullptr}, up_feature_{nullptr},
      end_{nullptr};
  NormMlp position_{nullptr}, attention_{nullptr};
};
TORCH_MODULE(UpTransformer);

// One upsampling stage: points B x N x 3 -> B x (N * factor) x 3 (and the stage's features,
// the keys of the next stage).
class UpStageImpl : public torch::nn::Module {
 public:
  UpStageImpl(const OdgnetOptions& options, int64_t factor);
  std::pair<torch::Tensor, torch::Tensor> forward(const torch::Tensor& points,
                                                  const torch::Tensor& seeds,
                                                  const torch::Tensor& seed_features,
                                                  const torch::Tensor& previous_keys,
                                                  MacCounter* counter);

 private:
  int64_t factor_, neighbors_;
  torch::nn::Linear point1_{nullptr}, point2_{nullptr}, query1_{nullptr}, query2_{nullptr};
  UpTransformer first_{nullptr}, second_{nullptr};
  ResidualMlp child_feature_{nullptr};
  torch::nn::Linear delta1_{nullptr}, delta2_{nullptr};
};
TORCH_MODULE(UpStage);

struct OdgnetOutput {
  torch::Tensor coarse;                     // B x num_seeds x 3: input centres + seeds.
  std::vector<torch::Tensor> stages;        // One per up factor; the last is the completion.
  std::vector<torch::Tensor> dictionaries;  // Every dictionary (dim x atoms).
};

class OdgnetImpl : public torch::nn::Module {
 public:
  explicit OdgnetImpl(const OdgnetOptions& options);
  // points B x N x 3 (the normalised frame), flags B x N (+1 object, -1 context).
  OdgnetOutput forward(const torch::Tensor& points, const torch::Tensor& flags,
                       MacCounter* counter);

 private:
  OdgnetOptions options_;
  SetAbstraction abstraction1_{nullptr}, abstraction2_{nullptr}, abstraction_all_{nullptr};
  PointTransformer transformer1_{nullptr}, transformer2_{nullptr};
  torch::nn::Linear expand0_{nullptr}, expand1_{nullptr}, expand2_{nullptr};
  ResidualMlp seed_mlp_{nullptr}, seed_points_{nullptr};
  DictionaryRefine refine1_{nullptr}, refine2_{nullptr};
  std::vector<UpStage> stages_;
};
TORCH_MODULE(Odgnet);

}  // namespace caoa
