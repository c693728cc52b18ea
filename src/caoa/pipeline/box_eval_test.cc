// The box-level check (`caoa eval-boxes`) on the real annotations: every annotated box of the
// 1,505 real S2C-Completion files is finite (flat models included), and on the real scene0000_00 a
// prediction equal to the annotated box passes while one of a flat model's unflattened box fails.
#include <gtest/gtest.h>

#include <cmath>

#include "caoa/eval/annotation_statistics.h"
#include "caoa/io/scan2cad.h"
#include "caoa/io/scannet.h"
#include "caoa/pipeline/box_eval.h"
#include "caoa/testing/testing.h"
#include "caoa/util/file.h"

namespace caoa {
namespace {

bool IsFinite(const PosedBox& box) {
  return box.center.allFinite() && box.extent.allFinite() && std::isfinite(box.yaw);
}

TEST(BoxEval, EveryRealAnnotatedBoxIsFinite) {
  CAOA_REQUIRE_REAL_DATA();
  const std::vector<ScanAnnotation> scans =
      ReadS2cFolder(JoinPaths(RealDataDir(), "s2c_completion/per_scene"));
  ASSERT_EQ(scans.size(), 1505u);
  int models = 0, flat = 0;
  for (const ScanAnnotation& scan : scans) {
    for (size_t m = 0; m < scan.aligned_models.size(); ++m) {
      const AlignedModel& model = scan.aligned_models[m];
      const PosedBox box = AnnotatedBox(scan, model);
      ASSERT_TRUE(IsFinite(box)) << scan.id_scan << " model " << m;
      ++models;
      if (IsFlatModel(model)) {
        ++flat;
        EXPECT_LT(box.extent.minCoeff(), 1e-6) << scan.id_scan << " model " << m;
      } else {
        EXPECT_GT(box.extent.minCoeff(), 1e-4) << scan.id_scan << " model " << m;
      }
    }
  }
  EXPECT_EQ(models, 14218);
  EXPECT_EQ(flat, 74);
}

// The pose that puts a CAD model with box (center_r, half_r) exactly onto the annotated box.
Pose9 PoseOntoAnnotatedBox(const ScanAnnotation& scan, const AlignedModel& model,
                           const CadModel& retrieved) {
  const Eigen::Vector3d half_r = retrieved.bbox_half_extent.cast<double>();
  const Eigen::Vector3d center_r = retrieved.bbox_center.cast<double>();
  Eigen::Matrix4d onto = Eigen::Matrix4d::Identity();
  onto.topLeftCorner<3, 3>() = model.bbox.cwiseQuotient(half_r).asDiagonal();
  onto.topRightCorner<3, 1>() = model.center - onto.topLeftCorner<3, 3>() * center_r;
  return Pose9::FromMatrix(scan.world_from_scan.InverseMatrix() *
                           model.world_from_cad.Matrix() * onto);
}

TEST(BoxEval, RealScene0000ExactBoxesPassAndAFlatModelFails) {
  CAOA_REQUIRE_REAL_DATA();
  const std::string real = RealDataDir();
  const ScanNetScene scene = ReadScanNetScene(JoinPaths(real, "scannet/scene0000_00"));
  ScanAnnotation annotation =
      ReadS2cScene(JoinPaths(real, "s2c_completion/per_scene/s2c_v2_completion_scene0000_00.json"));
  CadPool library(JoinPaths(real, "shapenet"));
  const std::string retrieved_key = "03001627_235c8ef29ef5fc5bafd49046c1129780";
  const CadModel* retrieved = library.Model(retrieved_key);
  ASSERT_NE(retrieved, nullptr);
  // The first model with an instance becomes flat (as the real displays are); the prediction of
  // every model is its annotated box before the flattening.
  SceneAlignment alignment;
  int flattened = -1;
  for (size_t m = 0; m < annotation.aligned_models.size(); ++m) {
    AlignedModel& model = annotation.aligned_models[m];
    const ScanInstance* instance = scene.instances.FindByNostuffIndex(model.scannet_instance_id);
    if (instance == nullptr) continue;
    ObjectAlignment object;
    object.instance_id = instance->object_id;
    object.catid_cad = "03001627";
    object.id_cad = "235c8ef29ef5fc5bafd49046c1129780";
    object.scan_from_cad = PoseOntoAnnotatedBox(annotation, model, *retrieved);
    alignment.objects.push_back(object);
    if (flattened < 0) {
      flattened = static_cast<int>(m);
      model.world_from_cad.scale.z() *= 1e-12;
      ASSERT_TRUE(IsFlatModel(model));
    }
  }
  ASSERT_GE(flattened, 0);
  const BoxEvaluation evaluation = EvaluateBoxes(alignment, annotation, scene.instances, library);
  EXPECT_EQ(evaluation.with_instance, 21);
  EXPECT_EQ(evaluation.aligned, 21);
  EXPECT_EQ(evaluation.passed, 20) << evaluation.ToMarkdown();
  for (const BoxOutcome& outcome : evaluation.outcomes) {
    EXPECT_TRUE(std::isfinite(outcome.center_m) && std::isfinite(outcome.yaw_deg) &&
                std::isfinite(outcome.extent_error))
        << "model " << outcome.model_index;
    if (outcome.model_index == flattened) {
      // Only the extent test fails (the flattening moves the box centre by scale * centre).
      EXPECT_FALSE(outcome.passes);
      EXPECT_LT(outcome.center_m, 0.05);
      EXPECT_LT(outcome.yaw_deg, 1e-6);
      EXPECT_GT(outcome.extent_error, 1e6);
    } else {
      EXPECT_TRUE(outcome.passes) << "model " << outcome.model_index;
      EXPECT_LT(outcome.extent_error, 1e-6);
    }
  }
}

}  // namespace
}  // namespace caoa
