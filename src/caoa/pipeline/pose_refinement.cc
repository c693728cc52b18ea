#include "caoa/pipeline/pose_refinement.h"

#include <algorithm>
#include <cmath>
#include <optional>

#include "caoa/geometry/knn.h"
#include "caoa/util/check.h"

namespace caoa {

void PoseRefinementOptions::Check() const {
  CAOA_CHECK(yaw_candidates >= 0 && yaw_candidates <= 360) << "yaw candidates " << yaw_candidates;
  CAOA_CHECK(candidate_iterations >= 0 && final_iterations >= 0) << "ICP iterations";
  CAOA_CHECK(max_points >= 16) << "max points " << max_points;
  CAOA_CHECK(search_points == 0 || search_points >= 16) << "search points " << search_points;
  CAOA_CHECK(search_finalists >= 1) << "search finalists " << search_finalists;
  CAOA_CHECK(trim_distance_m > 0.0f) << "trim distance " << trim_distance_m;
  CAOA_CHECK(completion_weight >= 0.0f) << "completion weight " << completion_weight;
  CAOA_CHECK(front_prior_tolerance >= 0.0f) << "front prior tolerance " << front_prior_tolerance;
}

Eigen::Matrix3d UprightRotation(double yaw) {
  // Columns: images of the CAD axes. CAD +Y -> scan +Z, CAD +Z -> scan +X, CAD +X -> scan +Y
  // (a cyclic permutation, so a proper rotation), then the heading about +Z.
  Eigen::Matrix3d base;
  base << 0, 0, 1,  //
      1, 0, 0,      //
      0, 1, 0;
  return Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix() * base;
}

double HeadingOf(const Eigen::Matrix3d& rotation) {
  const Eigen::Vector3d front = rotation.col(2);
  return std::atan2(front.y(), front.x());
}

namespace {

Points Subsample(const Points& points, int max_points) {
  if (static_cast<int>(points.size()) <= max_points) return points;
  Points out;
  out.reserve(max_points);
  const double step = static_cast<double>(points.size()) / max_points;
  for (int i = 0; i < max_points; ++i) out.push_back(points[static_cast<size_t>(i * step)]);
  return out;
}

struct Hypothesis {
  double yaw = 0.0;
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
  double score = 0.0;
};

class UprightFitter {
 public:
  UprightFitter(const Points& observed, const Points& completed, const Points& cad,
                const Eigen::Vector3d& scale, int max_points, const PoseRefinementOptions& options)
      : observed_(Subsample(observed, max_points)),
        completion_tree_(Subsample(completed, max_points)),
        scaled_cad_tree_(ScaledPoints(Subsample(cad, max_points), scale)),
        options_(options) {}

  // `iterations` ICP steps, then the score of the result.
  double Fit(Hypothesis* h, int iterations) const {
    for (int i = 0; i < iterations; ++i) Evaluate(h, true);
    return Evaluate(h, false);
  }

  // Trimmed score of a hypothesis; optionally one ICP step that updates it.
  //
  // The observed -> model distances are found in the model's own (scaled CAD) frame: the observed
  // points are moved by the inverse of the hypothesis, a rigid motion that keeps distances, so one
  // k-d tree of the model serves every hypothesis and iteration (building a tree of the posed
  // model for each evaluation was a third of this function's time), and the searches stop at the
  // trim distance, beyond which every distance counts the same.
  double Evaluate(Hypothesis* h, bool step) const {
    const Eigen::Matrix3f rotation = UprightRotation(h->yaw).cast<float>();
    const Vector3f t = h->translation.cast<float>();
    const Points& cad = scaled_cad_tree_.points();
    const float trim = options_.trim_distance_m;
    from_.clear();
    to_.clear();
    weight_.clear();
    local_.resize(observed_.size());
    for (size_t i = 0; i < observed_.size(); ++i) {
      local_[i] = rotation.transpose() * (observed_[i] - t);
    }
    scaled_cad_tree_.NearestAllWithin(local_, trim, &nearest_, &d2_);
    double observed_term = 0.0;
    for (size_t i = 0; i < observed_.size(); ++i) {
      const float d = std::sqrt(d2_[i]);
      observed_term += std::min(d, trim);
      if (d < trim) {
        from_.push_back(rotation * cad[nearest_[i]] + t);
        to_.push_back(observed_[i]);
        weight_.push_back(1.0f);
      }
    }
    observed_term /= std::max<size_t>(1, observed_.size());
    double completion_term = 0.0;
    if (completion_tree_.size() > 0 && options_.completion_weight > 0.0f) {
      posed_.resize(cad.size());
      for (size_t j = 0; j < cad.size(); ++j) posed_[j] = rotation * cad[j] + t;
      completion_tree_.NearestAllWithin(posed_, trim, &nearest_, &d2_);
      const float w = options_.completion_weight * static_cast<float>(observed_.size()) /
                      static_cast<float>(posed_.size());
      for (size_t j = 0; j < posed_.size(); ++j) {
        const float d = std::sqrt(d2_[j]);
        completion_term += std::min(d, trim);
        if (d < trim) {
          from_.push_back(posed_[j]);
          to_.push_back(completion_tree_.points()[nearest_[j]]);
          weight_.push_back(w);
        }
      }
      completion_term /= std::max<size_t>(1, posed_.size());
    }
    const double score = observed_term + options_.completion_weight * completion_term;
    if (step && from_.size() >= 3) Step(from_, to_, weight_, h);
    return score;
  }

