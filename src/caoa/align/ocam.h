// OCAM, the object-CAD alignment module: a Siamese 3D CNN (the dense occupancy stand-in, or
// MinkowskiFCNN on the sparse engine: OcamOptions::backbone) encodes the (completed) object
// points and the CAD points with shared weights; the two feature vectors and SEM's symmetry
// vector are concatenated and three MLP heads regress the 9-DoF pose scan_from_cad:
//   translation: offset from the object's centroid, in the normalised object frame (ObjectFrame);
//   rotation: a 3x3 matrix projected onto SO(3) by SVD (ProjectToSO3, see torch_ops.h for why);
//   scale: log of the per-axis scale in the normalised frame, i.e. log(s / d) with d the object's
//          box diagonal. CAD models have unit diagonal, so a fitting model has log-scale ~ 0.
// Loss (paper Eq. final_loss): 5 Chamfer(CAD points moved by the predicted pose, object points)
// + 2 L1(t) + 3 L1(R) + 2 L1(s), all in the normalised frame (t and s divided by d, R entries).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "caoa/align/pose_eval.h"
#include "caoa/dataset/sample.h"
#include "caoa/geometry/pose.h"
#include "caoa/geometry/types.h"
#include "caoa/nn/training_log.h"

namespace caoa {

struct OcamOptions {
  // The Siamese backbone:
  //   "dense": the CPU stand-in below (occupancy grid, three stride-2 convolutions, the last grid
  //            flattened), the shipped models/caoa/ocam.pt;
  //   "sparse": MinkowskiFCNN (nn/sparse/minkowski_fcnn.h) in the configuration
  //            `backbone_config` ("compact" or "paper"), on the points of each set in the
  //            normalised frame (object: ObjectFrame; CAD: its own unit-diagonal frame) at
  //            voxels of `voxel_size`; per-point features are the point's x, y, z in that frame,
  //            lifted by the per-point MLP and averaged per voxel; global max + average pooling;
  //            the FCNN's head ends in feature_dim features.
  // Files written before these options existed hold a dense network and load as such.
  std::string backbone = "dense";
  std::string backbone_config = "compact";
  // 5 cm for a 1 m object: the dense grid's cell and MinkowskiEngine's ModelNet voxel.
  float voxel_size = 0.05f;
  // backbone "dense": an occupancy grid, the CPU stand-in for MinkowskiEngine's sparse FCNN.
  // Objects are normalised to a unit box diagonal around their centroid; [-0.8, 0.8]^3 holds such
  // an object wherever the centroid sits in its box (up to clipping of thin extremities). 32^3
  // cells are 5 cm for a 1 m object, the voxel size sparse backbones use on indoor scans, and cost
  // ~13 M multiply-adds per grid with three stride-2 convolutions; 24^3 (6.7 cm) loses chair legs
  // and table rims, 48^3 costs 3.4x more for detail the completed points do not have.
  int grid_resolution = 32;
  float grid_half_extent = 0.8f;
  int base_channels = 16;  // Dense: first convolution's channels (doubled at each stride).
  int feature_dim = 256;   // Backbone output per point set.
  int sem_dim = 128;       // Size of SEM's symmetry vector.
  bool use_sem = true;     // Off: heads see only the two backbone features (paper's ablation).
  int head_hidden = 256;
  int chamfer_points = 512;  // Points per set in the Chamfer term.
  void Check() const;        // Throws caoa::Error.
};

struct OcamLossOptions {
  double chamfer_weight = 5.0;      // Paper: 5.
  double translation_weight = 2.0;  // lambda_t = 2.
  double rotation_weight = 3.0;     // lambda_r = 3.
  double scale_weight = 2.0;        // lambda_s = 2.
  bool use_chamfer = true;  // Off: the L1 terms only (the paper uses Chamfer only with SEM).
  void Check() const;
};

// One training / evaluation object.
struct OcamExample {
  std::string key;      // Sample id (for reports).
  Points object;        // Completed object points, scan frame (metres).
  Points cad;           // CAD points, canonical CAD frame.
  Pose9 scan_from_cad;  // Ground truth (CompletionSample::scan_from_cad); positive scale.
  Symmetry symmetry = Symmetry::kNone;
  Eigen::Vector3d cad_center = Eigen::Vector3d::Zero();  // CAD box centre (benchmark metric).
  std::vector<float> sem_embedding;  // OcamOptions::sem_dim floats (ignored without SEM).
  void Check(const OcamOptions& options) const;  // Throws caoa::Error.
};

// From a dataset sample: its completed points (`use_complete_target`: the sample's `target`, the
// ground-truth completion; otherwise the partial `object`), pose, symmetry and CAD box centre.
OcamExample MakeOcamExample(const CompletionSample& sample, Points cad_points,
                            std::vector<float> sem_embedding, bool use_complete_target);

struct OcamLossTerms {
  double total = 0.0;
  double chamfer = 0.0;      // Unweighted.
  double translation = 0.0;  // Unweighted L1 terms (mean over components).
  double rotation = 0.0;
  double scale = 0.0;
};

struct OcamInput {
  const Points* object = nullptr;                     // Scan frame.
  const Points* cad = nullptr;                        // CAD frame.
  const std::vector<float>* sem_embedding = nullptr;  // Null without SEM.
};

class AlignmentNet {
 public:
  explicit AlignmentNet(const OcamOptions& options = OcamOptions(), uint64_t seed = 1);
  ~AlignmentNet();
  AlignmentNet(const AlignmentNet&);  // Shares the weights.
  AlignmentNet& operator=(const AlignmentNet&);

