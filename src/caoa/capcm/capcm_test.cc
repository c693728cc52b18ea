#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cmath>
#include <limits>

#include "caoa/capcm/evaluate.h"
#include "caoa/capcm/model.h"
#include "caoa/capcm/model_internal.h"
#include "caoa/capcm/network.h"
#include "caoa/capcm/train.h"
#include "caoa/dataset/storage.h"
#include "caoa/geometry/chamfer.h"
#include "caoa/nn/point_ops.h"
#include "caoa/nn/runtime.h"
#include "caoa/testing/testing.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"
#include "caoa/util/progress.h"
#include "caoa/util/random.h"
#include "caoa/util/timer.h"

namespace caoa {
namespace {

class CapcmTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    ConfigureTorchThreads(0);
    Progress::SetEnabled(false);
  }
};

// Brute-force nearest neighbour in double precision.
void BruteForceNearest(const torch::Tensor& queries, const torch::Tensor& references,
                       torch::Tensor* distances, torch::Tensor* indices) {
  const torch::Tensor q = queries.to(torch::kDouble);
  const torch::Tensor r = references.to(torch::kDouble);
  const torch::Tensor all = (q.unsqueeze(2) - r.unsqueeze(1)).pow(2).sum(3);  // B x N x M
  auto [values, args] = all.min(2);
  *distances = values;
  *indices = args;
}

TEST_F(CapcmTest, NearestNeighborsMatchBruteForce) {
  torch::manual_seed(3);
  // Sizes around the kernel's chunk (256) and query block (64).
  for (const auto& [n, m] : std::vector<std::pair<int, int>>{{1, 1}, {70, 300}, {513, 257}}) {
    const torch::Tensor a = torch::randn({2, n, 3});
    const torch::Tensor b = torch::randn({2, m, 3});
    const NearestNeighborResult fast = NearestNeighbors(a, b);
    torch::Tensor distances, indices;
    BruteForceNearest(a, b, &distances, &indices);
    ASSERT_EQ(fast.squared_distances.sizes(), (std::vector<int64_t>{2, n}));
    ASSERT_EQ(fast.indices.scalar_type(), torch::kLong);
    EXPECT_TRUE(torch::allclose(fast.squared_distances.to(torch::kDouble), distances, 1e-5, 1e-6));
    // The chosen neighbour is at the minimum distance (indices may differ only on exact ties).
    const torch::Tensor chosen =
        (a.to(torch::kDouble) - GatherRows(b.to(torch::kDouble), fast.indices)).pow(2).sum(2);
    EXPECT_TRUE(torch::allclose(chosen, distances, 1e-5, 1e-6));
    EXPECT_GT(fast.indices.eq(indices).to(torch::kDouble).mean().item<double>(), 0.99);
  }
}

TEST_F(CapcmTest, KNearestAndFarthestPointSampling) {
  torch::manual_seed(4);
  const torch::Tensor points = torch::randn({2, 300, 3});
  const torch::Tensor queries = torch::randn({2, 20, 3});
  const torch::Tensor knn = KNearestIndices(queries, points, 5);
  ASSERT_EQ(knn.sizes(), (std::vector<int64_t>{2, 20, 5}));
  const torch::Tensor all = (queries.unsqueeze(2) - points.unsqueeze(1)).pow(2).sum(3);
  const torch::Tensor expected = std::get<1>(all.topk(5, 2, /*largest=*/false, /*sorted=*/true));
  EXPECT_TRUE(torch::equal(knn, expected));

  torch::Tensor candidates = torch::zeros({2, 300}, torch::kBool);
  candidates.slice(1, 100, 300).fill_(true);
  const torch::Tensor fps = FarthestPointSampleIndices(points, 50, candidates);
  ASSERT_EQ(fps.sizes(), (std::vector<int64_t>{2, 50}));
  EXPECT_EQ(fps[0][0].item<int64_t>(), 100);  // First candidate starts.
  EXPECT_TRUE((fps >= 100).all().item<bool>());
  for (int b = 0; b < 2; ++b) {
    EXPECT_EQ(std::get<0>(at::_unique(fps[b])).numel(), 50);  // Distinct while candidates last.
  }
  // The farthest point from the start is the second pick.
  const torch::Tensor from_start = (points[0] - points[0][100]).pow(2).sum(1).slice(0, 100, 300);
  EXPECT_EQ(fps[0][1].item<int64_t>(), 100 + from_start.argmax().item<int64_t>());
  // Fewer candidates than picks: the picks repeat candidates.
  torch::Tensor few = torch::zeros({2, 300}, torch::kBool);
  few.slice(1, 0, 3).fill_(true);
  EXPECT_TRUE((FarthestPointSampleIndices(points, 10, few) < 3).all().item<bool>());
  EXPECT_THROW(FarthestPointSampleIndices(points, 4, torch::zeros({2, 300}, torch::kBool)), Error);
}

Points ToPoints(const torch::Tensor& rows) {
  const torch::Tensor c = rows.to(torch::kFloat).contiguous();
  Points points(c.size(0));
  for (int64_t i = 0; i < c.size(0); ++i) {
    points[i] = Vector3f(c[i][0].item<float>(), c[i][1].item<float>(), c[i][2].item<float>());
  }
  return points;
}