 private:
  // Weighted 2D Procrustes about +Z plus a translation: the heading change and shift that move
  // `from` onto `to` best.
  static void Step(const std::vector<Vector3f>& from, const std::vector<Vector3f>& to,
                   const std::vector<float>& weight, Hypothesis* h) {
    double total = 0.0;
    Eigen::Vector3d from_mean = Eigen::Vector3d::Zero(), to_mean = Eigen::Vector3d::Zero();
    for (size_t i = 0; i < from.size(); ++i) {
      total += weight[i];
      from_mean += weight[i] * from[i].cast<double>();
      to_mean += weight[i] * to[i].cast<double>();
    }
    from_mean /= total;
    to_mean /= total;
    double cross = 0.0, dot = 0.0;
    for (size_t i = 0; i < from.size(); ++i) {
      const Eigen::Vector3d a = from[i].cast<double>() - from_mean;
      const Eigen::Vector3d b = to[i].cast<double>() - to_mean;
      cross += weight[i] * (a.x() * b.y() - a.y() * b.x());
      dot += weight[i] * (a.x() * b.x() + a.y() * b.y());
    }
    const double delta = std::atan2(cross, dot);
    const Eigen::Matrix3d turn =
        Eigen::AngleAxisd(delta, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    h->yaw += delta;
    h->translation = turn * (h->translation - from_mean) + to_mean;
  }

  static Points ScaledPoints(const Points& points, const Eigen::Vector3d& scale) {
    Points out;
    out.reserve(points.size());
    for (const Vector3f& p : points)
      out.push_back((scale.cast<float>().array() * p.array()).matrix());
    return out;
  }

  Points observed_;
  KdTree completion_tree_;
  KdTree scaled_cad_tree_;  // The model's points scaled, in the CAD frame.
  const PoseRefinementOptions& options_;
  // Scratch buffers reused by every evaluation (one fitter serves one thread).
  mutable Points local_, posed_;
  mutable std::vector<Vector3f> from_, to_;
  mutable std::vector<float> weight_;
  mutable std::vector<int> nearest_;
  mutable std::vector<float> d2_;
};

}  // namespace

RefinedPose RefinePoseUpright(const Points& observed, const Points& completed, const Points& cad,
                              const Pose9& initial, const PoseRefinementOptions& options,
                              const Eigen::Vector3d* facing_point) {
  options.Check();
  CAOA_CHECK(!observed.empty() && !cad.empty()) << "pose refinement needs object and CAD points";
  CAOA_CHECK((initial.scale.array() > 0.0).all()) << "pose refinement needs a positive scale";
  const UprightFitter fitter(observed, completed, cad, initial.scale, options.max_points, options);
  const int search_points = options.search_points > 0 ? options.search_points : options.max_points;
  std::optional<UprightFitter> coarse;
  if (search_points != options.max_points) {
    coarse.emplace(observed, completed, cad, initial.scale, search_points, options);
  }
  const UprightFitter& searcher = coarse ? *coarse : fitter;

  // The network's heading first, then evenly spaced ones from it. The translation of each
  // hypothesis keeps the network's model centre in place while the model turns.
  const double network_yaw = HeadingOf(initial.RotationMatrix());
  const Eigen::Vector3d center = initial.translation;  // CAD origin = its box centre.
  std::vector<Hypothesis> hypotheses;
  for (int k = 0; k <= options.yaw_candidates; ++k) {
    if (k > 0 && options.yaw_candidates == 0) break;
    Hypothesis h;
    h.yaw = network_yaw + (k == 0 ? 0.0 : 2.0 * M_PI * k / (options.yaw_candidates + 1));
    h.translation = center;
    hypotheses.push_back(h);
  }
  for (Hypothesis& h : hypotheses) h.score = searcher.Fit(&h, options.candidate_iterations);
  RefinedPose result;
  // Scored by the full-resolution fitter, like the returned pose, so the two compare.
  Hypothesis network = hypotheses[0];
  result.network_score = coarse ? fitter.Fit(&network, 0) : network.score;
  const auto by_score = [](const Hypothesis& a, const Hypothesis& b) { return a.score < b.score; };
  if (coarse) {
    // The coarse search's best few are fitted and scored again at full resolution.
    const size_t finalists = std::min<size_t>(hypotheses.size(), options.search_finalists);
    std::partial_sort(hypotheses.begin(), hypotheses.begin() + finalists, hypotheses.end(),
                      by_score);
    hypotheses.resize(finalists);
    for (Hypothesis& h : hypotheses) h.score = fitter.Fit(&h, options.candidate_iterations);
  }
  Hypothesis best = *std::min_element(hypotheses.begin(), hypotheses.end(), by_score);
  best.score = fitter.Fit(&best, options.final_iterations);
  if (facing_point != nullptr && options.front_prior_tolerance > 0) {
    const Eigen::Vector3d front = UprightRotation(best.yaw) * Eigen::Vector3d(0, 0, -1);
    const Eigen::Vector3d toward = *facing_point - best.translation;
    if (front.head<2>().dot(toward.head<2>()) < 0) {
      Hypothesis turned = best;
      turned.yaw += M_PI;
      turned.score = fitter.Fit(&turned, options.final_iterations);
      if (turned.score <= best.score * (1.0 + options.front_prior_tolerance)) best = turned;
    }
  }
  result.score = best.score;
  result.pose.translation = best.translation;
  result.pose.rotation = Eigen::Quaterniond(UprightRotation(best.yaw)).normalized();
  result.pose.scale = initial.scale;
  return result;
}

}  // namespace caoa
