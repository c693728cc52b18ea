#include "caoa/pipeline/box_eval.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "caoa/io/categories.h"
#include "caoa/pipeline/pose_refinement.h"
#include "caoa/util/string.h"

namespace caoa {

namespace {

// The rotation and scale come from Pose9::FromMatrix, which decomposes a matrix with one nearly
// flat axis (real flat models): dividing the columns by a scale of ~1e-12 would give a heading of
// NaN.
PosedBox BoxOf(const Eigen::Matrix4d& scan_from_cad, const Eigen::Vector3d& cad_center,
               const Eigen::Vector3d& half_extent) {
  const Pose9 pose = Pose9::FromMatrix(scan_from_cad);
  PosedBox box;
  box.center = (scan_from_cad * cad_center.homogeneous()).head<3>();
  box.extent = 2.0 * pose.scale.cwiseAbs().cwiseProduct(half_extent);
  box.yaw = HeadingOf(pose.RotationMatrix());
  return box;
}

double YawErrorDegrees(double a, double b, Symmetry symmetry) {
  if (symmetry == Symmetry::kRotateInf) return 0.0;  // Every heading is the same model.
  const int order = SymmetryOrder(symmetry);          // 1, 2 or 4.
  const double period = 2.0 * M_PI / order;
  double d = std::fmod(std::abs(a - b), period);
  d = std::min(d, period - d);
  return d * 180.0 / M_PI;
}

double ExtentError(const Eigen::Vector3d& predicted, const Eigen::Vector3d& truth) {
  const auto ratio = [](double p, double t) { return t > 0 ? std::abs(p / t - 1.0) : 1e9; };
  const double p_small = std::min(predicted.x(), predicted.z());
  const double p_large = std::max(predicted.x(), predicted.z());
  const double t_small = std::min(truth.x(), truth.z());
  const double t_large = std::max(truth.x(), truth.z());
  return std::max({ratio(predicted.y(), truth.y()), ratio(p_small, t_small),
                   ratio(p_large, t_large)});
}

}  // namespace

PosedBox AnnotatedBox(const ScanAnnotation& annotation, const AlignedModel& model) {
  const Eigen::Matrix4d scan_from_cad =
      annotation.world_from_scan.InverseMatrix() * model.world_from_cad.Matrix();
  return BoxOf(scan_from_cad, model.center, model.bbox);
}

BoxEvaluation EvaluateBoxes(const SceneAlignment& alignment, const ScanAnnotation& annotation,
                            const ScanInstances& instances, CadPool& library,
                            const BoxCriteria& criteria) {
  BoxEvaluation evaluation;
  for (size_t m = 0; m < annotation.aligned_models.size(); ++m) {
    const AlignedModel& model = annotation.aligned_models[m];
    const ScanInstance* instance = instances.FindByNostuffIndex(model.scannet_instance_id);
    if (instance == nullptr) continue;
    BoxOutcome outcome;
    outcome.model_index = static_cast<int>(m);
    outcome.catid_cad = model.catid_cad;
    outcome.instance_object_id = instance->object_id;
    ++evaluation.with_instance;
    const auto found =
        std::find_if(alignment.objects.begin(), alignment.objects.end(),
                     [&](const ObjectAlignment& o) { return o.instance_id == instance->object_id; });
    if (found != alignment.objects.end()) {
      const PosedBox truth = AnnotatedBox(annotation, model);
      const CadModel* retrieved = library.Model(found->catid_cad + "_" + found->id_cad);
      if (retrieved != nullptr) {
        const PosedBox predicted =
            BoxOf(found->scan_from_cad.Matrix(), retrieved->bbox_center.cast<double>(),
                  retrieved->bbox_half_extent.cast<double>());
        outcome.aligned = true;
        ++evaluation.aligned;
        outcome.center_m = (predicted.center - truth.center).norm();
        outcome.yaw_deg = YawErrorDegrees(predicted.yaw, truth.yaw, model.sym);
        outcome.extent_error = ExtentError(predicted.extent, truth.extent);
        outcome.predicted_extent = predicted.extent;
        outcome.true_extent = truth.extent;
        outcome.passes = outcome.center_m <= criteria.max_center_m &&
                         outcome.yaw_deg <= criteria.max_yaw_deg &&
                         outcome.extent_error <= criteria.max_extent_ratio;
        evaluation.passed += outcome.passes;
      }
    }
    evaluation.outcomes.push_back(outcome);
  }
  return evaluation;
}

std::string BoxEvaluation::ToMarkdown() const {
  std::string out =
      "| model | class | instance | aligned | centre (m) | heading (deg) | extents (m) | "
      "annotated extents (m) | extent error | pass |\n"
      "|---:|---|---:|---|---:|---:|---|---|---:|---|\n";
  char line[256];
  for (const BoxOutcome& o : outcomes) {
    if (o.aligned) {
      std::snprintf(line, sizeof(line),
                    "| %d | %s | %d | yes | %.3f | %.1f | %.2f %.2f %.2f | %.2f %.2f %.2f | %.0f%% | "
                    "%s |\n",
                    o.model_index, BenchmarkClassName(BenchmarkClassOfSynset(o.catid_cad)),
                    o.instance_object_id, o.center_m, o.yaw_deg, o.predicted_extent.x(),
                    o.predicted_extent.y(), o.predicted_extent.z(), o.true_extent.x(),
                    o.true_extent.y(), o.true_extent.z(), 100.0 * o.extent_error,
                    o.passes ? "yes" : "no");
    } else {
      std::snprintf(line, sizeof(line), "| %d | %s | %d | no | - | - | - | - | - | no |\n",
                    o.model_index,
                    BenchmarkClassName(BenchmarkClassOfSynset(o.catid_cad)), o.instance_object_id);
    }
    out += line;
  }
  std::snprintf(line, sizeof(line),
                "\n%d annotated objects with an instance, %d aligned, %d pass all three tests.\n",
                with_instance, aligned, passed);
  return out + line;
}

}  // namespace caoa