TEST_F(CapcmTest, ChamferValuesFollowGeometryConventions) {
  torch::manual_seed(5);
  const torch::Tensor a = torch::rand({1, 200, 3});
  const torch::Tensor b = torch::rand({1, 300, 3}) + 0.1;
  const ChamferDistances reference = ComputeChamfer(ToPoints(a[0]), ToPoints(b[0]));
  EXPECT_NEAR(ChamferL1Loss(a, b).item<double>(), reference.l1, 1e-5);
  EXPECT_NEAR(ChamferL2Loss(a, b).item<double>(), reference.l2, 1e-5);
  EXPECT_NEAR(CdistChamferL1Loss(a, b).item<double>(), reference.l1, 1e-4);
  // Identical sets are at distance zero; batch means average the rows.
  EXPECT_NEAR(ChamferL1Loss(a, a).item<double>(), 0.0, 1e-5);
  // Row 2 of b holds exactly the points of a (some twice): distance zero both ways.
  const torch::Tensor a_as_b = torch::cat({a, a.slice(1, 0, 100)}, 1);
  const torch::Tensor pair_a = torch::cat({a, a}), pair_b = torch::cat({b, a_as_b});
  EXPECT_NEAR(ChamferL1Loss(pair_a, pair_b).item<double>(), reference.l1 / 2, 1e-5);
}

// Central finite differences of a scalar function of the point coordinates in double.
void ExpectGradientMatchesFiniteDifferences(
    const std::function<torch::Tensor(const torch::Tensor&, const torch::Tensor&)>& loss) {
  torch::manual_seed(6);
  const torch::Tensor a = torch::rand({2, 30, 3}, torch::kDouble).requires_grad_(true);
  const torch::Tensor b = torch::rand({2, 40, 3}, torch::kDouble).requires_grad_(true);
  loss(a, b).backward();
  const double step = 1e-6;
  for (const torch::Tensor& x : {a, b}) {
    const torch::Tensor analytic = x.grad().clone();
    torch::Tensor numeric = torch::zeros_like(analytic);
    torch::NoGradGuard no_grad;
    auto flat = x.view({-1});
    for (int64_t i = 0; i < flat.numel(); ++i) {
      const double original = flat[i].item<double>();
      flat[i].fill_(original + step);
      const double up = loss(a, b).item<double>();
      flat[i].fill_(original - step);
      const double down = loss(a, b).item<double>();
      flat[i].fill_(original);
      numeric.view({-1})[i].fill_((up - down) / (2 * step));
    }
    EXPECT_TRUE(torch::allclose(analytic, numeric, 1e-4, 1e-7))
        << "max error " << (analytic - numeric).abs().max().item<double>();
    EXPECT_GT(analytic.abs().sum().item<double>(), 0.0);
  }
}

TEST_F(CapcmTest, ChamferGradientsMatchFiniteDifferences) {
  ExpectGradientMatchesFiniteDifferences(
      [](const torch::Tensor& a, const torch::Tensor& b) { return ChamferL1Loss(a, b); });
  ExpectGradientMatchesFiniteDifferences(
      [](const torch::Tensor& a, const torch::Tensor& b) { return ChamferL2Loss(a, b); });
  // Only one direction used: the other's gradient is undefined in backward.
  ExpectGradientMatchesFiniteDifferences([](const torch::Tensor& a, const torch::Tensor& b) {
    return ChamferSquaredDistances(a, b).a_to_b.sum();
  });
}

double SecondsPerCall(const std::function<void()>& call, int repeats) {
  call();  // Warm-up.
  Timer timer;
  for (int i = 0; i < repeats; ++i) call();
  return timer.ElapsedSeconds() / repeats;
}

// The speed-up itself is measured by benchmarks/bench_capcm.cc (never a timed assert here): this
// test checks that the fast kernel and the cdist reference agree at the benchmark's size, in
// value and gradient, and prints the ratio it saw.
TEST_F(CapcmTest, FastChamferAgreesWithCdistAtBenchmarkSize) {
  torch::manual_seed(7);
  const torch::Tensor a = torch::rand({1, 2048, 3}).requires_grad_(true);
  const torch::Tensor b = torch::rand({1, 2048, 3}).requires_grad_(true);
  const torch::Tensor fast_loss = ChamferL1Loss(a, b);
  const auto fast_grads = torch::autograd::grad({fast_loss}, {a, b});
  const torch::Tensor cdist_loss = CdistChamferL1Loss(a, b);
  const auto cdist_grads = torch::autograd::grad({cdist_loss}, {a, b});
  EXPECT_NEAR(fast_loss.item<double>(), cdist_loss.item<double>(), 1e-5);
  for (int k = 0; k < 2; ++k) {
    const torch::Tensor difference = (fast_grads[k] - cdist_grads[k]).abs();
    std::printf("grad %d: max |fast - cdist| %.3g, mean |grad| %.3g, rows over 1e-6: %ld\n", k,
                difference.max().item<double>(), fast_grads[k].abs().mean().item<double>(),
                (difference.amax(2) > 1e-6).sum().item<long>());
    // cdist computes distances through |x|^2 + |y|^2 - 2 x.y in float, a few rows in a thousand
    // differ slightly (measured: 5 of 2,048 by up to 6e-6, where gradients average 2e-4).
    EXPECT_LT(difference.max().item<double>(), 2e-5) << k;
    EXPECT_LE((difference.amax(2) > 1e-6).sum().item<long>(), 20) << k;
  }
  const double fast = SecondsPerCall([&] { ChamferL1Loss(a, b).backward(); }, 5);
  const double cdist = SecondsPerCall([&] { CdistChamferL1Loss(a, b).backward(); }, 2);
  std::printf(
      "CD-L1 forward+backward, 2048 x 2048, %d threads: fast %.3f ms, cdist %.3f ms, "
      "speed-up %.1fx (informative; see caoa_bench_capcm)\n",
      torch::get_num_threads(), 1e3 * fast, 1e3 * cdist, cdist / fast);
}

