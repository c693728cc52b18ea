#include <torch/torch.h>

#include <algorithm>
#include <cmath>

#include "caoa/align/ocam.h"
#include "caoa/align/point_prep.h"
#include "caoa/align/torch_ops.h"
#include "caoa/nn/checkpoint.h"
#include "caoa/nn/point_ops.h"
#include "caoa/nn/sparse/minkowski_fcnn.h"
#include "caoa/nn/train_loop.h"
#include "caoa/util/check.h"
#include "caoa/util/random.h"

namespace caoa {

namespace {

constexpr char kOcamKind[] = "ocam";

// The options stored in weights and checkpoints (nn/checkpoint.h).
NetworkOptionValues OcamOptionValues(const OcamOptions& o) {
  NetworkOptionValues values;
  values.ints = {{"grid_resolution", o.grid_resolution}, {"base_channels", o.base_channels},
                 {"feature_dim", o.feature_dim},         {"sem_dim", o.sem_dim},
                 {"use_sem", o.use_sem ? 1 : 0},         {"head_hidden", o.head_hidden},
                 {"chamfer_points", o.chamfer_points}};
  values.doubles = {{"grid_half_extent", static_cast<double>(o.grid_half_extent)}};
  // Written for the sparse backbone only: a dense file keeps the names it always had, so dense
  // checkpoints of before resume and compare unchanged.
  if (o.backbone != "dense") {
    values.strings = {{"backbone", o.backbone}, {"backbone_config", o.backbone_config}};
    values.doubles["voxel_size"] = static_cast<double>(o.voxel_size);
  }
  return values;
}

OcamOptions OcamOptionsFromValues(const NetworkOptionValues& v, const std::string& path) {
  OcamOptions o;
  o.grid_resolution = static_cast<int>(v.Int("grid_resolution", path));
  o.grid_half_extent = static_cast<float>(v.Double("grid_half_extent", path));
  o.base_channels = static_cast<int>(v.Int("base_channels", path));
  o.feature_dim = static_cast<int>(v.Int("feature_dim", path));
  o.sem_dim = static_cast<int>(v.Int("sem_dim", path));
  o.use_sem = v.Int("use_sem", path) != 0;
  o.head_hidden = static_cast<int>(v.Int("head_hidden", path));
  o.chamfer_points = static_cast<int>(v.Int("chamfer_points", path));
  // Files without a backbone name (all written before the sparse backbone) are dense.
  if (v.strings.count("backbone") != 0) {
    o.backbone = v.String("backbone", path);
    o.backbone_config = v.String("backbone_config", path);
    o.voxel_size = static_cast<float>(v.Double("voxel_size", path));
  }
  CAOA_CHECK_INPUT(o.backbone == "dense" || o.backbone == "sparse", path,
                   "unknown OCAM backbone '" << o.backbone << "'");
  CAOA_CHECK_INPUT(o.backbone_config == "compact" || o.backbone_config == "paper", path,
                   "unknown OCAM backbone configuration '" << o.backbone_config << "'");
  o.Check();
  return o;
}

torch::nn::Conv3d Conv(int in, int out) {
  return torch::nn::Conv3d(torch::nn::Conv3dOptions(in, out, 3).stride(2).padding(1));
}

torch::nn::Sequential Head(int in, int hidden, int out) {
  return torch::nn::Sequential(torch::nn::Linear(in, hidden), torch::nn::ReLU(),
                               torch::nn::Linear(hidden, out));
}

// Normalised-frame pose as tensors.
struct PoseTensors {
  torch::Tensor translation;  // [B, 3]
  torch::Tensor rotation;     // [B, 3, 3]
  torch::Tensor scale;        // [B, 3], positive
};

PoseTensors PoseTensorsOf(const std::vector<Pose9>& poses) {
  const int64_t b = static_cast<int64_t>(poses.size());
  PoseTensors out{torch::empty({b, 3}), torch::empty({b, 3, 3}), torch::empty({b, 3})};
  for (int64_t i = 0; i < b; ++i) {
    const Eigen::Matrix3d r = poses[i].RotationMatrix();
    for (int d = 0; d < 3; ++d) {
      out.translation[i][d] = poses[i].translation[d];
      out.scale[i][d] = poses[i].scale[d];
      for (int e = 0; e < 3; ++e) out.rotation[i][d][e] = r(d, e);
    }
  }
  return out;
}

struct LossTensors {
  torch::Tensor total, chamfer, translation, rotation, scale;
};

// CAD points [B, N, 3] (CAD frame) moved by the normalised pose: R diag(s) p + t.
torch::Tensor MovePoints(const torch::Tensor& cad, const PoseTensors& pose) {
  return torch::bmm(cad * pose.scale.unsqueeze(1), pose.rotation.transpose(1, 2)) +
         pose.translation.unsqueeze(1);
}

LossTensors PoseLoss(const PoseTensors& predicted, const PoseTensors& truth,
                     const torch::Tensor& cad, const torch::Tensor& object,
                     const OcamLossOptions& options) {
  LossTensors l;
  l.translation = (predicted.translation - truth.translation).abs().mean();
  l.rotation = (predicted.rotation - truth.rotation).abs().mean();
  l.scale = (predicted.scale - truth.scale).abs().mean();
  l.chamfer = options.use_chamfer ? ChamferL2PerSample(MovePoints(cad, predicted), object,
                                                       ChamferKernel::kDistanceMatrix)
                                        .mean()
                                  : torch::zeros({});
  l.total = options.translation_weight * l.translation + options.rotation_weight * l.rotation +
            options.scale_weight * l.scale;
  if (options.use_chamfer) l.total = l.total + options.chamfer_weight * l.chamfer;
  return l;
}

sparse::MinkowskiFcnnOptions FcnnOptionsOf(const OcamOptions& o) {
  sparse::MinkowskiFcnnOptions f = o.backbone_config == "paper"
                                       ? sparse::MinkowskiFcnnOptions::Paper()
                                       : sparse::MinkowskiFcnnOptions::Compact();
  f.out_channels = o.feature_dim;
  f.voxel_size = o.voxel_size;
  return f;
}

int64_t LinearMultiplyAdds(const torch::nn::Sequential& mlp) {
  int64_t count = 0;
  for (const auto& module : mlp->modules(false)) {
    if (const auto* linear = module->as<torch::nn::Linear>()) count += linear->weight.numel();
  }
  return count;
}

}  // namespace

// The backbone's input: dense grids or the points of every set with their set index.
struct OcamBackboneInput {
  torch::Tensor grids;   // Dense: [2B, 1, R, R, R] (objects then CADs).
  torch::Tensor points;  // Sparse: [P, 3] float32, normalised frame.
  torch::Tensor items;   // Sparse: [P] int64 in [0, 2B) (objects then CADs).
  int64_t sets = 0;      // 2B.
};

struct OcamNetImpl : torch::nn::Module {
  explicit OcamNetImpl(const OcamOptions& options) : options(options) {
    if (options.backbone == "sparse") {
      // Registered as "sparse_backbone": its parameter names cannot be mistaken for the dense
      // backbone's when a file of the other kind is loaded.
      sparse_backbone =
          register_module("sparse_backbone", sparse::MinkowskiFcnn(FcnnOptionsOf(options)));
    } else {
      const int c = options.base_channels;
      backbone = register_module(
          "backbone",
          torch::nn::Sequential(Conv(1, c), torch::nn::ReLU(), Conv(c, 2 * c), torch::nn::ReLU(),
                                Conv(2 * c, 4 * c), torch::nn::ReLU(), torch::nn::Flatten()));
      const int cells = (options.grid_resolution + 7) / 8;  // Three stride-2 halvings (ceil).
      // The flattened grid keeps where features are, which a global pool would discard.
      backbone_fc = register_module(
          "backbone_fc", torch::nn::Linear(4 * c * cells * cells * cells, options.feature_dim));
    }
    const int joint = 2 * options.feature_dim + (options.use_sem ? options.sem_dim : 0);
    translation_head = register_module("translation_head", Head(joint, options.head_hidden, 3));
    rotation_head = register_module("rotation_head", Head(joint, options.head_hidden, 9));
    scale_head = register_module("scale_head", Head(joint, options.head_hidden, 3));
    // Start at the identity rotation with small corrections (the SVD backward is well defined
    // there, unlike autograd through torch's SVD).
    torch::NoGradGuard no_grad;
    auto* last = rotation_head->ptr(2)->as<torch::nn::Linear>();
    last->weight.mul_(0.1);
    last->bias.copy_(torch::eye(3).reshape({9}));
    for (auto* head : {&translation_head, &scale_head}) {
      auto* linear = (*head)->ptr(2)->as<torch::nn::Linear>();
      linear->weight.mul_(0.1);
      linear->bias.zero_();
    }
  }

