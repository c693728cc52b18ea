// Synthetic point cloud completion datasets generated from CAD models (ShapeNet or the simulated
// library), all in the ShapeNet normalised model frame (+Y up, unit box diagonal):
//   * the pieces shared by every generator: difficulty levels, per-sample seeds, sample labels,
//     the pinhole depth camera and the driver over the models a shard owns;
//   * PCN style (Yuan et al. 2018): one partial cloud back-projected from the depth image of each
//     of 8 random views, no noise, 16,384-point complete targets;
//   * ShapeNet-55/34 style (Yu et al. 2021, PoinTr): 8,192 surface points, the 25/50/75% nearest
//     to a random viewpoint removed, 2,048 of the rest kept by farthest-point sampling; ShapeNet-34
//     holds out 21 categories as unseen test categories.
// SN-Indoor, the CAOA paper's generator, is in sn_indoor.h.
//
// Determinism: sample `view` of the model at position `model_index` of the model list draws all
// its numbers from DeriveSeed(seed, DatasetKindName(kind), model_index * kMaxViewsPerModel + view)
// (and its complete target from a per-model stream), so a sample is the same whatever the
// sharding, the number of views generated or the thread count. The generators share no mutable
// state: the samples of different models may be generated concurrently.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "caoa/dataset/sample.h"
#include "caoa/geometry/pose.h"
#include "caoa/geometry/types.h"
#include "caoa/io/cad_library.h"
#include "caoa/util/shard.h"

namespace caoa {

// ---------------------------------------------------------------------------------------------
// Shared pieces.

// Share of the points an occlusion removes: easy 25%, medium 50%, hard 75% (the levels of
// ShapeNet-55/34 and SN-Indoor).
enum class CompletionDifficulty { kEasy, kMedium, kHard };
const char* DifficultyName(CompletionDifficulty difficulty);    // "easy", "medium", "hard"
CompletionDifficulty ParseDifficulty(const std::string& name);  // Throws InputError otherwise.
double RemovedShare(CompletionDifficulty difficulty);           // 0.25, 0.5, 0.75

// Views of one model are numbered 0 .. views_per_model - 1 < kMaxViewsPerModel.
constexpr int kMaxViewsPerModel = 1000;
// The seed of one sample and of one model's complete target (see the file comment).
uint64_t SyntheticSampleSeed(uint64_t seed, DatasetKind kind, size_t model_index, int view);
uint64_t SyntheticTargetSeed(uint64_t seed, DatasetKind kind, size_t model_index);

// "<synset>_<model id>/<view>", unique within a dataset.
std::string SyntheticSampleId(const CadModel& model, int view);
// A sample with the model's labels (synset, id, symmetry, split) and box, the identity pose and
// no points yet.
CompletionSample MakeSyntheticSample(DatasetKind kind, const CadModel& model, int view);

// A pinhole camera in the model frame with OpenCV axes (+Z forward, +X right, +Y down) and the
// principal point at the image centre: pixel (u, v) looks along ((u - cx) / f, (v - cy) / f, 1)
// with cx = (width - 1) / 2, cy = (height - 1) / 2.
struct PinholeCamera {
  int width = 160;
  int height = 120;
  double focal_px = 100.0;
  Eigen::Matrix4d model_from_camera = Eigen::Matrix4d::Identity();  // Rigid.
  double cx() const { return 0.5 * (width - 1); }
  double cy() const { return 0.5 * (height - 1); }
  void Check() const;  // Throws InputError on a non-positive size or focal length.
};

// CameraLookAt (model_from_camera of a looking camera) lives in geometry/pose.h.

// Depth images of one mesh: per pixel, the camera-frame z of the first surface hit by the ray
// through the pixel centre (both sides of every triangle are opaque), 0 where the ray misses.
// Exact first hits by z-buffer rasterisation (the simulated scanner's, sim/scanner.h, with its
// noise model switched off): Open3D 0.16's RaycastingScene::CastRays finds no hit at all with
// this system's Embree build (see sim/scanner_internal.h). A frame renders on the calling thread
// (OpenMP inside runs single-threaded: a frame is milliseconds of work); render different models
// from different threads to use several cores.
class MeshDepthRenderer {
 public:
  explicit MeshDepthRenderer(const TriangleMesh& mesh);  // Throws caoa::Error on an empty mesh.
  ~MeshDepthRenderer();
  MeshDepthRenderer(const MeshDepthRenderer&) = delete;
  MeshDepthRenderer& operator=(const MeshDepthRenderer&) = delete;