TEST_F(CapcmTest, BoundariesRejectWrongShapesTypesAndDevices) {
  const torch::Tensor good = torch::rand({1, 10, 3});
  EXPECT_THROW(NearestNeighbors(torch::rand({10, 3}), good), Error);
  EXPECT_THROW(NearestNeighbors(torch::rand({1, 10, 4}), good), Error);
  EXPECT_THROW(NearestNeighbors(torch::randint(5, {1, 10, 3}, torch::kLong), good), Error);
  EXPECT_THROW(NearestNeighbors(good, torch::rand({2, 10, 3})), Error);
  EXPECT_THROW(NearestNeighbors(good, torch::rand({1, 10, 3}, torch::kDouble)), Error);
  EXPECT_THROW(NearestNeighbors(good, torch::rand({1, 0, 3})), Error);
  EXPECT_THROW(NearestNeighbors(torch::Tensor(), good), Error);
  EXPECT_THROW(KNearestIndices(good, good, 11), Error);
  EXPECT_THROW(ChamferL1Loss(good, torch::rand({1, 10, 2})), Error);
  EXPECT_THROW(GatherRows(good, torch::zeros({1, 4}, torch::kInt)), Error);
  try {
    NearestNeighbors(torch::rand({1, 10, 4}), good);
  } catch (const Error& error) {
    EXPECT_NE(std::string(error.what()).find("queries must be B x N x 3"), std::string::npos)
        << error.what();
  }

  CapcmNetworkOptions options;
  CapcmNet net(options);
  EXPECT_THROW(net->forward(torch::rand({1, 2048, 3})), Error);
  EXPECT_THROW(net->forward(torch::rand({1, 1000, 4})), Error);
  EXPECT_THROW(net->forward(torch::rand({1, 2048, 4}, torch::kDouble)), Error);
  EXPECT_THROW(net->forward(-torch::ones({1, 2048, 4})), Error);  // No object point.
  CapcmNetworkOptions bad = options;
  bad.upsample_factor = 0;
  EXPECT_THROW(bad.Check(), InputError);
  EXPECT_THROW(CapcmModel::Create(bad, 1), InputError);
  const CapcmModel model = CapcmModel::Create(options, 1);
  EXPECT_THROW(model.Complete({}), Error);
  EXPECT_THROW(model.Complete({Vector3f(std::nanf(""), 0, 0)}), Error);
}

// A partial sphere or box in a random place, with a floor under it as context.
CompletionSample MakeSyntheticSample(int index, const std::string& split) {
  Rng rng(DeriveSeed(11, "capcm-test-sample", index));
  CompletionSample sample;
  sample.kind = DatasetKind::kS2cCompletion;
  sample.sample_id = split + "_" + std::to_string(index);
  sample.scene_id = "scene_test";
  sample.split = split;
  const bool sphere = index % 2 == 0;
  const float size = static_cast<float>(rng.Uniform(0.3, 1.2));
  const Vector3f center(rng.Uniform(1, 4), rng.Uniform(1, 4), size);
  const auto surface_point = [&]() -> Vector3f {
    if (sphere) {
      Vector3f d(rng.Normal(), rng.Normal(), rng.Normal());
      return center + size * d.normalized();
    }
    Vector3f p(rng.Uniform(-1, 1), rng.Uniform(-1, 1), rng.Uniform(-1, 1));
    const int axis = rng.UniformInt(0, 2);
    p[axis] = rng.Bernoulli(0.5) ? 1.0f : -1.0f;
    return center + size * p;
  };
  for (int i = 0; i < 600; ++i) sample.target.push_back(surface_point());
  // The observed part: the side facing +x, as a scanner would see it.
  while (sample.object.size() < 200) {
    const Vector3f p = surface_point();
    if (p.x() > center.x() - 0.2f * size) sample.object.push_back(p);
  }
  for (int i = 0; i < 150; ++i) {
    sample.context.push_back(Vector3f(center.x() + rng.Uniform(-2, 2) * size,
                                      center.y() + rng.Uniform(-2, 2) * size, 0.0f));
  }
  return sample;
}