  static AlignmentNet Load(const std::string& path);  // Throws InputError.
  void Save(const std::string& path) const;

  // scan_from_cad for one object. Evaluation mode, no gradients.
  Pose9 Predict(const Points& object, const Points& cad,
                const std::vector<float>& sem_embedding = {}) const;
  std::vector<Pose9> PredictBatch(const std::vector<OcamInput>& inputs) const;

  const OcamOptions& options() const;
  int64_t NumParameters() const;
  // Multiply-adds per object of the last Predict / PredictBatch (backbone on both point sets and
  // the heads; sparse: the kernel maps' pairs, i.e. the useful work), 0 before the first.
  int64_t LastMultiplyAddsPerObject() const;

  struct Impl;
  Impl& impl() const { return *impl_; }

 private:
  std::shared_ptr<Impl> impl_;
};

// The paper's loss of a given pose (no network involved): exactly zero for the ground truth when
// the object points are the CAD points moved by it. Deterministic (fixed resampling).
OcamLossTerms ComputeOcamLoss(const Pose9& predicted_scan_from_cad, const OcamExample& example,
                              const OcamLossOptions& loss, int chamfer_points = 512);

struct OcamTrainOptions {
  OcamOptions model;
  OcamLossOptions loss;
  TrainLoopOptions loop = DefaultLoop();
  // Per epoch: a random turn of the object about the scan's up axis (+Z) through its centroid
  // (the pose target turns with it), so every heading is seen.
  bool augment_rotation = true;
  void Check() const;
  static TrainLoopOptions DefaultLoop() {
    TrainLoopOptions loop;
    loop.learning_rate = 1e-4;  // Paper: AdamW 1e-4, weight decay 1e-4, cosine to 1e-6.
    loop.weight_decay = 1e-4;
    loop.batch_size = 16;
    return loop;
  }
};

struct OcamTrainResult {
  AlignmentNet net;
  std::vector<EpochRecord> history;
  PoseErrorSummary validation;  // Of the final weights.
};
// Checkpoint, CSV and PNG under loop.output_dir with the name "ocam".
OcamTrainResult TrainOcam(const std::vector<OcamExample>& train,
                          const std::vector<OcamExample>& validation,
                          const OcamTrainOptions& options);

PoseErrorSummary EvaluateOcam(const AlignmentNet& net, const std::vector<OcamExample>& examples);

}  // namespace caoa
