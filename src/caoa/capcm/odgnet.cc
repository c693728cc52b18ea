#include "caoa/capcm/odgnet.h"

#include <cmath>
#include <string>

#include "caoa/nn/point_ops.h"

namespace caoa {
namespace {

torch::nn::Linear MakeLinear(int64_t in, int64_t out, bool bias = true) {
  return torch::nn::Linear(torch::nn::LinearOptions(in, out).bias(bias));
}

// x (B x N x C) with every row repeated `factor` times in place: row i -> rows i * factor + c.
torch::Tensor RepeatRows(const torch::Tensor& x, int64_t factor) {
  if (factor == 1) return x;
  const int64_t b = x.size(0), n = x.size(1), c = x.size(2);
  return x.unsqueeze(2).expand({b, n, factor, c}).reshape({b, n * factor, c});
}

int64_t Rows(const torch::Tensor& x) { return x.numel() / x.size(-1); }

}  // namespace

torch::Tensor ApplyLinear(torch::nn::Linear& layer, const torch::Tensor& x, MacCounter* counter) {
  if (counter != nullptr) {
    counter->Add(Rows(x) * layer->options.in_features() * layer->options.out_features());
  }
  return layer->forward(x);
}

torch::Tensor OrthogonalityLoss(const torch::Tensor& dictionary) {
  const torch::Tensor atoms = dictionary / dictionary.norm(2, 0, /*keepdim=*/true).clamp_min(1e-12);
  const torch::Tensor gram = atoms.transpose(0, 1).matmul(atoms);
  return (gram - torch::eye(gram.size(0), gram.options())).pow(2).mean();
}

ResidualMlpImpl::ResidualMlpImpl(int64_t in, int64_t hidden, int64_t out) {
  fc1_ = register_module("fc1", MakeLinear(in, hidden));
  fc2_ = register_module("fc2", MakeLinear(hidden, out));
  shortcut_ = register_module("shortcut", MakeLinear(in, out));
}

torch::Tensor ResidualMlpImpl::forward(const torch::Tensor& x, MacCounter* counter) {
  return ApplyLinear(fc2_, torch::relu(ApplyLinear(fc1_, x, counter)), counter) +
         ApplyLinear(shortcut_, x, counter);
}

NormMlpImpl::NormMlpImpl(int64_t in, int64_t hidden, int64_t out) {
  fc1_ = register_module("fc1", MakeLinear(in, hidden));
  norm_ = register_module("norm", torch::nn::BatchNorm1d(hidden));
  fc2_ = register_module("fc2", MakeLinear(hidden, out));
}

torch::Tensor NormMlpImpl::forward(const torch::Tensor& x, MacCounter* counter) {
  const torch::Tensor hidden = ApplyLinear(fc1_, x, counter);
  const torch::Tensor normed =
      norm_->forward(hidden.reshape({-1, hidden.size(-1)})).view(hidden.sizes());
  return ApplyLinear(fc2_, torch::relu(normed), counter);
}

SetAbstractionImpl::SetAbstractionImpl(int64_t in_features, int64_t hidden, int64_t out) {
  feature_ = register_module("feature", MakeLinear(in_features, hidden));
  offset_ = register_module("offset", MakeLinear(3, hidden, /*bias=*/false));
  out_ = register_module("out", MakeLinear(hidden, out));
}

torch::Tensor SetAbstractionImpl::forward(const torch::Tensor& points,
                                          const torch::Tensor& features,
                                          const torch::Tensor& centers,
                                          const torch::Tensor& neighbors, MacCounter* counter) {
  // W [p_j - c, f_j] + b = (W_f f_j + W_p p_j + b) - W_p c.
  const torch::Tensor per_point =
      ApplyLinear(feature_, features, counter) + ApplyLinear(offset_, points, counter);
  const torch::Tensor per_center = ApplyLinear(offset_, centers, counter);
  const torch::Tensor grouped =
      torch::relu(GatherRows(per_point, neighbors) - per_center.unsqueeze(2));
  return std::get<0>(ApplyLinear(out_, grouped, counter).max(2));
}

torch::Tensor SetAbstractionImpl::GroupAll(const torch::Tensor& points,
                                           const torch::Tensor& features, MacCounter* counter) {
  const torch::Tensor hidden =
      torch::relu(ApplyLinear(feature_, features, counter) + ApplyLinear(offset_, points, counter));
  return std::get<0>(ApplyLinear(out_, hidden, counter).max(1));
}

PointTransformerImpl::PointTransformerImpl(int64_t in, int64_t dim, int64_t hidden_multiplier) {
  start_ = register_module("start", MakeLinear(in, dim));
  query_ = register_module("query", MakeLinear(dim, dim));
  key_ = register_module("key", MakeLinear(dim, dim));
  value_ = register_module("value", MakeLinear(dim, dim));
  position_ = register_module("position", NormMlp(3, dim, dim));
  attention_ = register_module("attention", NormMlp(dim, dim * hidden_multiplier, dim));
  end_ = register_module("end", MakeLinear(dim, in));
}

torch::Tensor PointTransformerImpl::forward(const torch::Tensor& x, const torch::Tensor& points,
                                            const torch::Tensor& neighbors, MacCounter* counter) {
  const torch::Tensor h = ApplyLinear(start_, x, counter);
  const torch::Tensor q = ApplyLinear(query_, h, counter);
  const torch::Tensor k = ApplyLinear(key_, h, counter);
  const torch::Tensor v = ApplyLinear(value_, h, counter);
  const torch::Tensor position =
      position_->forward(points.unsqueeze(2) - GatherRows(points, neighbors), counter);
  const torch::Tensor weights = torch::softmax(
      attention_->forward(q.unsqueeze(2) - GatherRows(k, neighbors) + position, counter), 2);
  if (counter != nullptr) counter->Add(weights.numel());
  const torch::Tensor aggregated = (weights * (GatherRows(v, neighbors) + position)).sum(2);
  return x + ApplyLinear(end_, aggregated, counter);
}

DictionaryRefineImpl::DictionaryRefineImpl(int64_t dim, int64_t atoms, int64_t hidden) {
  // Unit-variance atoms, as an embedding table is initialised.
  dictionary_ = register_parameter("dictionary", torch::randn({dim, atoms}));
  query_ = register_module("query", MakeLinear(dim, hidden));
  key_ = register_module("key", MakeLinear(dim, hidden));
}

torch::Tensor DictionaryRefineImpl::forward(const torch::Tensor& features, MacCounter* counter) {
  const torch::Tensor atoms = dictionary_.transpose(0, 1);  // atoms x dim
  const torch::Tensor q = ApplyLinear(query_, features, counter);
  const torch::Tensor k = ApplyLinear(key_, atoms, counter);
  const torch::Tensor scores =
      torch::softmax(q.matmul(k.transpose(0, 1)) / std::sqrt(static_cast<double>(k.size(1))), -1);
  if (counter != nullptr) {
    counter->Add(Rows(q) * k.size(0) * (k.size(1) + atoms.size(1)));
  }
  return 0.5 * (scores.matmul(atoms) + features);
}

UpTransformerImpl::UpTransformerImpl(int64_t channels, int64_t dim, int64_t hidden_multiplier,
                                     int64_t factor)
    : factor_(factor) {
  value_mlp_ = register_module("value_mlp", ResidualMlp(2 * channels, channels, channels));
  key_ = register_module("key", MakeLinear(channels, dim));
  query_ = register_module("query", MakeLinear(channels, dim));
  value_ = register_module("value", MakeLinear(channels, dim));
  up_feature_ = register_module("up_feature", MakeLinear(channels, dim));
  position_ = register_module("position", NormMlp(3, dim, dim));
  attention_ = register_module("attention", NormMlp(dim, dim * hidden_multiplier, dim * factor));
  end_ = register_module("end", MakeLinear(dim, channels));
}

torch::Tensor UpTransformerImpl::forward(const torch::Tensor& points, const torch::Tensor& key,
                                         const torch::Tensor& query,
                                         const torch::Tensor& up_features,
                                         const torch::Tensor& neighbors, MacCounter* counter) {
  const int64_t b = points.size(0), n = points.size(1), k = neighbors.size(2);
  const torch::Tensor identity = value_mlp_->forward(torch::cat({key, query}, 2), counter);
  const torch::Tensor keys = ApplyLinear(key_, key, counter);
  const torch::Tensor queries = ApplyLinear(query_, query, counter);
  const torch::Tensor values = ApplyLinear(value_, identity, counter);
  const torch::Tensor up = ApplyLinear(up_feature_, up_features, counter);
  const torch::Tensor position =
      position_->forward(points.unsqueeze(2) - GatherRows(points, neighbors), counter);
  const torch::Tensor up_relative = up.unsqueeze(2) - GatherRows(up, neighbors);
  const int64_t dim = keys.size(2);
  // B x N x k x factor x dim: one attention per child, softmax over the neighbours.
  const torch::Tensor weights = torch::softmax(
      attention_
          ->forward(queries.unsqueeze(2) - GatherRows(keys, neighbors) + position + up_relative,
                    counter)
          .view({b, n, k, factor_, dim}),
      2);
  if (counter != nullptr) counter->Add(weights.numel());
  const torch::Tensor grouped = GatherRows(values, neighbors) + position + up_relative;
  const torch::Tensor aggregated =
      (weights * grouped.unsqueeze(3)).sum(2).reshape({b, n * factor_, dim});
  return ApplyLinear(end_, aggregated, counter) + RepeatRows(identity, factor_);
}

UpStageImpl::UpStageImpl(const OdgnetOptions& options, int64_t factor)
    : factor_(factor), neighbors_(options.up_neighbors) {
  const int64_t dim = options.seed_feature_dim, q = options.up_query_dim;
  const int64_t a = options.attention_dim, m = options.attention_hidden_multiplier;
  point1_ = register_module("point1", MakeLinear(3, std::max<int64_t>(1, q / 2)));
  point2_ = register_module("point2", MakeLinear(std::max<int64_t>(1, q / 2), q));
  query1_ = register_module("query1", MakeLinear(2 * q + dim, 2 * q));
  query2_ = register_module("query2", MakeLinear(2 * q, dim));
  first_ = register_module("first", UpTransformer(dim, a, m, 1));
  second_ = register_module("second", UpTransformer(dim, a, m, factor));
  child_feature_ = register_module("child_feature", ResidualMlp(2 * dim, dim, dim));
  delta1_ = register_module("delta1", MakeLinear(dim, a));
  delta2_ = register_module("delta2", MakeLinear(a, 3));
}

std::pair<torch::Tensor, torch::Tensor> UpStageImpl::forward(const torch::Tensor& points,
                                                             const torch::Tensor& seeds,
                                                             const torch::Tensor& seed_features,
                                                             const torch::Tensor& previous_keys,
                                                             MacCounter* counter) {
  const int64_t n = points.size(1);
  // The seeds' features at the points: inverse squared distance weights of the 3 nearest seeds
  // (constants of the step: the indices carry no gradient and neither do their weights).
  const int64_t interpolate = std::min<int64_t>(3, seeds.size(1));
  const torch::Tensor nearest = KNearestIndices(points, seeds, interpolate);
  torch::Tensor weights;
  {
    torch::NoGradGuard no_grad;
    const torch::Tensor squared = (GatherRows(seeds, nearest) - points.unsqueeze(2)).pow(2).sum(3);
    weights = 1.0 / (squared + 1e-8);
    weights = (weights / weights.sum(2, /*keepdim=*/true)).unsqueeze(3);
  }
  const torch::Tensor up_features = (GatherRows(seed_features, nearest) * weights).sum(2);
  torch::Tensor feature =
      ApplyLinear(point2_, torch::relu(ApplyLinear(point1_, points, counter)), counter);
  const torch::Tensor pooled = std::get<0>(feature.max(1, /*keepdim=*/true)).expand_as(feature);
  const torch::Tensor query = ApplyLinear(
      query2_,
      torch::relu(ApplyLinear(query1_, torch::cat({feature, pooled, up_features}, 2), counter)),
      counter);
  const torch::Tensor neighbors = KNearestIndices(points, points, std::min(neighbors_, n));
  const torch::Tensor h = first_->forward(points, previous_keys.defined() ? previous_keys : query,
                                          query, up_features, neighbors, counter);
  const torch::Tensor children = second_->forward(
      points, previous_keys.defined() ? previous_keys : h, h, up_features, neighbors, counter);
  const torch::Tensor keys =
      child_feature_->forward(torch::cat({children, RepeatRows(h, factor_)}, 2), counter);
  const torch::Tensor delta = torch::tanh(
      ApplyLinear(delta2_, torch::relu(ApplyLinear(delta1_, torch::relu(keys), counter)), counter));
  return {RepeatRows(points, factor_) + delta, keys};
}

OdgnetImpl::OdgnetImpl(const OdgnetOptions& options) : options_(options) {
  options_.Check();
  const OdgnetOptions& o = options_;
  const int64_t seed = o.seed_feature_dim, dec = o.decoder_dim, global = o.global_feature_dim;
  const int64_t a = o.attention_dim, m = o.attention_hidden_multiplier;
  // Inputs (x, y, z, flag): the set abstraction sees [p_j - c, x_j, y_j, z_j, flag_j].
  abstraction1_ =
      register_module("abstraction1", SetAbstraction(4, std::max<int64_t>(1, seed / 4), seed));
  transformer1_ = register_module("transformer1", PointTransformer(seed, a, m));
  abstraction2_ = register_module("abstraction2", SetAbstraction(seed, seed, dec));
  transformer2_ = register_module("transformer2", PointTransformer(dec, a, m));
  abstraction_all_ =
      register_module("abstraction_all", SetAbstraction(dec, (dec + global) / 2, global));
  expand0_ = register_module("expand0", MakeLinear(global, dec * (o.num_seeds / 16)));
  seed_mlp_ = register_module("seed_mlp", ResidualMlp(global + dec, dec, dec));
  expand1_ = register_module("expand1", MakeLinear(dec, 2 * dec));
  refine1_ = register_module("refine1", DictionaryRefine(dec, o.num_dictionaries, a));
  expand2_ = register_module("expand2", MakeLinear(dec, 2 * seed));
  refine2_ = register_module("refine2", DictionaryRefine(seed, o.num_dictionaries / 2, a));
  seed_points_ =
      register_module("seed_points", ResidualMlp(seed, std::max<int64_t>(1, seed / 4), 3));
  for (size_t i = 0; i < o.up_factors.size(); ++i) {
    stages_.push_back(register_module("stage" + std::to_string(i), UpStage(o, o.up_factors[i])));
  }
}

OdgnetOutput OdgnetImpl::forward(const torch::Tensor& points, const torch::Tensor& flags,
                                 MacCounter* counter) {
  const OdgnetOptions& o = options_;
  const int64_t b = points.size(0), k = o.encoder_neighbors;
  const torch::Tensor inputs = torch::cat({points, flags.unsqueeze(-1)}, 2);
  // Encoder. The first centres lie on the object (they join the output); their neighbourhoods
  // take object and context points alike.
  const torch::Tensor centers1 =
      GatherRows(points, FarthestPointSampleIndices(points, o.num_seeds / 2, flags > 0));
  torch::Tensor features1 = abstraction1_->forward(points, inputs, centers1,
                                                   KNearestIndices(centers1, points, k), counter);
  features1 =
      transformer1_->forward(features1, centers1, KNearestIndices(centers1, centers1, k), counter);
  const torch::Tensor centers2 =
      GatherRows(centers1, FarthestPointSampleIndices(centers1, o.num_seeds / 8));
  torch::Tensor features2 = abstraction2_->forward(centers1, features1, centers2,
                                                   KNearestIndices(centers2, centers1, k), counter);
  features2 =
      transformer2_->forward(features2, centers2, KNearestIndices(centers2, centers2, k), counter);
  const torch::Tensor code = abstraction_all_->GroupAll(centers2, features2, counter);

  // Seed generator with dictionary refinement.
  const int64_t dec = o.decoder_dim;
  torch::Tensor u = ApplyLinear(expand0_, code, counter).view({b, o.num_seeds / 16, dec});
  u = seed_mlp_->forward(torch::cat({u, code.unsqueeze(1).expand({b, u.size(1), code.size(1)})}, 2),
                         counter);
  u = ApplyLinear(expand1_, u, counter).reshape({b, -1, dec});
  u = refine1_->forward(u, counter);
  u = torch::cat({features2, u}, 1);
  u = ApplyLinear(expand2_, u, counter).reshape({b, -1, o.seed_feature_dim});
  u = refine2_->forward(u, counter);
  const torch::Tensor generated = seed_points_->forward(u, counter);

  OdgnetOutput output;
  output.coarse = torch::cat({centers1, generated}, 1);
  const torch::Tensor seed_features = torch::cat({features1, u}, 1);
  output.dictionaries = {refine1_->dictionary(), refine2_->dictionary()};
  torch::Tensor current = output.coarse, keys;
  for (UpStage& stage : stages_) {
    std::tie(current, keys) = stage->forward(current, output.coarse, seed_features, keys, counter);
    output.stages.push_back(current);
  }
  return output;
}

}  // namespace caoa