void WriteSyntheticDataset(const std::string& dir, int train, int test) {
  ShardWriterOptions options;
  options.dir = dir;
  options.name = "tiny";
  options.kind = DatasetKind::kS2cCompletion;
  DatasetShardWriter writer(options);
  for (int i = 0; i < train; ++i) writer.Add(MakeSyntheticSample(i, "train"));
  for (int i = 0; i < test; ++i) writer.Add(MakeSyntheticSample(1000 + i, "test"));
  writer.Commit();
}

CapcmNetworkOptions TinyNetwork() { return CapcmNetworkOptions::Tiny(); }

CapcmTrainOptions TinyTraining(const std::string& data_dir, const std::string& out_dir) {
  CapcmTrainOptions options;
  options.dataset_dir = data_dir;
  options.dataset_name = "tiny";
  options.out_dir = out_dir;
  options.network = TinyNetwork();
  options.batch_size = 4;
  options.target_points = 256;
  options.learning_rate = 2e-3;
  options.epochs = 2;
  options.seed = 5;
  return options;
}

void ExpectSameParameters(const std::string& weights_a, const std::string& weights_b) {
  const CapcmModel a = CapcmModel::Load(weights_a);
  const CapcmModel b = CapcmModel::Load(weights_b);
  const auto pa = a.impl().net->named_parameters();
  const auto pb = b.impl().net->named_parameters();
  ASSERT_EQ(pa.size(), pb.size());
  for (const auto& item : pa) {
    EXPECT_TRUE(torch::equal(item.value(), pb[item.key()])) << item.key();
  }
}

TEST_F(CapcmTest, NetworkOutputShapesForBothDecodersAndSettings) {
  for (const CapcmDecoder decoder : {CapcmDecoder::kSeedUpsample, CapcmDecoder::kPcnGlobal}) {
    for (const int context : {64, 0}) {
      CapcmNetworkOptions options = TinyNetwork();
      options.decoder = decoder;
      options.context_points = context;
      CapcmNet net(options);
      torch::Tensor inputs = torch::rand({3, options.input_points(), 4});
      inputs.select(2, 3).fill_(1.0f);
      if (context > 0) inputs.select(2, 3).slice(1, options.object_points).fill_(-1.0f);
      const CapcmOutput output = net->forward(inputs);
      EXPECT_EQ(output.coarse.sizes(), (std::vector<int64_t>{3, 64, 3}));
      EXPECT_EQ(output.fine.sizes(), (std::vector<int64_t>{3, options.output_points(), 3}));
      EXPECT_EQ(options.output_points(), 256);
      EXPECT_TRUE(torch::isfinite(output.fine).all().item<bool>());
    }
  }
  EXPECT_EQ(CapcmNetworkOptions().output_points(), 2048);
}

TEST_F(CapcmTest, CompletionIsInTheInputFrameAndSurvivesSaveLoad) {
  const CapcmModel model = CapcmModel::Create(TinyNetwork(), 9);
  const CompletionSample sample = MakeSyntheticSample(3, "test");
  const Points completed = model.Complete(sample.object, sample.context);
  ASSERT_EQ(completed.size(), 256u);
  // The network works in the object's normalised frame: moving the inputs moves the output.
  const Vector3f shift(5.0f, -2.0f, 1.0f);
  Points moved_object = sample.object, moved_context = sample.context;
  for (Vector3f& p : moved_object) p += shift;
  for (Vector3f& p : moved_context) p += shift;
  const Points moved = model.Complete(moved_object, moved_context);
  for (size_t i = 0; i < completed.size(); ++i) {
    EXPECT_LT((moved[i] - shift - completed[i]).norm(), 1e-4) << i;
  }
  // Batched and single completion agree; Save + Load reproduces the network.
  const std::vector<Points> batch =
      model.CompleteBatch({{sample.object, sample.context}, {moved_object, moved_context}});
  ASSERT_EQ(batch.size(), 2u);
  EXPECT_LT((batch[0][7] - completed[7]).norm(), 1e-5);
  ScopedTempDir dir;
  model.Save(dir.File("weights.pt"));
  const CapcmModel loaded = CapcmModel::Load(dir.File("weights.pt"));
  EXPECT_EQ(loaded.NumParameters(), model.NumParameters());
  const Points again = loaded.Complete(sample.object, sample.context);
  for (size_t i = 0; i < completed.size(); ++i) EXPECT_EQ(again[i], completed[i]);
  WriteTestFile(dir.File("bad.pt"), "not an archive");
  EXPECT_THROW(CapcmModel::Load(dir.File("bad.pt")), InputError);
  EXPECT_THROW(CapcmModel::Load(dir.File("missing.pt")), InputError);
}

