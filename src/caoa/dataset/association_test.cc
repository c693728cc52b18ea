#include "caoa/dataset/association.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cmath>
#include <cstdlib>

#include "caoa/geometry/primitives.h"
#include "caoa/geometry/sampling.h"
#include "caoa/io/cad_library.h"
#include "caoa/io/scan2cad.h"
#include "caoa/sim/world.h"
#include "caoa/testing/testing.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"
#include "caoa/util/progress.h"

namespace caoa {
namespace {

// A hand-made scan: a floor (stuff) and instances sampled from posed unit-box CAD models.
class BoxScene {
 public:
  BoxScene() : rng_(5) {
    // The Scan2CAD convention: world_from_scan turns the Z-up scan frame Y up.
    world_from_scan_ = Pose9(Eigen::Vector3d(0.3, -1.2, 2.0),
                             Eigen::Quaterniond(Eigen::AngleAxisd(-M_PI / 2, Vector3d::UnitX())),
                             Eigen::Vector3d::Ones());
    scene_.scene_id = "scene_box";
    Points floor;
    for (float x = -1; x <= 5; x += 0.05f) {
      for (float y = -1; y <= 4; y += 0.05f) floor.emplace_back(x, y, 0.0f);
    }
    AddInstance("floor", floor);
  }

  // A box model posed in the scan frame at `centre` (Z up) with `size` (x, y = up, z in the CAD
  // frame) and yaw; returns the annotation's model. With `observed`, the scan gets an instance of
  // its surface (without the bottom face, as a scanner would see it).
  AlignedModel AddObject(const Vector3d& centre, const Vector3d& size, double yaw_rad,
                         bool observed, const std::string& label = "chair") {
    // CAD +Y is up, scan +Z is up: rotate CAD into the scan frame, then yaw about Z.
    const Eigen::Matrix3d cad_to_scan_axes =
        Eigen::AngleAxisd(M_PI / 2, Vector3d::UnitX()).toRotationMatrix();
    Eigen::Matrix4d scan_from_cad = Eigen::Matrix4d::Identity();
    scan_from_cad.topLeftCorner<3, 3>() =
        Eigen::AngleAxisd(yaw_rad, Vector3d::UnitZ()).toRotationMatrix() * cad_to_scan_axes *
        size.asDiagonal();
    scan_from_cad.topRightCorner<3, 1>() = centre;
    AlignedModel model;
    model.catid_cad = "03001627";
    model.id_cad = "box" + std::to_string(annotation_.aligned_models.size());
    model.world_from_cad = Pose9::FromMatrix(world_from_scan_.Matrix() * scan_from_cad);
    model.bbox = Vector3d::Constant(0.5);
    model.center = Vector3d::Zero();
    if (observed) {
      TriangleMesh posed = UnitBox();
      TransformMesh(scan_from_cad, &posed);
      Points points;
      for (const Vector3f& p : SampleSurfaceUniform(posed, 1500, &rng_)) {
        if (p.z() > 0.02f) points.push_back(p);  // The floor hides the bottom.
      }
      AddInstance(label, points);
    }
    annotation_.aligned_models.push_back(model);
    return model;
  }

  void AddInstance(const std::string& label, const Points& points) {
    ScanInstances& instances = scene_.instances;
    ScanInstance instance;
    instance.seg_group_index = static_cast<int>(instances.instances.size());
    instance.label = label;
    instance.nostuff_index = DefaultStuffLabels().count(label) ? -1 : next_nostuff_++;
    for (const Vector3f& p : points) {
      instance.vertices.push_back(static_cast<int>(scene_.mesh.vertices.size()));
      scene_.mesh.vertices.push_back(p);
      instances.vertex_instance.push_back(static_cast<int>(instances.instances.size()));
    }
    instances.instances.push_back(instance);
  }

  static TriangleMesh UnitBox() {
    return MakeBox(Vector3f::Constant(-0.5f), Vector3f::Constant(0.5f));
  }

  std::vector<TriangleMesh> Meshes() const {
    return std::vector<TriangleMesh>(annotation_.aligned_models.size(), UnitBox());
  }
  const ScanNetScene& scene() const { return scene_; }
  ScanAnnotation annotation() const {
    ScanAnnotation annotation = annotation_;
    annotation.id_scan = scene_.scene_id;
    annotation.world_from_scan = world_from_scan_;
    return annotation;
  }

