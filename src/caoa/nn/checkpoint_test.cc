#include "caoa/nn/checkpoint.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <sstream>
#include <string>
#include <vector>

#include "caoa/nn/tensor_util.h"
#include "caoa/testing/testing.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"

namespace caoa {
namespace {

// Parameters in two children, a buffer of its own and buffers (one int64) in a child: the
// fingerprint must follow Module's order for all of them.
struct SmallNetImpl : torch::nn::Module {
  SmallNetImpl() {
    first = register_module("first", torch::nn::Linear(3, 4));
    norm = register_module("norm", torch::nn::BatchNorm1d(4));
    second = register_module("second", torch::nn::Linear(4, 2));
    grid = register_buffer("grid", torch::arange(6.0).view({3, 2}));
  }
  torch::Tensor forward(const torch::Tensor& x) { return second(norm(first(x))); }
  torch::nn::Linear first{nullptr}, second{nullptr};
  torch::nn::BatchNorm1d norm{nullptr};
  torch::Tensor grid;
};
TORCH_MODULE(SmallNet);

SmallNet MakeNet(uint64_t seed) {
  torch::manual_seed(seed);
  SmallNet net;
  net->train();
  (void)net->forward(torch::rand({5, 3}));  // Moves the running statistics off their start.
  return net;
}

CheckpointHeader ExampleHeader() {
  CheckpointHeader header;
  header.kind = "small";
  header.options.ints = {{"width", 4}, {"layers", 2}};
  header.options.doubles = {{"extent", 0.5f}};
  header.options.strings = {{"widths", "3,4,2"}};
  header.epoch = 3;
  header.seed = 7;
  header.history.columns = {"epoch", "train_loss"};
  header.history.rows = {{1, 0.5}, {2, 0.25}, {3, 0.125}};
  return header;
}

void ExpectInputErrorNaming(const std::function<void()>& call, const std::string& path,
                            const std::string& reason_part) {
  try {
    call();
    ADD_FAILURE() << path << ": no error";
  } catch (const InputError& error) {
    EXPECT_EQ(error.path(), path) << error.what();
    EXPECT_NE(error.reason().find(reason_part), std::string::npos) << error.what();
  }
}

TEST(Checkpoint, RoundTripKeepsHeaderWeightsAndOptimizer) {
  ScopedTempDir dir;
  SmallNet net = MakeNet(1);
  torch::optim::AdamW optimizer(net->parameters(), torch::optim::AdamWOptions(1e-3));
  net->forward(torch::rand({4, 3})).sum().backward();
  optimizer.step();
  const std::string path = dir.File("small.ckpt");
  SaveCheckpoint(path, ExampleHeader(), *net, &optimizer);

  const CheckpointHeader read = ReadCheckpointHeader(path, "small");
  EXPECT_EQ(read.kind, "small");
  EXPECT_EQ(read.layout, CheckpointLayout::kCurrent);
  EXPECT_EQ(read.options, ExampleHeader().options);
  EXPECT_EQ(read.epoch, 3);
  EXPECT_EQ(read.seed, std::optional<uint64_t>(7));
  EXPECT_EQ(read.history.columns, ExampleHeader().history.columns);
  EXPECT_EQ(read.history.rows, ExampleHeader().history.rows);
  EXPECT_TRUE(read.has_optimizer);

  SmallNet other = MakeNet(2);
  ASSERT_NE(ModuleFingerprint(*other), ModuleFingerprint(*net));
  torch::optim::AdamW other_optimizer(other->parameters(), torch::optim::AdamWOptions(1e-3));
  LoadCheckpoint(path, "small", *other, &other_optimizer);
  EXPECT_EQ(ModuleFingerprint(*other), ModuleFingerprint(*net));
  // The same optimizer state: one more equal step keeps the two equal.
  const auto step = [](SmallNet& module, torch::optim::Optimizer& adamw) {
    torch::manual_seed(5);
    adamw.zero_grad();
    module->forward(torch::rand({4, 3})).sum().backward();
    adamw.step();
  };
  step(net, optimizer);
  step(other, other_optimizer);
  EXPECT_EQ(ModuleFingerprint(*other), ModuleFingerprint(*net));
}

TEST(Checkpoint, WeightsInfoFingerprintIsTheModulesWithoutBuildingIt) {
  ScopedTempDir dir;
  const SmallNet net = MakeNet(3);
  CheckpointHeader header = ExampleHeader();
  header.seed.reset();
  header.history = {};
  SaveCheckpoint(dir.File("w.pt"), header, *net, nullptr);
  const WeightsInfo info = DescribeWeightsFile(dir.File("w.pt"));
  EXPECT_EQ(info.fingerprint, ModuleFingerprint(*net));
  EXPECT_EQ(info.header.kind, "small");
  EXPECT_FALSE(info.header.has_optimizer);
  EXPECT_EQ(info.num_tensors, 10);  // 6 parameters, grid and 3 BatchNorm buffers.
  const std::string text = FormatWeightsInfo(dir.File("w.pt"), info);
  EXPECT_NE(text.find("fingerprint: " + ModuleFingerprint(*net)), std::string::npos) << text;
  EXPECT_NE(text.find("options: extent=0.5 layers=2 width=4 widths=3,4,2"), std::string::npos)
      << text;
}

TEST(Checkpoint, RefusesOtherKindsMalformedFilesAndOtherOptions) {
  ScopedTempDir dir;
  const SmallNet net = MakeNet(1);
  const std::string path = dir.File("small.pt");
  CheckpointHeader header = ExampleHeader();
  SaveCheckpoint(path, header, *net, nullptr);
  ExpectInputErrorNaming([&] { ReadCheckpointHeader(path, "sem"); }, path,
                         "checkpoint of a small network, expected sem");
  // Weights only: no optimizer state to resume from.
  SmallNet copy = MakeNet(1);
  torch::optim::AdamW optimizer(copy->parameters());
  ExpectInputErrorNaming([&] { LoadCheckpoint(path, "small", *copy, &optimizer); }, path,
                         "no optimizer state");
  // Tensors of another network.
  torch::nn::Linear linear(3, 2);
  ExpectInputErrorNaming([&] { LoadCheckpoint(path, "small", *linear, nullptr); }, path,
                         "does not match the network");
  // Other options.
  NetworkOptionValues other = header.options;
  other.ints["width"] = 5;
  ExpectInputErrorNaming([&] { CheckSameOptions(path, header, other, "use another folder"); }, path,
                         "other options");
  EXPECT_NO_THROW(CheckSameOptions(path, header, header.options, ""));
  // Missing, not an archive, an archive of something else, a network file of a future format.
  ExpectInputErrorNaming([&] { ReadCheckpointHeader(dir.File("missing.pt")); },
                         dir.File("missing.pt"), "not found");
  WriteTestFile(dir.File("text.pt"), "not weights\n");
  ExpectInputErrorNaming([&] { ReadCheckpointHeader(dir.File("text.pt")); }, dir.File("text.pt"),
                         "not a LibTorch archive");
  const auto save_archive = [](const std::string& file, torch::serialize::OutputArchive* archive) {
    std::ostringstream bytes;
    archive->save_to(bytes);
    WriteFileAtomic(file, bytes.str());
  };
  torch::serialize::OutputArchive foreign;
  foreign.write("x", torch::ones({2}));
  save_archive(dir.File("foreign.pt"), &foreign);
  ExpectInputErrorNaming([&] { ReadCheckpointHeader(dir.File("foreign.pt")); },
                         dir.File("foreign.pt"), "not a caoa weights / checkpoint file");
  torch::serialize::OutputArchive future;
  future.write("caoa_network_format", c10::IValue(kNetworkFileFormat + 1));
  save_archive(dir.File("future.pt"), &future);
  ExpectInputErrorNaming([&] { ReadCheckpointHeader(dir.File("future.pt")); },
                         dir.File("future.pt"), "network file format");
}

// The layouts written before nn/checkpoint.h, as align/torch_ops.cc and capcm/ wrote them.
void SaveWithModule(const std::string& path, const char* module_key,
                    const torch::nn::Module& module, torch::optim::Optimizer* optimizer,
                    torch::serialize::OutputArchive* archive) {
  torch::serialize::OutputArchive module_archive;
  module.save(module_archive);
  archive->write(module_key, module_archive);
  if (optimizer != nullptr) {
    torch::serialize::OutputArchive optimizer_archive;
    optimizer->save(optimizer_archive);
    archive->write("optimizer", optimizer_archive);
  }
  archive->save_to(path);
}

void SaveLegacyAlign(const std::string& path, const std::string& kind,
                     const std::vector<double>& config, const torch::nn::Module& module,
                     torch::optim::Optimizer* optimizer, int epoch) {
  torch::serialize::OutputArchive archive;
  const std::vector<int64_t> kind_bytes(kind.begin(), kind.end());
  archive.write("kind", torch::tensor(kind_bytes));
  archive.write("config", torch::tensor(config, torch::kFloat64));
  archive.write("epoch", torch::tensor(static_cast<int64_t>(epoch)));
  SaveWithModule(path, "model", module, optimizer, &archive);
}

void SaveLegacyCapcm(const std::string& path, bool checkpoint, const torch::nn::Module& module,
                     torch::optim::Optimizer* optimizer) {
  torch::serialize::OutputArchive archive;
  archive.write(checkpoint ? "capcm_checkpoint_version" : "capcm_weights_version",
                c10::IValue(int64_t{1}));
  archive.write("capcm_options/decoder", c10::IValue(int64_t{1}));
  archive.write("capcm_options/object_points", c10::IValue(int64_t{256}));
  if (checkpoint) {
    archive.write("epoch", c10::IValue(int64_t{2}));
    archive.write("seed", c10::IValue(int64_t{9}));
    archive.write("history",
                  torch::tensor({1.0, 5e-4, 0.2, 68.7, 27.5, 0.3, 2.0, 5e-4, 0.1, 64.1, 27.8, 0.1},
                                torch::kDouble)
                      .view({2, 6}),
                  /*is_buffer=*/true);
  }
  SaveWithModule(path, "net", module, optimizer, &archive);
}

TEST(LegacyCheckpoint, AlignLayoutLoadsWithNamedOptions) {
  ScopedTempDir dir;
  const SmallNet net = MakeNet(4);
  const std::string sem = dir.File("sem.ckpt"), ocam = dir.File("ocam.pt"),
                    retrieval = dir.File("retrieval.pt");
  SaveLegacyAlign(sem, "sem", {0, 1024, 64, 32, 128, 4, 4, 256}, *net, nullptr, 5);
  SaveLegacyAlign(ocam, "ocam", {32, 0.6f, 16, 256, 128, 1, 256, 1024}, *net, nullptr, 0);
  SaveLegacyAlign(retrieval, "retrieval", {1024, 128, 0.07f, 3, 64, 128, 256}, *net, nullptr, 0);

  const CheckpointHeader s = ReadCheckpointHeader(sem, "sem");
  EXPECT_EQ(s.layout, CheckpointLayout::kLegacyAlign);
  EXPECT_EQ(s.epoch, 5);
  EXPECT_EQ(s.options.ToString(),
            "embedding_dim=128 feedforward_dim=256 num_heads=4 num_layers=4 num_patches=64 "
            "num_points=1024 patch_size=32 task=0");
  const CheckpointHeader o = ReadCheckpointHeader(ocam, "ocam");
  EXPECT_EQ(o.options.Int("use_sem", ocam), 1);
  EXPECT_EQ(o.options.Double("grid_half_extent", ocam), static_cast<double>(0.6f));
  const CheckpointHeader r = ReadCheckpointHeader(retrieval, "retrieval");
  EXPECT_EQ(r.options.String("widths", retrieval), "64,128,256");
  EXPECT_EQ(r.options.Double("temperature", retrieval), static_cast<double>(0.07f));

  SmallNet loaded = MakeNet(5);
  LoadCheckpoint(sem, "sem", *loaded, nullptr);
  EXPECT_EQ(ModuleFingerprint(*loaded), ModuleFingerprint(*net));
  EXPECT_EQ(DescribeWeightsFile(sem).fingerprint, ModuleFingerprint(*net));
  ExpectInputErrorNaming([&] { ReadCheckpointHeader(sem, "ocam"); }, sem,
                         "checkpoint of a sem network, expected ocam");
  const std::string bad = dir.File("bad.ckpt");
  SaveLegacyAlign(bad, "sem", {1, 2, 3}, *net, nullptr, 0);
  ExpectInputErrorNaming([&] { ReadCheckpointHeader(bad); }, bad, "bad SEM configuration");
}

TEST(LegacyCheckpoint, CapcmWeightsAndCheckpointLoad) {
  ScopedTempDir dir;
  SmallNet net = MakeNet(6);
  torch::optim::AdamW optimizer(net->parameters());
  const std::string weights = dir.File("weights.pt"), checkpoint = dir.File("checkpoint.pt");
  SaveLegacyCapcm(weights, false, *net, nullptr);
  SaveLegacyCapcm(checkpoint, true, *net, &optimizer);

  const CheckpointHeader w = ReadCheckpointHeader(weights, "capcm");
  EXPECT_EQ(w.layout, CheckpointLayout::kLegacyCapcmWeights);
  EXPECT_EQ(w.options.ToString(), "decoder=1 object_points=256");
  EXPECT_FALSE(w.has_optimizer);
  const CheckpointHeader c = ReadCheckpointHeader(checkpoint, "capcm");
  EXPECT_EQ(c.layout, CheckpointLayout::kLegacyCapcmCheckpoint);
  EXPECT_EQ(c.epoch, 2);
  EXPECT_EQ(c.seed, std::optional<uint64_t>(9));
  ASSERT_EQ(c.history.rows.size(), 2u);
  EXPECT_EQ(c.history.columns[3], "val_cd_l1_x1000");
  EXPECT_DOUBLE_EQ(c.history.rows[1][3], 64.1);

  SmallNet loaded = MakeNet(7);
  torch::optim::AdamW loaded_optimizer(loaded->parameters());
  LoadCheckpoint(checkpoint, "capcm", *loaded, &loaded_optimizer);
  EXPECT_EQ(ModuleFingerprint(*loaded), ModuleFingerprint(*net));
  EXPECT_EQ(DescribeWeightsFile(weights).fingerprint, ModuleFingerprint(*net));
  EXPECT_EQ(DescribeWeightsFile(checkpoint).fingerprint, ModuleFingerprint(*net));
}

// Every shipped file is read by one of the readers (the fingerprints of the networks built from
// them are checked in caoa_malformed_weights_test).
TEST(LegacyCheckpoint, ShippedWeightsAreDescribed) {
  const std::string models = std::string(CAOA_SOURCE_DIR) + "/models/caoa";
  if (!FileExists(models + "/sem.pt")) GTEST_SKIP() << "models/caoa not present";
  for (const std::string name :
       {"capcm.pt", "capcm_no_context.pt", "ocam.pt", "ocam_no_completion.pt",
        "ocam_no_completion_no_sem.pt", "ocam_no_sem.pt", "retrieval.pt", "sem.pt"}) {
    const WeightsInfo info = DescribeWeightsFile(models + "/" + name);
    EXPECT_EQ(info.header.kind, name.substr(0, name.find_first_of("_.")));
    EXPECT_NE(info.header.layout, CheckpointLayout::kCurrent) << name;
    EXPECT_GT(info.num_values, 1000) << name;
  }
}

}  // namespace
}  // namespace caoa