// More objects than one network call takes: the chunks (run side by side with two threads) come
// back in input order, each object completed exactly as on its own, whatever the thread count.
TEST_F(CapcmTest, LargeBatchesKeepOrderAndMatchSingleCompletions) {
  const CapcmModel model = CapcmModel::Create(TinyNetwork(), 9);
  std::vector<CompletionSample> samples;
  std::vector<CompletionInput> inputs;
  for (int i = 0; i < 19; ++i) samples.push_back(MakeSyntheticSample(40 + i, "test"));
  for (const CompletionSample& sample : samples) inputs.push_back({sample.object, sample.context});
  std::vector<Points> single;
  for (const CompletionInput& input : inputs)
    single.push_back(model.Complete(input.object, input.context));
  const int threads_before = torch::get_num_threads();
  for (const int threads : {1, 2}) {
    ConfigureTorchThreads(threads);
    const std::vector<Points> batch = model.CompleteBatch(inputs);
    ASSERT_EQ(batch.size(), inputs.size());
    for (size_t i = 0; i < inputs.size(); ++i) {
      ASSERT_EQ(batch[i].size(), single[i].size());
      float worst = 0.0f;
      for (size_t j = 0; j < batch[i].size(); ++j) {
        worst = std::max(worst, (batch[i][j] - single[i][j]).norm());
      }
      EXPECT_LT(worst, 1e-4f) << "object " << i << " with " << threads << " threads";
    }
  }
  ConfigureTorchThreads(threads_before);
  EXPECT_TRUE(model.CompleteBatch({}).empty());
}

TEST_F(CapcmTest, LearningRateSchedules) {
  CapcmTrainOptions options;
  EXPECT_DOUBLE_EQ(CapcmLearningRate(options, 1), 5e-4);
  EXPECT_DOUBLE_EQ(CapcmLearningRate(options, 20), 5e-4);
  EXPECT_DOUBLE_EQ(CapcmLearningRate(options, 21), 5e-4 * 0.8);
  EXPECT_DOUBLE_EQ(CapcmLearningRate(options, 1000), 5e-6);  // The floor.
  options.schedule = LrSchedule::kCosine;
  options.epochs = 11;
  EXPECT_DOUBLE_EQ(CapcmLearningRate(options, 1), 5e-4);
  EXPECT_NEAR(CapcmLearningRate(options, 6), 0.5 * (5e-4 + 5e-6), 1e-12);
  EXPECT_DOUBLE_EQ(CapcmLearningRate(options, 11), 5e-6);
}

TEST_F(CapcmTest, SeveralDatasetsAreMixedInOneTraining) {
  ScopedTempDir data;
  WriteSyntheticDataset(data.path(), 8, 4);
  // A second, object-only dataset of another kind (as SN-Indoor beside S2C-Completion).
  ShardWriterOptions writer_options;
  writer_options.dir = data.path();
  writer_options.name = "tiny_sn";
  writer_options.kind = DatasetKind::kSnIndoor;
  DatasetShardWriter writer(writer_options);
  for (int i = 0; i < 8; ++i) {
    CompletionSample sample = MakeSyntheticSample(500 + i, "train");
    sample.kind = DatasetKind::kSnIndoor;
    sample.sample_id = "sn/" + std::to_string(i);
    sample.context.clear();
    writer.Add(sample);
  }
  writer.Commit();
  ScopedTempDir out;
  auto train = [&](const std::string& names, const std::string& run) {
    CapcmTrainOptions options = TinyTraining(data.path(), out.File(run));
    options.dataset_name = names;
    options.val_dataset_name = "tiny";
    options.epochs = 1;
    return TrainCapcm(options);
  };
  const CapcmTrainResult mixed = train("tiny,tiny_sn", "mixed");
  ASSERT_EQ(mixed.history.size(), 1u);
  EXPECT_TRUE(std::isfinite(mixed.history[0].train_loss));
  EXPECT_TRUE(std::isfinite(mixed.history[0].val_cd_l1_x1000));
  train("tiny", "alone");
  train("tiny,tiny_sn", "mixed_again");
  ExpectSameParameters(out.File("mixed/weights.pt"), out.File("mixed_again/weights.pt"));
  const CapcmModel a = CapcmModel::Load(out.File("mixed/weights.pt"));
  const CapcmModel b = CapcmModel::Load(out.File("alone/weights.pt"));
  EXPECT_FALSE(torch::equal(a.impl().net->parameters()[0], b.impl().net->parameters()[0]));
  // A dataset name that is not in the folder is named in the error.
  try {
    train("tiny,missing_set", "broken");
    ADD_FAILURE() << "expected InputError";
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find("missing_set"), std::string::npos) << error.what();
  }
}