  // [2B, feature_dim] (objects then CADs). Checks the input's shapes and dtypes.
  torch::Tensor Encode(const OcamBackboneInput& input) {
    CAOA_CHECK(input.sets >= 2 && input.sets % 2 == 0) << "OCAM: " << input.sets << " point sets";
    if (sparse_backbone) {
      CAOA_CHECK(input.points.defined() && input.points.dim() == 2 && input.points.size(1) == 3 &&
                 input.points.scalar_type() == torch::kFloat32 && input.points.device().is_cpu())
          << "OCAM sparse backbone: points must be [P, 3] float32 on the CPU";
      CAOA_CHECK(input.items.defined() && input.items.dim() == 1 &&
                 input.items.size(0) == input.points.size(0) &&
                 input.items.scalar_type() == torch::kInt64)
          << "OCAM sparse backbone: set indices must be [P] int64";
      const torch::Tensor features = sparse_backbone->forward(input.points, input.items);
      CAOA_CHECK(features.size(0) == input.sets)
          << "OCAM sparse backbone: a point set without points";
      last_backbone_multiply_adds = sparse_backbone->last_multiply_adds();
      return torch::relu(features);
    }
    const int64_t r = options.grid_resolution;
    CAOA_CHECK(input.grids.defined() && input.grids.dim() == 5 &&
               input.grids.size(0) == input.sets && input.grids.size(1) == 1 &&
               input.grids.size(2) == r && input.grids.size(3) == r && input.grids.size(4) == r &&
               input.grids.scalar_type() == torch::kFloat32)
        << "OCAM dense backbone: grids must be [2B, 1, " << r << ", " << r << ", " << r
        << "] float32";
    last_backbone_multiply_adds = input.sets * DenseMultiplyAdds();
    return torch::relu(backbone_fc->forward(backbone->forward(input.grids)));
  }