 private:
  Rng rng_;
  Pose9 world_from_scan_;
  ScanNetScene scene_;
  ScanAnnotation annotation_;
  int next_nostuff_ = 0;
};

TEST(Association, MatchesPosedBoxesToTheirInstances) {
  BoxScene scene;
  scene.AddObject({1.0, 1.0, 0.4}, {0.6, 0.8, 0.5}, 0.5, true);            // instance 0
  scene.AddObject({2.2, 1.0, 0.5}, {1.2, 1.0, 0.7}, -0.3, true, "table");  // instance 1
  scene.AddObject({4.0, 3.0, 0.3}, {0.4, 0.6, 0.4}, 0.0, false);           // unobserved: -1
  scene.AddInstance("pillow", {Vector3f(3.9, 3.0, 0.1f), Vector3f(3.0, 0.0, 0.3f),
                               Vector3f(3.1, 0.0, 0.3f)});  // instance 2, far off
  for (bool box_only : {false, true}) {
    AssociationOptions options;
    options.box_only = box_only;
    const SceneAssociation result =
        AssociateScene(scene.scene(), scene.annotation(), scene.Meshes(), options);
    ASSERT_EQ(result.models.size(), 3u);
    EXPECT_EQ(result.models[0].scannet_instance_id, 0) << box_only;
    EXPECT_EQ(result.models[1].scannet_instance_id, 1) << box_only;
    EXPECT_EQ(result.models[2].scannet_instance_id, -1) << box_only;
    EXPECT_EQ(result.models[0].status, AssociationStatus::kAccepted) << box_only;
    EXPECT_EQ(result.models[1].status, AssociationStatus::kAccepted) << box_only;
    EXPECT_EQ(result.models[2].status, AssociationStatus::kUnmatched) << box_only;
    EXPECT_EQ(result.models[0].used_mesh, !box_only);
    EXPECT_GT(result.models[0].candidates.front().instance_share, 0.9) << box_only;
    EXPECT_GT(result.models[0].score, options.accept_score) << box_only;
    // The floor (stuff) is never a candidate.
    for (const ModelAssociation& model : result.models) {
      for (const CandidateScore& candidate : model.candidates) {
        EXPECT_GE(scene.scene().instances.instances[candidate.instance].nostuff_index, 0);
      }
    }
  }
  // Without meshes every model is scored against its box.
  const SceneAssociation boxes = AssociateScene(scene.scene(), scene.annotation(), {}, {});
  EXPECT_FALSE(boxes.models[0].used_mesh);
  EXPECT_EQ(boxes.models[1].scannet_instance_id, 1);
}

TEST(Association, OneInstancePerModelResolvedByScore) {
  BoxScene scene;
  scene.AddObject({1.0, 1.0, 0.4}, {0.6, 0.8, 0.5}, 0.2, true);
  // A second, worse annotation of the same object (shifted 15 cm), without its own instance.
  scene.AddObject({1.15, 1.0, 0.4}, {0.6, 0.8, 0.5}, 0.2, false);
  for (bool box_only : {false, true}) {
    AssociationOptions options;
    options.box_only = box_only;
    const SceneAssociation result =
        AssociateScene(scene.scene(), scene.annotation(), scene.Meshes(), options);
    EXPECT_EQ(result.models[0].scannet_instance_id, 0) << box_only;
    EXPECT_EQ(result.models[1].scannet_instance_id, -1) << box_only;
    EXPECT_GT(result.models[1].candidates.front().score, options.reject_score) << box_only;
    EXPECT_EQ(result.Count(AssociationStatus::kUnmatched), 1);
  }
}

TEST(Association, MetricsCountMinusOneCorrectly) {
  AssociationMetrics metrics;
  metrics.Add(3, 3);        // TP
  metrics.Add(-1, -1);      // TN
  metrics.Add(4, -1);       // Unverified: the annotation names no instance.
  metrics.Add(-1, 5);       // FN
  metrics.Add(6, 7, true);  // FP and FN
  EXPECT_EQ(metrics.models, 5);
  EXPECT_EQ(metrics.true_positive, 1);
  EXPECT_EQ(metrics.true_negative, 1);
  EXPECT_EQ(metrics.unverified, 1);
  EXPECT_EQ(metrics.false_positive, 1);
  EXPECT_EQ(metrics.false_negative, 2);
  EXPECT_EQ(metrics.ambiguous, 1);
  EXPECT_DOUBLE_EQ(metrics.Precision(), 1.0 / 2);
  EXPECT_DOUBLE_EQ(metrics.Recall(), 1.0 / 3);
  EXPECT_DOUBLE_EQ(metrics.F1(), 2.0 * (0.5 / 3) / (0.5 + 1.0 / 3));
  EXPECT_DOUBLE_EQ(metrics.Agreement(), 2.0 / 5);
  AssociationOptions bad;
  bad.box_weight = 0.5;
  EXPECT_THROW(bad.Check(), InputError);
}

// The simulated world knows the true instance of every model (and which have none).
TEST(Association, SimulatedWorldAgreesWithTheKnownTruth) {
  Progress::SetEnabled(false);
  ScopedTempDir dir;
  WorldOptions world = NamedWorld("tiny", dir.path());
  // Three busy rooms by default; CAOA_ASSOCIATION_SCENES=<n> measures on more.
  const char* scenes = std::getenv("CAOA_ASSOCIATION_SCENES");
  world.num_scenes = scenes != nullptr ? std::max(1, std::atoi(scenes)) : 3;
  world.scan.num_frames = 24;
  world.room.fixed_object_count = 12;
  GenerateWorld(world);
  std::map<std::string, CadLibraryEntry> library;
  for (const CadLibraryEntry& entry : ListCadLibrary(dir.File("shapenet"))) {
    library[entry.Key()] = entry;
  }
  AssociationMetrics mesh_metrics, box_metrics;
  for (const std::string& file : ListFiles(dir.File("s2c_completion/per_scene"), ".json")) {
    const ScanAnnotation truth = ReadS2cScene(file);
    const ScanNetScene scene = ReadScanNetScene(dir.File("scans/" + truth.id_scan));
    std::vector<TriangleMesh> meshes;
    for (const AlignedModel& model : truth.aligned_models) {
      meshes.push_back(LoadCadModel(library.at(model.Key())).mesh);
    }
    for (bool box_only : {false, true}) {
      AssociationOptions options;
      options.box_only = box_only;
      const SceneAssociation result = AssociateScene(scene, truth, meshes, options);
      AssociationMetrics& metrics = box_only ? box_metrics : mesh_metrics;
      for (size_t m = 0; m < truth.aligned_models.size(); ++m) {
        const ModelAssociation& ours = result.models[m];
        const int true_id = truth.aligned_models[m].scannet_instance_id;
        if (ours.scannet_instance_id != true_id && !ours.candidates.empty()) {  // Diagnosis.
          const CandidateScore& best = ours.candidates.front();
          std::printf(
              "[ assoc    ]   %s %s model %zu: ours %d (%s, %s), truth %d; best candidate "
              "shares %.2f / %.2f, box IoU %.2f, centre %.2f, score %.2f\n",
              box_only ? "box" : "mesh", truth.id_scan.c_str(), m, ours.scannet_instance_id,
              ours.instance >= 0 ? scene.instances.instances[ours.instance].label.c_str() : "-",
              AssociationStatusName(ours.status), true_id, best.instance_share, best.cad_share,
              best.box_iou, best.centre_score, best.score);
        }
        metrics.Add(result.models[m].scannet_instance_id,
                    truth.aligned_models[m].scannet_instance_id,
                    result.models[m].status == AssociationStatus::kAmbiguous);
      }
    }
  }
  std::printf("[ assoc    ] simulated, mesh mode: %s\n", mesh_metrics.ToString().c_str());
  std::printf("[ assoc    ] simulated, box mode:  %s\n", box_metrics.ToString().c_str());
  ASSERT_GT(mesh_metrics.models, 10);
  // The world leaves 22% of the annotations unmatched (id -1) although their instance exists.
  EXPECT_GT(mesh_metrics.unverified, 0);
  EXPECT_GE(mesh_metrics.Precision(), 0.9);
  EXPECT_GE(mesh_metrics.Recall(), 0.9);
  EXPECT_GE(box_metrics.F1(), 0.8);
}

// The real S2C-Completion experts' ids of scene0000_00, without CAD meshes (box mode).
TEST(Association, RealScene0000BoxModeAgreesWithTheExperts) {
  CAOA_REQUIRE_REAL_DATA();
  const std::string real = RealDataDir();
  const ScanNetScene scene = ReadScanNetScene(JoinPaths(real, "scannet/scene0000_00"));
  const ScanAnnotation experts =
      ReadS2cScene(JoinPaths(real, "s2c_completion/per_scene/s2c_v2_completion_scene0000_00.json"));
  AssociationOptions options;
  const SceneAssociation result = AssociateScene(scene, experts, {}, options);
  const AssociationMetrics metrics =
      CompareInstanceIds(WithAssociatedIds(experts, result), experts);
  std::printf("[ assoc    ] real scene0000_00, box mode vs experts: %s\n",
              metrics.ToString().c_str());
  for (size_t m = 0; m < experts.aligned_models.size(); ++m) {
    const ModelAssociation& model = result.models[m];
    const int truth = experts.aligned_models[m].scannet_instance_id;
    const auto& instances = scene.instances.instances;
    std::printf("[ assoc    ]   model %zu (%s): ours %d (%s, %s, score %.2f), experts %d (%s)\n", m,
                experts.aligned_models[m].catid_cad.c_str(), model.scannet_instance_id,
                model.instance >= 0 ? instances[model.instance].label.c_str() : "-",
                AssociationStatusName(model.status), model.score, truth,
                truth >= 0 && scene.instances.FindByNostuffIndex(truth) != nullptr
                    ? scene.instances.FindByNostuffIndex(truth)->label.c_str()
                    : "-");
  }
  // Measured: 22 of 27 agree (0.815); all 21 expert matches found (recall 1), 5 models the
  // experts left without instance were matched (their boxes do hold an instance's points).
  EXPECT_EQ(metrics.models, 27);
  EXPECT_GE(metrics.Agreement(), 0.7);
  EXPECT_GE(metrics.Recall(), 0.9);
}

// The models of every real S2C-Completion file (14,218, the 74 flat ones included) associated in
// box mode with the instances of the one real scan there is (scene0000_00): the boxes of other
// scans land anywhere in it, so this checks robustness, not accuracy; every score must be finite
// and in range, and a model is matched only to an existing instance.
TEST(Association, EveryRealAnnotationFileAssociatesWithFiniteScores) {
  CAOA_REQUIRE_REAL_DATA();
  const std::string real = RealDataDir();
  const ScanNetScene scene = ReadScanNetScene(JoinPaths(real, "scannet/scene0000_00"));
  const std::vector<ScanAnnotation> scans =
      ReadS2cFolder(JoinPaths(real, "s2c_completion/per_scene"));
  ASSERT_EQ(scans.size(), 1505u);
  const int num_instances = static_cast<int>(scene.instances.instances.size());
  AssociationOptions options;
  int models = 0, flat = 0, matched = 0;
  for (const ScanAnnotation& scan : scans) {
    const SceneAssociation result = AssociateScene(scene, scan, {}, options);
    ASSERT_EQ(result.models.size(), scan.aligned_models.size()) << scan.id_scan;
    for (size_t m = 0; m < result.models.size(); ++m) {
      const ModelAssociation& model = result.models[m];
      ++models;
      flat += IsFlatModel(scan.aligned_models[m]);
      ASSERT_TRUE(std::isfinite(model.score)) << scan.id_scan << " model " << m;
      for (const CandidateScore& c : model.candidates) {
        for (double value : {c.instance_share, c.cad_share, c.box_iou, c.centre_score}) {
          ASSERT_TRUE(value >= 0.0 && value <= 1.0) << scan.id_scan << " model " << m;
        }
      }
      if (model.status == AssociationStatus::kUnmatched) {
        EXPECT_EQ(model.instance, -1);
      } else {
        ASSERT_GE(model.instance, 0);
        ASSERT_LT(model.instance, num_instances);
        ++matched;
      }
    }
  }
  EXPECT_EQ(models, 14218);
  EXPECT_EQ(flat, 74);
  EXPECT_GT(matched, 0);
}

}  // namespace
}  // namespace caoa