TEST_F(CapcmTest, TinyModelTrainsResumesAndIsReproducible) {
  ScopedTempDir data;
  WriteSyntheticDataset(data.path(), 16, 4);
  ScopedTempDir out;
  // Loss falls over a few epochs.
  CapcmTrainOptions longer = TinyTraining(data.path(), out.File("long"));
  longer.epochs = 6;
  std::vector<size_t> curve_calls;  // Records handed to the curve writer after each epoch.
  longer.on_epoch_end = [&](const std::vector<EpochRecord>& h) { curve_calls.push_back(h.size()); };
  const CapcmTrainResult trained = TrainCapcm(longer);
  ASSERT_EQ(trained.history.size(), 6u);
  EXPECT_LT(trained.history.back().train_loss, 0.8 * trained.history.front().train_loss);
  EXPECT_LT(trained.history.back().val_cd_l1_x1000, trained.history.front().val_cd_l1_x1000);
  EXPECT_TRUE(std::isfinite(trained.history.back().val_cd_l2_x1000));
  EXPECT_TRUE(FileExists(out.File("long/log.csv")));
  EXPECT_EQ(curve_calls, (std::vector<size_t>{1, 2, 3, 4, 5, 6}));
  std::printf("tiny training: loss %.4f -> %.4f, val CD-L1 x1000 %.2f -> %.2f, peak RSS %lld MB\n",
              trained.history.front().train_loss, trained.history.back().train_loss,
              trained.history.front().val_cd_l1_x1000, trained.history.back().val_cd_l1_x1000,
              static_cast<long long>(trained.peak_rss_kb / 1024));

  // Two epochs at once vs one epoch, then a resume for the second: identical state.
  TrainCapcm(TinyTraining(data.path(), out.File("straight")));
  CapcmTrainOptions first = TinyTraining(data.path(), out.File("resumed"));
  first.epochs = 1;
  TrainCapcm(first);
  CapcmTrainOptions second = TinyTraining(data.path(), out.File("resumed"));
  second.resume = true;
  const CapcmTrainResult resumed = TrainCapcm(second);
  EXPECT_EQ(resumed.first_epoch_run, 2);
  ASSERT_EQ(resumed.history.size(), 2u);
  ExpectSameParameters(out.File("straight/weights.pt"), out.File("resumed/weights.pt"));
  // The same seed from scratch gives the same weights; another seed does not.
  TrainCapcm(TinyTraining(data.path(), out.File("again")));
  ExpectSameParameters(out.File("straight/weights.pt"), out.File("again/weights.pt"));
  CapcmTrainOptions other_seed = TinyTraining(data.path(), out.File("other"));
  other_seed.seed = 6;
  TrainCapcm(other_seed);
  const CapcmModel a = CapcmModel::Load(out.File("straight/weights.pt"));
  const CapcmModel b = CapcmModel::Load(out.File("other/weights.pt"));
  EXPECT_FALSE(torch::equal(a.impl().net->parameters()[0], b.impl().net->parameters()[0]));
  // Resuming a finished run rewrites weights.pt from its checkpoint (a kill between the two writes
  // of the last epoch, or a new run's weights over an old checkpoint).
  CapcmModel::Create(TinyNetwork(), 99).Save(out.File("again/weights.pt"));
  CapcmTrainOptions finished = TinyTraining(data.path(), out.File("again"));
  finished.resume = true;
  EXPECT_EQ(TrainCapcm(finished).first_epoch_run, 3);
  ExpectSameParameters(out.File("straight/weights.pt"), out.File("again/weights.pt"));
  // A checkpoint with other network options is refused.
  CapcmTrainOptions mismatch = second;
  mismatch.network.decoder_hidden = 16;
  mismatch.epochs = 3;
  EXPECT_THROW(TrainCapcm(mismatch), InputError);

  // Evaluation of the trained model: finite metrics, the first samples kept for a picture
  // (pipeline/completion_pictures.h), and better than untrained.
  const DatasetReader reader = DatasetReader::Open(data.path(), "tiny");
  CompletionEvalOptions eval;
  eval.num_pictures = 3;
  const CompletionEvalResult result =
      EvaluateCompletion(CapcmModel::Load(trained.weights_path), reader, eval);
  EXPECT_EQ(result.num_samples, 4);
  ASSERT_EQ(result.pictured_samples.size(), 3u);
  ASSERT_EQ(result.pictured_completions.size(), 3u);
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(result.pictured_samples[i].sample_id, result.sample_ids[i]);
    // The kept completion is the one that was scored.
    EXPECT_EQ(ComputeChamfer(result.pictured_completions[i], result.pictured_samples[i].target)
                  .ReportedL1(),
              result.cd_l1_x1000[i]);
  }
  const CompletionEvalResult untrained =
      EvaluateCompletion(CapcmModel::Create(TinyNetwork(), 5), reader, CompletionEvalOptions{});
  EXPECT_TRUE(untrained.pictured_samples.empty());  // num_pictures is 0 by default.
  EXPECT_LT(result.mean_cd_l1_x1000, untrained.mean_cd_l1_x1000);
  EXPECT_GT(result.mean_cd_l2_x1000, 0.0);
  CompletionEvalOptions empty_split;
  empty_split.split = "validation";
  EXPECT_THROW(EvaluateCompletion(CapcmModel::Create(TinyNetwork(), 5), reader, empty_split),
               InputError);
}

// ODGNet (`--architecture odgnet`).

torch::Tensor FlaggedInputs(const CapcmNetworkOptions& options, int batch) {
  torch::Tensor inputs = torch::rand({batch, options.input_points(), 4});
  inputs.select(2, 3).fill_(1.0f);
  if (options.context_points > 0) inputs.select(2, 3).slice(1, options.object_points).fill_(-1.0f);
  return inputs;
}