  // Per grid: the three convolutions (27 taps per output cell) and the linear layer.
  int64_t DenseMultiplyAdds() const {
    int64_t count = 0;
    int64_t cells = options.grid_resolution;
    int64_t in = 1, out = options.base_channels;
    for (int layer = 0; layer < 3; ++layer) {
      cells = (cells + 1) / 2;
      count += cells * cells * cells * 27 * in * out;
      in = out;
      out *= 2;
    }
    return count + backbone_fc->weight.numel();
  }

  int64_t HeadMultiplyAdds() const {
    return LinearMultiplyAdds(translation_head) + LinearMultiplyAdds(rotation_head) +
           LinearMultiplyAdds(scale_head);
  }

  // Backbone input, sem [B, S] or undefined -> normalised pose.
  PoseTensors forward(const OcamBackboneInput& input, const torch::Tensor& sem) {
    const int64_t b = input.sets / 2;
    const torch::Tensor features = Encode(input);
    std::vector<torch::Tensor> parts = {features.slice(0, 0, b), features.slice(0, b, 2 * b)};
    if (options.use_sem) parts.push_back(sem);
    const torch::Tensor joint = torch::cat(parts, 1);
    PoseTensors pose;
    pose.translation = translation_head->forward(joint);
    pose.rotation = ProjectToSO3(rotation_head->forward(joint).reshape({b, 3, 3}));
    // Clamped log-scale: a runaway step cannot overflow exp().
    pose.scale = torch::exp(scale_head->forward(joint).clamp(-5.0, 5.0));
    return pose;
  }

  OcamOptions options;
  torch::nn::Sequential backbone{nullptr}, translation_head{nullptr}, rotation_head{nullptr},
      scale_head{nullptr};
  torch::nn::Linear backbone_fc{nullptr};
  sparse::MinkowskiFcnn sparse_backbone{nullptr};
  int64_t last_backbone_multiply_adds = 0;  // Of the last Encode, all sets.
};
TORCH_MODULE(OcamNet);

// A batch in the normalised frame.
struct OcamBatch {
  OcamBackboneInput backbone;
  torch::Tensor sem;     // [B, S] (undefined without SEM)
  torch::Tensor cad;     // [B, C, 3] CAD-frame Chamfer points
  torch::Tensor object;  // [B, C, 3] normalised object Chamfer points
  std::vector<ObjectFrame> frames;
};

struct AlignmentNet::Impl {
  explicit Impl(const OcamOptions& options) : net(options) {}
  OcamNet net;
  int64_t last_batch_size = 0;  // Objects of the last PredictBatch.

