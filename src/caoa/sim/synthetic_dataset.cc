#include "caoa/sim/synthetic_dataset.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include <omp.h>

#include "caoa/geometry/sampling.h"
#include "caoa/io/json.h"
#include "caoa/sim/scanner.h"
#include "caoa/util/check.h"
#include "caoa/util/enum_names.h"
#include "caoa/util/random.h"

namespace caoa {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Throws InputError naming the option when `condition` is false.
void CheckOption(bool condition, const char* name, double value, const char* requirement) {
  CAOA_CHECK_INPUT(condition, "", name << " = " << value << ": must be " << requirement);
}

bool IsFinite(double value) { return std::isfinite(value); }

// While alive, OpenMP regions that this thread starts run on one thread. A synthetic frame is
// a few milliseconds of work: forking for it costs more than it gains (and far more on a loaded
// machine, where the waiting threads spin), so generation is parallelised over models instead.
class SingleThreadedOpenMp {
 public:
  SingleThreadedOpenMp() : previous_threads_(omp_get_max_threads()) { omp_set_num_threads(1); }
  ~SingleThreadedOpenMp() { omp_set_num_threads(previous_threads_); }
  SingleThreadedOpenMp(const SingleThreadedOpenMp&) = delete;
  SingleThreadedOpenMp& operator=(const SingleThreadedOpenMp&) = delete;