TEST_F(CapcmTest, OdgnetOutputShapesForTinyCompactAndPaperConfigurations) {
  for (const int context : {64, 0}) {
    CapcmNetworkOptions options = CapcmNetworkOptions::TinyOdgnet();
    options.context_points = context;
    CapcmNet net(options);
    const CapcmOutput output = net->forward(FlaggedInputs(options, 3));
    EXPECT_EQ(output.coarse.sizes(), (std::vector<int64_t>{3, 32, 3}));
    ASSERT_EQ(output.intermediate.size(), 1u);
    EXPECT_EQ(output.intermediate[0].sizes(), (std::vector<int64_t>{3, 32, 3}));
    EXPECT_EQ(output.fine.sizes(), (std::vector<int64_t>{3, 64, 3}));
    EXPECT_EQ(options.output_points(), 64);
    ASSERT_EQ(output.dictionaries.size(), 2u);
    EXPECT_EQ(output.dictionaries[0].sizes(), (std::vector<int64_t>{16, 8}));
    EXPECT_EQ(output.dictionaries[1].sizes(), (std::vector<int64_t>{16, 4}));
    EXPECT_TRUE(torch::isfinite(output.fine).all().item<bool>());
  }
  // The two named configurations at their real widths, one object each, in evaluation mode.
  torch::NoGradGuard no_grad;
  for (const char* name : {"compact", "paper"}) {
    CapcmNetworkOptions options;
    options.architecture = CapcmArchitecture::kOdgnet;
    options.odgnet = OdgnetOptionsNamed(name);
    CapcmNet net(options);
    net->eval();
    const CapcmOutput output = net->forward(FlaggedInputs(options, 1));
    const int64_t seeds = options.odgnet.num_seeds;
    EXPECT_EQ(output.coarse.sizes(), (std::vector<int64_t>{1, seeds, 3})) << name;
    EXPECT_EQ(output.fine.size(1), options.output_points()) << name;
    EXPECT_EQ(output.intermediate.size() + 1, options.odgnet.up_factors.size()) << name;
    EXPECT_TRUE(torch::isfinite(output.fine).all().item<bool>()) << name;
  }
  EXPECT_EQ(OdgnetOptions::Compact().output_points(), 2048);
  EXPECT_EQ(OdgnetOptions::Paper().output_points(), 16384);
  EXPECT_THROW(OdgnetOptionsNamed("huge"), InputError);
  CapcmNetworkOptions bad = CapcmNetworkOptions::TinyOdgnet();
  bad.odgnet.num_seeds = 40;  // Not a multiple of 16.
  EXPECT_THROW(bad.Check(), InputError);
  bad = CapcmNetworkOptions::TinyOdgnet();
  bad.odgnet.up_factors = {};
  EXPECT_THROW(bad.Check(), InputError);
}

TEST_F(CapcmTest, OrthogonalityLossIsZeroOnlyForOrthogonalAtoms) {
  torch::manual_seed(3);
  // Orthonormal columns (QR), then the same atoms scaled: the atoms are unit-normalised first.
  const torch::Tensor q = std::get<0>(torch::linalg_qr(torch::randn({16, 8})));
  EXPECT_LT(OrthogonalityLoss(q).item<double>(), 1e-10);
  EXPECT_LT(OrthogonalityLoss(q * torch::arange(1, 9).to(torch::kFloat)).item<double>(), 1e-10);
  const torch::Tensor random = torch::randn({16, 8});
  EXPECT_GT(OrthogonalityLoss(random).item<double>(), 1e-3);
  // Two equal atoms: their Gram entry is 1 instead of 0.
  torch::Tensor twins = q.clone();
  twins.select(1, 1).copy_(twins.select(1, 0));
  EXPECT_NEAR(OrthogonalityLoss(twins).item<double>(), 2.0 / 64.0, 1e-6);
  // The network's loss includes it with the given weight.
  CapcmNet net(CapcmNetworkOptions::TinyOdgnet());
  const torch::Tensor inputs = FlaggedInputs(CapcmNetworkOptions::TinyOdgnet(), 2);
  const CapcmOutput output = net->forward(inputs);
  const torch::Tensor targets = torch::rand({2, 50, 3});
  const double without = CapcmLoss(output, targets, 0.0).item<double>();
  const double with = CapcmLoss(output, targets, 1.0).item<double>();
  const double orthogonality =
      (OrthogonalityLoss(output.dictionaries[0]) + OrthogonalityLoss(output.dictionaries[1]))
          .item<double>();
  EXPECT_GT(orthogonality, 0.0);
  EXPECT_NEAR(with - without, orthogonality, 1e-5);
}