  // `objects[i]` in the scan frame; Chamfer sets are only filled when `with_chamfer_sets`.
  OcamBatch Prepare(const std::vector<const Points*>& objects,
                    const std::vector<const Points*>& cads,
                    const std::vector<const std::vector<float>*>& sems, bool with_chamfer_sets,
                    uint64_t seed) const {
    const OcamOptions& o = net->options;
    const int64_t b = static_cast<int64_t>(objects.size());
    const int64_t r = o.grid_resolution;
    const bool dense = o.backbone == "dense";
    OcamBatch batch;
    batch.backbone.sets = 2 * b;
    if (dense) batch.backbone.grids = torch::empty({2 * b, 1, r, r, r});
    const VoxelGridOptions grid{o.grid_resolution, o.grid_half_extent};
    std::vector<Points> object_sets, cad_sets;
    std::vector<Points> normalised_objects;  // Sparse: the object sets for the backbone.
    for (int64_t i = 0; i < b; ++i) {
      CAOA_CHECK(objects[i] != nullptr && cads[i] != nullptr) << "OCAM input missing";
      CAOA_CHECK(!objects[i]->empty() && !cads[i]->empty()) << "OCAM input with no points";
      const ObjectFrame frame = ObjectFrame::FromPoints(*objects[i]);
      Points normalised = frame.ToFrame(*objects[i]);
      if (dense) {
        VoxelizeOccupancy(normalised, grid, batch.backbone.grids[i].data_ptr<float>());
        VoxelizeOccupancy(*cads[i], grid, batch.backbone.grids[b + i].data_ptr<float>());
      }
      batch.frames.push_back(frame);
      if (with_chamfer_sets) {
        object_sets.push_back(ResamplePoints(normalised, o.chamfer_points, MixBits(seed + 2 * i)));
        cad_sets.push_back(ResamplePoints(*cads[i], o.chamfer_points, MixBits(seed + 2 * i + 1)));
      }
      if (!dense) normalised_objects.push_back(std::move(normalised));
    }
    if (!dense) {
      // Objects then CADs, each set's points with its set index.
      std::vector<const Points*> sets;
      for (const Points& p : normalised_objects) sets.push_back(&p);
      for (int64_t i = 0; i < b; ++i) sets.push_back(cads[i]);
      int64_t total = 0;
      for (const Points* p : sets) total += static_cast<int64_t>(p->size());
      batch.backbone.points = torch::empty({total, 3});
      batch.backbone.items = torch::empty({total}, torch::kInt64);
      float* xyz = batch.backbone.points.data_ptr<float>();
      int64_t* item = batch.backbone.items.data_ptr<int64_t>();
      for (size_t s = 0; s < sets.size(); ++s) {
        for (const Vector3f& p : *sets[s]) {
          *xyz++ = p.x();
          *xyz++ = p.y();
          *xyz++ = p.z();
          *item++ = static_cast<int64_t>(s);
        }
      }
    }
    if (o.use_sem) {
      batch.sem = torch::empty({b, o.sem_dim});
      for (int64_t i = 0; i < b; ++i) {
        CAOA_CHECK(sems[i] != nullptr && sems[i]->size() == static_cast<size_t>(o.sem_dim))
            << "OCAM with SEM needs a " << o.sem_dim << "-d symmetry vector";
        std::copy(sems[i]->begin(), sems[i]->end(), batch.sem[i].data_ptr<float>());
      }
    }
    if (with_chamfer_sets) {
      batch.object = StackPoints(object_sets);
      batch.cad = StackPoints(cad_sets);
    }
    return batch;
  }
};

void OcamOptions::Check() const {
  CAOA_CHECK(backbone == "dense" || backbone == "sparse")
      << "OCAM backbone '" << backbone << "': expected dense or sparse";
  CAOA_CHECK(backbone_config == "compact" || backbone_config == "paper")
      << "OCAM backbone configuration '" << backbone_config << "': expected compact or paper";
  CAOA_CHECK(voxel_size > 0.0f && std::isfinite(voxel_size)) << "OCAM voxel size " << voxel_size;
  VoxelGridOptions{grid_resolution, grid_half_extent}.Check();
  CAOA_CHECK(base_channels >= 1 && feature_dim >= 1 && head_hidden >= 1) << "OCAM widths";
  CAOA_CHECK(!use_sem || sem_dim >= 1) << "OCAM sem_dim " << sem_dim;
  CAOA_CHECK(chamfer_points >= 1) << "OCAM chamfer_points " << chamfer_points;
}

void OcamLossOptions::Check() const {
  CAOA_CHECK(chamfer_weight >= 0 && translation_weight >= 0 && rotation_weight >= 0 &&
             scale_weight >= 0)
      << "negative OCAM loss weight";
}

void OcamExample::Check(const OcamOptions& options) const {
  CAOA_CHECK(!object.empty() && !cad.empty()) << key << ": OCAM example without points";
  CAOA_CHECK(scan_from_cad.IsFinite() && (scan_from_cad.scale.array() > 0).all())
      << key << ": OCAM target pose needs a finite, positive scale";
  CAOA_CHECK(!options.use_sem || sem_embedding.size() == static_cast<size_t>(options.sem_dim))
      << key << ": symmetry vector of size " << sem_embedding.size();
}

OcamExample MakeOcamExample(const CompletionSample& sample, Points cad_points,
                            std::vector<float> sem_embedding, bool use_complete_target) {
  OcamExample example;
  example.key = sample.sample_id;
  example.object = use_complete_target ? sample.target : sample.object;
  example.cad = std::move(cad_points);
  example.scan_from_cad = sample.scan_from_cad;
  example.symmetry = sample.symmetry;
  example.cad_center = sample.cad_center;
  example.sem_embedding = std::move(sem_embedding);
  return example;
}

AlignmentNet::AlignmentNet(const OcamOptions& options, uint64_t seed) {
  options.Check();
  torch::manual_seed(seed);
  impl_ = std::make_shared<Impl>(options);
  impl_->net->eval();
}
AlignmentNet::~AlignmentNet() = default;
AlignmentNet::AlignmentNet(const AlignmentNet&) = default;
AlignmentNet& AlignmentNet::operator=(const AlignmentNet&) = default;

AlignmentNet AlignmentNet::Load(const std::string& path) {
  AlignmentNet net(OcamOptionsFromValues(ReadCheckpointHeader(path, kOcamKind).options, path));
  LoadCheckpoint(path, kOcamKind, *net.impl_->net, nullptr);
  net.impl_->net->eval();
  return net;
}

void AlignmentNet::Save(const std::string& path) const {
  CheckpointHeader header;
  header.kind = kOcamKind;
  header.options = OcamOptionValues(options());
  SaveCheckpoint(path, header, *impl_->net, nullptr);
}

const OcamOptions& AlignmentNet::options() const { return impl_->net->options; }

int64_t AlignmentNet::NumParameters() const {
  int64_t count = 0;
  for (const torch::Tensor& p : impl_->net->parameters()) count += p.numel();
  return count;
}

int64_t AlignmentNet::LastMultiplyAddsPerObject() const {
  const OcamNetImpl& net = *impl_->net;
  if (impl_->last_batch_size == 0) return 0;
  return net.last_backbone_multiply_adds / impl_->last_batch_size + net.HeadMultiplyAdds();
}

std::vector<Pose9> AlignmentNet::PredictBatch(const std::vector<OcamInput>& inputs) const {
  if (inputs.empty()) return {};
  torch::NoGradGuard no_grad;
  impl_->net->eval();
  std::vector<const Points*> objects, cads;
  std::vector<const std::vector<float>*> sems;
  for (const OcamInput& input : inputs) {
    objects.push_back(input.object);
    cads.push_back(input.cad);
    sems.push_back(input.sem_embedding);
  }
  const OcamBatch batch = impl_->Prepare(objects, cads, sems, false, 0);
  const PoseTensors pose = impl_->net->forward(batch.backbone, batch.sem);
  impl_->last_batch_size = static_cast<int64_t>(inputs.size());
  const auto t = pose.translation.accessor<float, 2>();
  const auto s = pose.scale.accessor<float, 2>();
  const auto r = pose.rotation.accessor<float, 3>();
  std::vector<Pose9> out;
  for (size_t i = 0; i < inputs.size(); ++i) {
    Eigen::Matrix3d rotation;
    Eigen::Vector3d translation, scale;
    for (int d = 0; d < 3; ++d) {
      translation[d] = t[i][d];
      scale[d] = s[i][d];
      for (int e = 0; e < 3; ++e) rotation(d, e) = r[i][d][e];
    }
    const Pose9 normalised(translation, Eigen::Quaterniond(rotation).normalized(), scale);
    out.push_back(batch.frames[i].PoseFromFrame(normalised));
  }
  return out;
}

Pose9 AlignmentNet::Predict(const Points& object, const Points& cad,
                            const std::vector<float>& sem_embedding) const {
  return PredictBatch({OcamInput{&object, &cad, &sem_embedding}}).front();
}

OcamLossTerms ComputeOcamLoss(const Pose9& predicted_scan_from_cad, const OcamExample& example,
                              const OcamLossOptions& loss, int chamfer_points) {
  loss.Check();
  CAOA_CHECK(!example.object.empty() && !example.cad.empty()) << "OCAM loss without points";
  torch::NoGradGuard no_grad;
  const ObjectFrame frame = ObjectFrame::FromPoints(example.object);
  const torch::Tensor object =
      PointsToTensor(ResamplePoints(frame.ToFrame(example.object), chamfer_points, 11))
          .unsqueeze(0);
  const torch::Tensor cad =
      PointsToTensor(ResamplePoints(example.cad, chamfer_points, 12)).unsqueeze(0);
  const LossTensors l =
      PoseLoss(PoseTensorsOf({frame.PoseToFrame(predicted_scan_from_cad)}),
               PoseTensorsOf({frame.PoseToFrame(example.scan_from_cad)}), cad, object, loss);
  return {l.total.item<double>(), l.chamfer.item<double>(), l.translation.item<double>(),
          l.rotation.item<double>(), l.scale.item<double>()};
}

void OcamTrainOptions::Check() const {
  model.Check();
  loss.Check();
  loop.Check();
}

PoseErrorSummary EvaluateOcam(const AlignmentNet& net, const std::vector<OcamExample>& examples) {
  std::vector<PoseEvalItem> items;
  constexpr size_t kBatch = 32;
  for (size_t start = 0; start < examples.size(); start += kBatch) {
    std::vector<OcamInput> inputs;
    const size_t end = std::min(examples.size(), start + kBatch);
    for (size_t i = start; i < end; ++i) {
      inputs.push_back({&examples[i].object, &examples[i].cad, &examples[i].sem_embedding});
    }
    const std::vector<Pose9> poses = net.PredictBatch(inputs);
    for (size_t i = start; i < end; ++i) {
      items.push_back({poses[i - start], examples[i].scan_from_cad, examples[i].symmetry,
                       examples[i].cad_center});
    }
  }
  return EvaluatePoses(items);
}

namespace {

// An example turned about the scan's up axis (+Z) through its object's centroid, with the target
// pose turned alike: a new heading of the same object on the same floor. (Turning about +Y, the
// CAD frame's up axis, would lay scan objects on their side.)
OcamExample RotatedExample(const OcamExample& example, double angle) {
  OcamExample out = example;
  const Vector3f pivot = Centroid(example.object);
  out.object = RotatedAboutAxis(example.object, ScanUpAxis(), angle, pivot);
  const Eigen::Quaterniond q(Eigen::AngleAxisd(angle, ScanUpAxis().cast<double>()));
  out.scan_from_cad.translation =
      q * (example.scan_from_cad.translation - pivot.cast<double>()) + pivot.cast<double>();
  out.scan_from_cad.rotation = (q * example.scan_from_cad.rotation).normalized();
  return out;
}

// Mean loss over a batch of examples (optionally rotated), with the gradient graph.
LossTensors BatchLoss(AlignmentNet::Impl& impl, const std::vector<const OcamExample*>& examples,
                      const OcamLossOptions& loss, uint64_t seed) {
  std::vector<const Points*> objects, cads;
  std::vector<const std::vector<float>*> sems;
  for (const OcamExample* e : examples) {
    objects.push_back(&e->object);
    cads.push_back(&e->cad);
    sems.push_back(&e->sem_embedding);
  }
  const OcamBatch batch = impl.Prepare(objects, cads, sems, true, seed);
  std::vector<Pose9> targets;
  for (size_t i = 0; i < examples.size(); ++i) {
    targets.push_back(batch.frames[i].PoseToFrame(examples[i]->scan_from_cad));
  }
  const PoseTensors predicted = impl.net->forward(batch.backbone, batch.sem);
  return PoseLoss(predicted, PoseTensorsOf(targets), batch.cad, batch.object, loss);
}

}  // namespace

OcamTrainResult TrainOcam(const std::vector<OcamExample>& train,
                          const std::vector<OcamExample>& validation,
                          const OcamTrainOptions& options) {
  options.Check();
  CAOA_CHECK(!train.empty()) << "OCAM training without examples";
  for (const OcamExample& e : train) e.Check(options.model);
  for (const OcamExample& e : validation) e.Check(options.model);
  OcamTrainResult result{AlignmentNet(options.model, options.loop.seed), {}, {}};
  AlignmentNet::Impl& impl = result.net.impl();
  torch::optim::AdamW optimizer(impl.net->parameters(),
                                torch::optim::AdamWOptions(options.loop.learning_rate)
                                    .weight_decay(options.loop.weight_decay));
  const size_t batch_size = options.loop.batch_size;
  TrainingHooks hooks;
  hooks.steps_per_epoch = (train.size() + batch_size - 1) / batch_size;
  hooks.train_epoch = [&](int epoch, DataParallel& parallel, Progress* progress) {
    Rng rng(DeriveSeed(options.loop.seed, "ocam_epoch", epoch));
    std::vector<size_t> order(train.size());
    for (size_t i = 0; i < order.size(); ++i) order[i] = i;
    for (size_t i = order.size(); i > 1; --i)
      std::swap(order[i - 1], order[rng.UniformInt(0, i - 1)]);
    double loss_sum = 0.0;
    for (const BatchShard& shard : parallel.Batches(order.size(), batch_size)) {
      // Every rank draws the whole global batch's rotations (the same stream as one process)
      // and keeps its part's.
      std::vector<OcamExample> augmented;
      for (size_t i = shard.begin; i < shard.end; ++i) {
        const OcamExample& e = train[order[i]];
        const bool mine = i >= shard.local_begin && i < shard.local_end;
        if (options.augment_rotation) {
          const double angle = rng.Uniform(0, 2 * M_PI);
          if (mine) augmented.push_back(RotatedExample(e, angle));
        } else if (mine) {
          augmented.push_back(e);
        }
      }
      const uint64_t batch_seed = rng.NextU64();
      std::vector<const OcamExample*> batch;
      for (const OcamExample& e : augmented) batch.push_back(&e);
      optimizer.zero_grad();
      if (!batch.empty()) {
        const LossTensors l = BatchLoss(impl, batch, options.loss, batch_seed);
        l.total.backward();
        const double value = l.total.item<double>();
        loss_sum += value * batch.size();
        progress->Advance(1, StrCat("loss ", value));
      } else {
        progress->Advance(1);
      }
      parallel.AverageGradients(*impl.net, batch.size(), shard.global_size());
      optimizer.step();
    }
    return parallel.Sum({loss_sum})[0] / train.size();
  };
  if (!validation.empty()) {
    hooks.validate = [&](EpochRecord* record) {
      double loss_sum = 0.0;
      for (size_t start = 0; start < validation.size(); start += 32) {
        std::vector<const OcamExample*> batch;
        for (size_t i = start; i < std::min(validation.size(), start + 32); ++i) {
          batch.push_back(&validation[i]);
        }
        loss_sum += BatchLoss(impl, batch, options.loss, 5).total.item<double>() * batch.size();
      }
      record->validation_loss = loss_sum / validation.size();
      const PoseErrorSummary s = EvaluateOcam(result.net, validation);
      record->metrics = {{"median_translation_m", s.translation_m.median},
                         {"median_rotation_deg", s.rotation_deg.median},
                         {"median_scale_percent", s.scale_percent.median},
                         {"share_aligned", s.share_all}};
    };
  }
  const TrainingRun run =
      NamedTrainingRun(options.loop.output_dir, "ocam", kOcamKind, OcamOptionValues(options.model));
  result.history = RunTrainingLoop(options.loop, run, *impl.net, optimizer, hooks).history;
  // Rank 0 alone evaluates (the other ranks' result has only the weights).
  if (!validation.empty() && options.loop.distributed.is_main()) {
    result.validation = EvaluateOcam(result.net, validation);
  }
  return result;
}

}  // namespace caoa