 private:
  int previous_threads_;
};

DepthIntrinsics ToIntrinsics(const PinholeCamera& camera) {
  DepthIntrinsics intrinsics;
  intrinsics.width = camera.width;
  intrinsics.height = camera.height;
  intrinsics.fx = camera.focal_px;
  intrinsics.fy = camera.focal_px;
  intrinsics.cx = camera.cx();
  intrinsics.cy = camera.cy();
  return intrinsics;
}

// Uniform on the unit sphere (a normalised isotropic Gaussian vector).
Eigen::Vector3d RandomUnitVector(Rng* rng) {
  while (true) {
    const Eigen::Vector3d v(rng->Normal(), rng->Normal(), rng->Normal());
    if (v.norm() > 1e-6) return v.normalized();
  }
}

Points SelectPoints(const Points& points, const std::vector<int>& indices) {
  Points selected;
  selected.reserve(indices.size());
  for (const int index : indices) selected.push_back(points[index]);
  return selected;
}

// ----- PCN -----

CompletionSample PcnViewSample(const CadModel& model, const MeshDepthRenderer& renderer,
                               const Points& target, size_t model_index, int view, uint64_t seed,
                               const PcnOptions& options, Eigen::Matrix4d* model_from_camera) {
  const uint64_t sample_seed = SyntheticSampleSeed(seed, DatasetKind::kPcn, model_index, view);
  Rng camera_rng(DeriveSeed(sample_seed, "camera"));
  Rng resample_rng(DeriveSeed(sample_seed, "resample"));
  const Eigen::Vector3d center = model.bbox_center.cast<double>();
  const Eigen::Vector3d eye = center + options.camera_distance * RandomUnitVector(&camera_rng);
  const double roll = camera_rng.Uniform(0.0, 2.0 * kPi);

  PinholeCamera camera;
  camera.width = options.image_width;
  camera.height = options.image_height;
  camera.focal_px = options.focal_px;
  camera.model_from_camera = CameraLookAt(eye, center, Eigen::Vector3d::UnitY(), roll);
  Points partial = renderer.Capture(camera);
  CAOA_CHECK(!partial.empty()) << "PCN view " << view << " of " << model.Key()
                               << " sees nothing of the model";
  if (options.num_input_points > 0) {
    partial = SelectPoints(
        partial, ResampleIndices(partial.size(), options.num_input_points, &resample_rng));
  }
  CompletionSample sample = MakeSyntheticSample(DatasetKind::kPcn, model, view);
  sample.object = std::move(partial);
  sample.target = target;
  if (model_from_camera != nullptr) *model_from_camera = camera.model_from_camera;
  return sample;
}

Points SampleTarget(const CadModel& model, DatasetKind kind, size_t model_index, uint64_t seed,
                    int count) {
  Rng rng(SyntheticTargetSeed(seed, kind, model_index));
  return SampleSurfaceUniform(model.mesh, static_cast<size_t>(count), &rng);
}

// ----- ShapeNet-55/34 -----

void CheckShapeNetKind(DatasetKind kind) {
  CAOA_CHECK(kind == DatasetKind::kShapeNet55 || kind == DatasetKind::kShapeNet34)
      << "ShapeNet-style generation needs kind shapenet55 or shapenet34, got "
      << DatasetKindName(kind);
}

// Indices (ascending) of the points left after removing the `removed_count` nearest to
// `viewpoint`. Ties in distance go by index, so the result is fully determined.
std::vector<int> FarthestFromViewpoint(const Points& points, const Eigen::Vector3d& viewpoint,
                                       size_t removed_count) {
  const Vector3f view = viewpoint.cast<float>();
  std::vector<std::pair<float, int>> by_distance(points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    by_distance[i] = {(points[i] - view).squaredNorm(), static_cast<int>(i)};
  }
  removed_count = std::min(removed_count, points.size());
  std::nth_element(by_distance.begin(), by_distance.begin() + removed_count, by_distance.end());
  std::vector<int> kept;
  kept.reserve(points.size() - removed_count);
  for (size_t i = removed_count; i < by_distance.size(); ++i) kept.push_back(by_distance[i].second);
  std::sort(kept.begin(), kept.end());
  return kept;
}

CompletionSample ShapeNetViewSample(DatasetKind kind, const CadModel& model, const Points& complete,
                                    size_t model_index, int view, CompletionDifficulty difficulty,
                                    uint64_t seed, const ShapeNetCropOptions& options,
                                    Eigen::Vector3d* viewpoint_out) {
  Rng rng(SyntheticSampleSeed(seed, kind, model_index, view));
  const Eigen::Vector3d viewpoint =
      model.bbox_center.cast<double>() + options.viewpoint_distance * RandomUnitVector(&rng);
  const auto removed_count =
      static_cast<size_t>(std::lround(RemovedShare(difficulty) * complete.size()));
  const Points remaining =
      SelectPoints(complete, FarthestFromViewpoint(complete, viewpoint, removed_count));
  CAOA_CHECK(!remaining.empty()) << "the crop left no point of " << model.Key();
  const int start = rng.UniformInt(0, static_cast<int>(remaining.size()) - 1);
  CompletionSample sample = MakeSyntheticSample(kind, model, view);
  sample.object = SelectPoints(
      remaining, FarthestPointSampleIndices(remaining, options.num_input_points, start));
  sample.target = complete;
  if (viewpoint_out != nullptr) *viewpoint_out = viewpoint;
  return sample;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Shared pieces.

namespace {

constexpr EnumName<CompletionDifficulty> kDifficultyNames[] = {
    {CompletionDifficulty::kEasy, "easy"},
    {CompletionDifficulty::kMedium, "medium"},
    {CompletionDifficulty::kHard, "hard"},
};

}  // namespace

const char* DifficultyName(CompletionDifficulty difficulty) {
  return EnumNameOrDie(kDifficultyNames, difficulty, "CompletionDifficulty");
}

CompletionDifficulty ParseDifficulty(const std::string& name) {
  return ParseEnum(kDifficultyNames, name, "", "difficulty", "expected ");
}

double RemovedShare(CompletionDifficulty difficulty) {
  switch (difficulty) {
    case CompletionDifficulty::kEasy:
      return 0.25;
    case CompletionDifficulty::kMedium:
      return 0.5;
    case CompletionDifficulty::kHard:
      return 0.75;
  }
  CAOA_CHECK(false) << "unknown CompletionDifficulty " << static_cast<int>(difficulty);
  return 0.0;
}

uint64_t SyntheticSampleSeed(uint64_t seed, DatasetKind kind, size_t model_index, int view) {
  CAOA_CHECK(view >= 0 && view < kMaxViewsPerModel) << "view " << view << " out of range";
  return DeriveSeed(seed, DatasetKindName(kind),
                    static_cast<uint64_t>(model_index) * kMaxViewsPerModel + view);
}

uint64_t SyntheticTargetSeed(uint64_t seed, DatasetKind kind, size_t model_index) {
  return DeriveSeed(seed, std::string(DatasetKindName(kind)) + "/target", model_index);
}

std::string SyntheticSampleId(const CadModel& model, int view) {
  return model.Key() + "/" + std::to_string(view);
}

CompletionSample MakeSyntheticSample(DatasetKind kind, const CadModel& model, int view) {
  CompletionSample sample;
  sample.kind = kind;
  sample.sample_id = SyntheticSampleId(model, view);
  sample.catid_cad = model.synset;
  sample.id_cad = model.model_id;
  sample.symmetry = model.symmetry;
  // Datasets have train / test samples: a val model's samples are held out as test samples.
  sample.split = kind == DatasetKind::kShapeNet34 ? ShapeNet34SampleSplit(model)
                 : model.split == "train"         ? "train"
                                                  : "test";
  sample.cad_bbox = model.bbox_half_extent.cast<double>();
  sample.cad_center = model.bbox_center.cast<double>();
  return sample;
}

void PinholeCamera::Check() const {
  CheckOption(width > 0, "camera width", width, "positive");
  CheckOption(height > 0, "camera height", height, "positive");
  CheckOption(IsFinite(focal_px) && focal_px > 0.0, "camera focal_px", focal_px, "positive");
  CAOA_CHECK_INPUT(model_from_camera.allFinite(), "", "camera pose is not finite");
}

struct MeshDepthRenderer::Impl {
  SceneGeometry scene;  // The mesh as a one-instance scene for the scanner's rasteriser.
};

MeshDepthRenderer::MeshDepthRenderer(const TriangleMesh& mesh) : impl_(std::make_unique<Impl>()) {
  CAOA_CHECK(!mesh.empty()) << "cannot render an empty mesh";
  SceneGeometry& scene = impl_->scene;
  scene.mesh = mesh;
  scene.face_instance.assign(mesh.NumFaces(), 0);
  scene.face_color.assign(mesh.NumFaces(), Vector3f::Constant(0.5f));
  scene.instance_labels = {"object"};
  scene.instance_is_structure = {false};
  scene.room_box = Aabb::FromPoints(mesh.vertices);
}

MeshDepthRenderer::~MeshDepthRenderer() = default;

std::vector<float> MeshDepthRenderer::RenderDepth(const PinholeCamera& camera) const {
  camera.Check();
  // No noise is drawn with every imperfection off; the generator only satisfies the interface.
  Rng unused_rng(0);
  const SingleThreadedOpenMp single_threaded;
  return RenderDepthFrame(impl_->scene, camera.model_from_camera, ToIntrinsics(camera),
                          DepthNoiseOptions::NoiseFree(), &unused_rng);
}

Points MeshDepthRenderer::Capture(const PinholeCamera& camera) const {
  return BackProjectDepth(RenderDepth(camera), camera);
}

Points BackProjectDepth(const std::vector<float>& depth, const PinholeCamera& camera) {
  camera.Check();
  CAOA_CHECK_EQ(depth.size(), static_cast<size_t>(camera.width) * camera.height);
  const Eigen::Matrix3d rotation = camera.model_from_camera.topLeftCorner<3, 3>();
  const Eigen::Vector3d origin = camera.model_from_camera.topRightCorner<3, 1>();
  Points points;
  for (int v = 0; v < camera.height; ++v) {
    for (int u = 0; u < camera.width; ++u) {
      const double d = depth[static_cast<size_t>(v) * camera.width + u];
      if (!(d > 0.0)) continue;
      const Eigen::Vector3d in_camera(d * (u - camera.cx()) / camera.focal_px,
                                      d * (v - camera.cy()) / camera.focal_px, d);
      points.push_back((rotation * in_camera + origin).cast<float>());
    }
  }
  return points;
}

std::vector<CompletionSample> GenerateForOwnedModels(const std::vector<CadModel>& models,
                                                     const Shard& shard,
                                                     const ModelSampleGenerator& generate) {
  std::vector<CompletionSample> samples;
  for (size_t index = 0; index < models.size(); ++index) {
    if (!shard.Owns(index)) continue;
    for (CompletionSample& sample : generate(models[index], index)) {
      samples.push_back(std::move(sample));
    }
  }
  return samples;
}

std::vector<CompletionSample> GenerateForOwnedModels(const std::vector<CadLibraryEntry>& entries,
                                                     const Shard& shard,
                                                     const ModelSampleGenerator& generate) {
  std::vector<CompletionSample> samples;
  for (size_t index = 0; index < entries.size(); ++index) {
    if (!shard.Owns(index)) continue;
    for (CompletionSample& sample : generate(LoadCadModel(entries[index]), index)) {
      samples.push_back(std::move(sample));
    }
  }
  return samples;
}

// ---------------------------------------------------------------------------------------------
// PCN style.

void PcnOptions::Check() const {
  CheckOption(views_per_model >= 1 && views_per_model <= kMaxViewsPerModel, "pcn.views_per_model",
              views_per_model, "in [1, 1000]");
  CheckOption(image_width > 0, "pcn.image_width", image_width, "positive");
  CheckOption(image_height > 0, "pcn.image_height", image_height, "positive");
  CheckOption(IsFinite(focal_px) && focal_px > 0.0, "pcn.focal_px", focal_px, "positive");
  // The camera must stay outside the unit-diagonal model (its bounding radius is 0.5).
  CheckOption(IsFinite(camera_distance) && camera_distance > 0.5, "pcn.camera_distance",
              camera_distance, "finite and > 0.5 (outside the model)");
  CheckOption(num_target_points >= 1, "pcn.num_target_points", num_target_points, ">= 1");
  CheckOption(num_input_points >= 0, "pcn.num_input_points", num_input_points,
              ">= 0 (0 keeps every point)");
}

std::string PcnOptions::ToJson() const {
  const Json json = {
      {"views_per_model", views_per_model},  {"image_width", image_width},
      {"image_height", image_height},        {"focal_px", focal_px},
      {"camera_distance", camera_distance},  {"num_target_points", num_target_points},
      {"num_input_points", num_input_points}};
  return json.dump();
}

CompletionSample GeneratePcnSample(const CadModel& model, size_t model_index, int view,
                                   uint64_t seed, const PcnOptions& options,
                                   Eigen::Matrix4d* model_from_camera) {
  options.Check();
  const MeshDepthRenderer renderer(model.mesh);
  const Points target =
      SampleTarget(model, DatasetKind::kPcn, model_index, seed, options.num_target_points);
  return PcnViewSample(model, renderer, target, model_index, view, seed, options,
                       model_from_camera);
}

std::vector<CompletionSample> GeneratePcnModelSamples(const CadModel& model, size_t model_index,
                                                      uint64_t seed, const PcnOptions& options) {
  options.Check();
  const MeshDepthRenderer renderer(model.mesh);
  const Points target =
      SampleTarget(model, DatasetKind::kPcn, model_index, seed, options.num_target_points);
  std::vector<CompletionSample> samples;
  for (int view = 0; view < options.views_per_model; ++view) {
    samples.push_back(
        PcnViewSample(model, renderer, target, model_index, view, seed, options, nullptr));
  }
  return samples;
}

std::vector<CompletionSample> GeneratePcnSamples(const std::vector<CadModel>& models, uint64_t seed,
                                                 const Shard& shard, const PcnOptions& options) {
  options.Check();
  return GenerateForOwnedModels(models, shard, [&](const CadModel& model, size_t index) {
    return GeneratePcnModelSamples(model, index, seed, options);
  });
}

std::vector<CompletionSample> GeneratePcnSamples(const std::vector<CadLibraryEntry>& entries,
                                                 uint64_t seed, const Shard& shard,
                                                 const PcnOptions& options) {
  options.Check();
  return GenerateForOwnedModels(entries, shard, [&](const CadModel& model, size_t index) {
    return GeneratePcnModelSamples(model, index, seed, options);
  });
}

// ---------------------------------------------------------------------------------------------
// ShapeNet-55 / ShapeNet-34 style.

void ShapeNetCropOptions::Check() const {
  CheckOption(views_per_model >= 1 && views_per_model <= kMaxViewsPerModel,
              "shapenet.views_per_model", views_per_model, "in [1, 1000]");
  CheckOption(num_complete_points >= 4, "shapenet.num_complete_points", num_complete_points,
              ">= 4 (the hard crop must leave a point)");
  CheckOption(num_input_points >= 1, "shapenet.num_input_points", num_input_points, ">= 1");
  CheckOption(IsFinite(viewpoint_distance) && viewpoint_distance >= 0.0,
              "shapenet.viewpoint_distance", viewpoint_distance, "finite and >= 0");
}

std::string ShapeNetCropOptions::ToJson() const {
  const Json json = {{"views_per_model", views_per_model},
                     {"num_complete_points", num_complete_points},
                     {"num_input_points", num_input_points},
                     {"viewpoint_distance", viewpoint_distance}};
  return json.dump();
}

CompletionSample GenerateShapeNetSample(DatasetKind kind, const CadModel& model, size_t model_index,
                                        int view, CompletionDifficulty difficulty, uint64_t seed,
                                        const ShapeNetCropOptions& options,
                                        Eigen::Vector3d* viewpoint) {
  CheckShapeNetKind(kind);
  options.Check();
  const Points complete = SampleTarget(model, kind, model_index, seed, options.num_complete_points);
  return ShapeNetViewSample(kind, model, complete, model_index, view, difficulty, seed, options,
                            viewpoint);
}

std::vector<CompletionSample> GenerateShapeNetModelSamples(DatasetKind kind, const CadModel& model,
                                                           size_t model_index,
                                                           CompletionDifficulty difficulty,
                                                           uint64_t seed,
                                                           const ShapeNetCropOptions& options) {
  CheckShapeNetKind(kind);
  options.Check();
  const Points complete = SampleTarget(model, kind, model_index, seed, options.num_complete_points);
  std::vector<CompletionSample> samples;
  for (int view = 0; view < options.views_per_model; ++view) {
    samples.push_back(ShapeNetViewSample(kind, model, complete, model_index, view, difficulty, seed,
                                         options, nullptr));
  }
  return samples;
}

std::vector<CompletionSample> GenerateShapeNetSamples(DatasetKind kind,
                                                      const std::vector<CadModel>& models,
                                                      CompletionDifficulty difficulty,
                                                      uint64_t seed, const Shard& shard,
                                                      const ShapeNetCropOptions& options) {
  CheckShapeNetKind(kind);
  options.Check();
  return GenerateForOwnedModels(models, shard, [&](const CadModel& model, size_t index) {
    return GenerateShapeNetModelSamples(kind, model, index, difficulty, seed, options);
  });
}

std::vector<CompletionSample> GenerateShapeNetSamples(DatasetKind kind,
                                                      const std::vector<CadLibraryEntry>& entries,
                                                      CompletionDifficulty difficulty,
                                                      uint64_t seed, const Shard& shard,
                                                      const ShapeNetCropOptions& options) {
  CheckShapeNetKind(kind);
  options.Check();
  return GenerateForOwnedModels(entries, shard, [&](const CadModel& model, size_t index) {
    return GenerateShapeNetModelSamples(kind, model, index, difficulty, seed, options);
  });
}

const std::vector<std::string>& ShapeNet34UnseenSynsets() {
  static const std::vector<std::string> kUnseen = {
      "02773838",  // bag
      "02801938",  // basket
      "02843684",  // birdhouse
      "02880940",  // bowl
      "02942699",  // camera
      "02946921",  // can
      "02954340",  // cap
      "03085013",  // keyboard
      "03207941",  // dishwasher
      "03261776",  // earphone
      "03513137",  // helmet
      "03710193",  // mailbox
      "03759954",  // microphone
      "03761084",  // microwave
      "03938244",  // pillow
      "04004475",  // printer
      "04074963",  // remote control
      "04099429",  // rocket
      "04225987",  // skateboard
      "04460130",  // tower
      "04554684",  // washer
  };
  return kUnseen;
}

bool IsShapeNet34Unseen(const std::string& synset) {
  const std::vector<std::string>& unseen = ShapeNet34UnseenSynsets();
  return std::binary_search(unseen.begin(), unseen.end(), synset);
}

ShapeNet34CategorySplit SplitShapeNet34Categories(const std::vector<std::string>& synsets) {
  std::vector<std::string> distinct = synsets;
  std::sort(distinct.begin(), distinct.end());
  distinct.erase(std::unique(distinct.begin(), distinct.end()), distinct.end());
  ShapeNet34CategorySplit split;
  for (const std::string& synset : distinct) {
    (IsShapeNet34Unseen(synset) ? split.unseen : split.seen).push_back(synset);
  }
  return split;
}

std::string ShapeNet34SampleSplit(const CadModel& model) {
  return IsShapeNet34Unseen(model.synset) || model.split != "train" ? "test" : "train";
}

}  // namespace caoa