TEST_F(CapcmTest, TinyOdgnetTrainsSavesLoadsAndIsDeterministic) {
  // A few steps on one batch lower the multi-level loss.
  torch::manual_seed(4);
  CapcmNetworkOptions options = CapcmNetworkOptions::TinyOdgnet();
  CapcmModel model = CapcmModel::Create(options, 4);
  CapcmNet net = model.impl().net;
  std::vector<CompletionInput> inputs;
  std::vector<CompletionSample> samples;
  for (int i = 0; i < 4; ++i) samples.push_back(MakeSyntheticSample(70 + i, "train"));
  for (const CompletionSample& sample : samples) inputs.push_back({sample.object, sample.context});
  std::vector<Vector3f> centers;
  const torch::Tensor batch = MakeInputTensor(options, inputs, &centers);
  torch::Tensor targets = torch::empty({4, 600, 3});
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 600; ++j) {
      const Vector3f p = samples[i].target[j] - centers[i];
      for (int c = 0; c < 3; ++c) targets[i][j][c] = p[c];
    }
  }
  torch::optim::AdamW optimizer(net->parameters(), torch::optim::AdamWOptions(3e-3));
  net->train();
  double first = 0.0, last = 0.0;
  for (int step = 0; step < 25; ++step) {
    optimizer.zero_grad();
    const torch::Tensor loss = CapcmLoss(net->forward(batch), targets, 1.0);
    loss.backward();
    optimizer.step();
    (step == 0 ? first : last) = loss.item<double>();
  }
  std::printf("tiny ODGNet: loss %.4f -> %.4f in 25 steps, %lld parameters\n", first, last,
              static_cast<long long>(model.NumParameters()));
  EXPECT_LT(last, 0.8 * first);

  // Save + Load keeps the architecture and its options by name and gives the same completions.
  const CompletionSample& sample = samples[0];
  const Points completed = model.Complete(sample.object, sample.context);
  ASSERT_EQ(completed.size(), 64u);
  ScopedTempDir dir;
  model.Save(dir.File("odgnet.pt"));
  const CapcmModel loaded = CapcmModel::Load(dir.File("odgnet.pt"));
  EXPECT_EQ(loaded.options().architecture, CapcmArchitecture::kOdgnet);
  EXPECT_TRUE(SameNetworkOptions(loaded.options(), options));
  EXPECT_EQ(loaded.options().odgnet.up_factors, options.odgnet.up_factors);
  EXPECT_EQ(loaded.NumParameters(), model.NumParameters());
  const Points again = loaded.Complete(sample.object, sample.context);
  for (size_t i = 0; i < completed.size(); ++i) EXPECT_EQ(again[i], completed[i]) << i;
  // A stand-in with the same input sizes is another network.
  EXPECT_FALSE(SameNetworkOptions(CapcmNetworkOptions::Tiny(), options));

  // Equal seeds give equal networks and completions, another seed does not.
  const Points a = CapcmModel::Create(options, 8).Complete(sample.object, sample.context);
  const Points b = CapcmModel::Create(options, 8).Complete(sample.object, sample.context);
  const Points c = CapcmModel::Create(options, 9).Complete(sample.object, sample.context);
  for (size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i], b[i]) << i;
  EXPECT_GT((a[0] - c[0]).norm() + (a[5] - c[5]).norm(), 0.0f);
  // Counted work: positive, and the same for equal inputs.
  EXPECT_GT(net->MultiplyAdds(batch), 0);
  EXPECT_EQ(net->MultiplyAdds(batch), net->MultiplyAdds(batch));
}

// `caoa train capcm --architecture odgnet`: the trainer's checkpoint keeps the architecture, and
// resuming it as the stand-in is refused.
TEST_F(CapcmTest, OdgnetTrainingCheckpointsItsArchitecture) {
  ScopedTempDir data;
  WriteSyntheticDataset(data.path(), 8, 2);
  ScopedTempDir out;
  CapcmTrainOptions options = TinyTraining(data.path(), out.File("odgnet"));
  options.network = CapcmNetworkOptions::TinyOdgnet();
  options.epochs = 1;
  const CapcmTrainResult result = TrainCapcm(options);
  ASSERT_EQ(result.history.size(), 1u);
  EXPECT_TRUE(std::isfinite(result.history[0].train_loss));
  EXPECT_TRUE(std::isfinite(result.history[0].val_cd_l1_x1000));
  EXPECT_EQ(CapcmModel::Load(result.weights_path).options().architecture,
            CapcmArchitecture::kOdgnet);
  CapcmTrainOptions as_stand_in = TinyTraining(data.path(), out.File("odgnet"));
  as_stand_in.epochs = 2;
  as_stand_in.resume = true;
  EXPECT_THROW(TrainCapcm(as_stand_in), InputError);
  CapcmTrainOptions resumed = options;
  resumed.epochs = 2;
  resumed.resume = true;
  EXPECT_EQ(TrainCapcm(resumed).first_epoch_run, 2);
}

// The stand-in's files (no "architecture" option) still load as the stand-in.
TEST_F(CapcmTest, ShippedStandInWeightsLoadUnchanged) {
  const std::string path = std::string(CAOA_SOURCE_DIR) + "/models/caoa/capcm.pt";
  if (!FileExists(path)) GTEST_SKIP() << path << " not present";
  const CapcmModel model = CapcmModel::Load(path);
  EXPECT_EQ(model.options().architecture, CapcmArchitecture::kStandIn);
  EXPECT_EQ(model.options().output_points(), 2048);
}

}  // namespace
}  // namespace caoa