  std::vector<float> RenderDepth(const PinholeCamera& camera) const;  // Row-major.
  // BackProjectDepth(RenderDepth(camera), camera).
  Points Capture(const PinholeCamera& camera) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// One frame of the supplementary's Eq. (1): every pixel (u, v) with depth d > 0 becomes the
// model-frame point R^-1 (d K^-1 (u, v, 1) - t), where [R | t] = camera_from_model. Because the
// pixels sample directions uniformly, the points on a surface thin out with the square of the
// distance (and with obliquity), as in a real depth camera.
Points BackProjectDepth(const std::vector<float>& depth, const PinholeCamera& camera);

// Runs `generate(model, model_index)` for every model index the shard owns (Shard::Owns), in
// order, and concatenates the samples. The entries overload loads only the owned models.
using ModelSampleGenerator =
    std::function<std::vector<CompletionSample>(const CadModel& model, size_t model_index)>;
std::vector<CompletionSample> GenerateForOwnedModels(const std::vector<CadModel>& models,
                                                     const Shard& shard,
                                                     const ModelSampleGenerator& generate);
std::vector<CompletionSample> GenerateForOwnedModels(const std::vector<CadLibraryEntry>& entries,
                                                     const Shard& shard,
                                                     const ModelSampleGenerator& generate);

// ---------------------------------------------------------------------------------------------
// PCN style.

struct PcnOptions {
  int views_per_model = 8;  // PCN renders 8 random views of every model.
  // The camera of PCN's renderer (render/render_depth.py): 160 x 120 pixels, focal length 100 px,
  // one unit from the model centre, looking at it. (PCN's models are ShapeNet-normalised too.)
  int image_width = 160;
  int image_height = 120;
  double focal_px = 100.0;
  double camera_distance = 1.0;   // Model units (the model's box has a unit diagonal).
  int num_target_points = 16384;  // Uniform samples of the complete surface.
  // 0 keeps every back-projected point (PCN's partial clouds vary in size); > 0 resamples the
  // partial to exactly this many points (random subset, or random repeats when fewer).
  int num_input_points = 0;
  void Check() const;          // Throws InputError naming the bad option.
  std::string ToJson() const;  // Compact JSON of every option (for dataset manifests).
};

// View `view` of `model`: the camera at a uniformly random direction on the sphere of radius
// camera_distance around the box centre, looking at it, with a uniformly random roll (PCN's
// random rotations); the object is the back-projected depth image (no noise, no crop). With
// `model_from_camera`, the camera's pose is returned too. Throws caoa::Error when the view sees
// nothing of the model.
CompletionSample GeneratePcnSample(const CadModel& model, size_t model_index, int view,
                                   uint64_t seed, const PcnOptions& options,
                                   Eigen::Matrix4d* model_from_camera = nullptr);
// All views of one model (the complete target sampled once and shared).
std::vector<CompletionSample> GeneratePcnModelSamples(const CadModel& model, size_t model_index,
                                                      uint64_t seed, const PcnOptions& options);
std::vector<CompletionSample> GeneratePcnSamples(const std::vector<CadModel>& models, uint64_t seed,
                                                 const Shard& shard, const PcnOptions& options);
std::vector<CompletionSample> GeneratePcnSamples(const std::vector<CadLibraryEntry>& entries,
                                                 uint64_t seed, const Shard& shard,
                                                 const PcnOptions& options);

// ---------------------------------------------------------------------------------------------
// ShapeNet-55 / ShapeNet-34 style.

struct ShapeNetCropOptions {
  int views_per_model = 8;         // Crops (random viewpoints) per model.
  int num_complete_points = 8192;  // The complete cloud (target), uniform surface samples.
  int num_input_points = 2048;     // Kept of the cropped cloud by farthest-point sampling.
  // The viewpoint lies on the sphere of this radius around the box centre: the unit-diagonal
  // box's bounding radius, as PoinTr's unit viewpoint vectors are for its unit-sphere models.
  double viewpoint_distance = 0.5;
  void Check() const;  // Throws InputError naming the bad option.
  std::string ToJson() const;
};

// `kind` is kShapeNet55 or kShapeNet34 (which differ only in seeds and split). The target is
// the model's complete cloud (the same for every view); the viewpoint is uniform on the sphere;
// the RemovedShare(difficulty) * num_complete_points complete points nearest to it (rounded) are
// removed and num_input_points of the rest kept by farthest-point sampling from a random start
// (all of them when fewer remain). With `viewpoint`, the viewpoint is returned too.
CompletionSample GenerateShapeNetSample(DatasetKind kind, const CadModel& model, size_t model_index,
                                        int view, CompletionDifficulty difficulty, uint64_t seed,
                                        const ShapeNetCropOptions& options,
                                        Eigen::Vector3d* viewpoint = nullptr);
std::vector<CompletionSample> GenerateShapeNetModelSamples(DatasetKind kind, const CadModel& model,
                                                           size_t model_index,
                                                           CompletionDifficulty difficulty,
                                                           uint64_t seed,
                                                           const ShapeNetCropOptions& options);
std::vector<CompletionSample> GenerateShapeNetSamples(DatasetKind kind,
                                                      const std::vector<CadModel>& models,
                                                      CompletionDifficulty difficulty,
                                                      uint64_t seed, const Shard& shard,
                                                      const ShapeNetCropOptions& options);
std::vector<CompletionSample> GenerateShapeNetSamples(DatasetKind kind,
                                                      const std::vector<CadLibraryEntry>& entries,
                                                      CompletionDifficulty difficulty,
                                                      uint64_t seed, const Shard& shard,
                                                      const ShapeNetCropOptions& options);

// ShapeNet-34's category split: the 21 ShapeNetCore synsets that ShapeNet-34 holds out as unseen
// (PoinTr's ShapeNet-Unseen21: bag, basket, birdhouse, bowl, camera, can, cap, dishwasher,
// earphone, helmet, keyboard, mailbox, microphone, microwave, pillow, printer, remote control,
// rocket, skateboard, tower, washer), sorted. Every other synset is seen. In the simulated
// library this makes bag, box (the basket synset), printer and washer unseen.
const std::vector<std::string>& ShapeNet34UnseenSynsets();
bool IsShapeNet34Unseen(const std::string& synset);
struct ShapeNet34CategorySplit {
  std::vector<std::string> seen;    // Sorted, distinct.
  std::vector<std::string> unseen;  // Sorted, distinct.
};
ShapeNet34CategorySplit SplitShapeNet34Categories(const std::vector<std::string>& synsets);
// The split of a ShapeNet-34 sample of `model`: "test" for unseen categories (all their models
// are test data), the model's own split for seen ones.
std::string ShapeNet34SampleSplit(const CadModel& model);

}  // namespace caoa
