// Malformed weight files and checkpoints: every loader (CAPCM, SEM, OCAM, retrieval, the
// segmenter, and the shared checkpoint reader of the alignment networks) given a missing, empty,
// text, random-bytes, fake-zip, truncated or wrong-network file must throw caoa::InputError naming
// the file: never crash, never another exception, never succeed. The shipped weights in
// models/ provide the truncated and wrong-network cases (skipped when they are absent).
#include <gtest/gtest.h>

#include <functional>
#include <random>
#include <string>
#include <vector>

#include <torch/torch.h>

#include "caoa/align/ocam.h"
#include "caoa/align/retrieval.h"
#include "caoa/align/sem.h"
#include "caoa/align/torch_ops.h"
#include "caoa/capcm/model.h"
#include "caoa/nn/checkpoint.h"
#include "caoa/segment/segment.h"
#include "caoa/testing/testing.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"

namespace caoa {
namespace {

using LoadFunction = std::function<void(const std::string& path)>;

std::string ModelFile(const std::string& relative) {
  return std::string(CAOA_SOURCE_DIR) + "/models/" + relative;
}

void ExpectInputError(const LoadFunction& load, const std::string& path, const std::string& what) {
  try {
    load(path);
    ADD_FAILURE() << what << ": " << path << " loaded without an error";
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find(path), std::string::npos)
        << what << ": the error does not name the file: " << error.what();
  } catch (const std::exception& error) {
    ADD_FAILURE() << what << ": " << path << ": threw something else than caoa::InputError: "
                  << error.what();
  }
}

std::string RandomBytes(size_t size, uint32_t seed) {
  std::mt19937 rng(seed);
  std::string bytes(size, '\0');
  for (char& c : bytes) c = static_cast<char>(rng() & 0xff);
  return bytes;
}

struct Loader {
  std::string name;
  LoadFunction load;
  std::string own_file;    // Shipped weights of this loader (for the truncated cases).
  std::string other_file;  // Shipped weights of another loader (the wrong-archive case).
};

std::vector<Loader> Loaders() {
  // A small network for the checkpoint reader (weights + optimizer state).
  auto load_checkpoint = [](const std::string& path) {
    torch::nn::Linear module(3, 2);
    torch::optim::Adam optimizer(module->parameters());
    LoadCheckpoint(path, "", *module, &optimizer);
  };
  return {
      {"CapcmModel::Load", [](const std::string& p) { CapcmModel::Load(p); }, "caoa/capcm.pt",
       "caoa/sem.pt"},
      {"SymmetryEncoder::Load", [](const std::string& p) { SymmetryEncoder::Load(p); },
       "caoa/sem.pt", "caoa/retrieval.pt"},
      {"AlignmentNet::Load", [](const std::string& p) { AlignmentNet::Load(p); }, "caoa/ocam.pt",
       "caoa/sem.pt"},
      {"DescriptorNet::Load", [](const std::string& p) { DescriptorNet::Load(p); },
       "caoa/retrieval.pt", "caoa/capcm.pt"},
      {"ReadCheckpointHeader(sem)", [](const std::string& p) { ReadCheckpointHeader(p, "sem"); },
       "caoa/sem.pt", "caoa/ocam.pt"},
      {"LoadCheckpoint", load_checkpoint, "caoa/retrieval.pt", "caoa/capcm.pt"},
      {"InstanceSegmenter::Load", [](const std::string& p) { InstanceSegmenter::Load(p); },
       "segmenter/segmenter.json", "caoa/retrieval.pt"},
  };
}

TEST(MalformedWeights, EveryLoaderRefusesBadFilesWithAnInputError) {
  ScopedTempDir dir;
  const std::vector<std::pair<std::string, std::string>> made = {
      {"empty.pt", ""},
      {"one_byte.pt", "P"},
      {"text.pt", "these are not weights\n"},
      {"json.pt", "{\"format\": \"caoa\", \"version\": 1}\n"},
      {"random_4k.pt", RandomBytes(4096, 1)},
      {"random_1m.pt", RandomBytes(1 << 20, 2)},
      {"fake_zip.pt", std::string("PK\x03\x04", 4) + RandomBytes(2048, 3)},
      {"empty_zip.pt", std::string("PK\x05\x06", 4) + std::string(18, '\0')},
  };
  size_t tried = 0;
  for (const Loader& loader : Loaders()) {
    ExpectInputError(loader.load, dir.File("missing.pt"), loader.name + " / missing");
    ++tried;
    for (const auto& [name, bytes] : made) {
      WriteTestFile(dir.File(name), bytes);
      ExpectInputError(loader.load, dir.File(name), loader.name + " / " + name);
      ++tried;
    }
    const std::string own = ModelFile(loader.own_file);
    if (FileExists(own)) {
      const std::string bytes = ReadFileToString(own);
      for (const size_t keep : {bytes.size() / 2, bytes.size() - 100, size_t{512}}) {
        const std::string truncated = dir.File("truncated_" + std::to_string(keep) + ".pt");
        WriteTestFile(truncated, bytes.substr(0, keep));
        ExpectInputError(loader.load, truncated, loader.name + " / truncated");
        ++tried;
      }
    }
    const std::string other = ModelFile(loader.other_file);
    if (FileExists(other)) {
      ExpectInputError(loader.load, other, loader.name + " / wrong archive");
      ++tried;
    }
  }
  std::printf("[ malformed ] %zu bad weight / checkpoint files, each refused\n", tried);
  EXPECT_GE(tried, 7u * 9u);
}

// The shipped weights themselves load (so the cases above fail for the right reason).
TEST(MalformedWeights, ShippedWeightsLoad) {
  if (!FileExists(ModelFile("caoa/sem.pt"))) GTEST_SKIP() << "models/caoa not present";
  for (const Loader& loader : Loaders()) {
    if (loader.name == "LoadCheckpoint") continue;  // Needs the matching network.
    EXPECT_NO_THROW(loader.load(ModelFile(loader.own_file))) << loader.name;
  }
}

// A shipped file (legacy layout) saved again (current layout) holds the same network: equal
// fingerprints in `caoa weights-info`, and equal to the loaded network's own.
TEST(MalformedWeights, ShippedWeightsSavedAgainAreTheSameNetwork) {
  if (!FileExists(ModelFile("caoa/sem.pt"))) GTEST_SKIP() << "models/caoa not present";
  ScopedTempDir dir;
  const auto same = [&](const std::string& name, const auto& load) {
    const std::string shipped = ModelFile("caoa/" + name);
    const std::string again = dir.File(name);
    load(shipped).Save(again);
    const WeightsInfo before = DescribeWeightsFile(shipped);
    const WeightsInfo after = DescribeWeightsFile(again);
    EXPECT_EQ(after.header.layout, CheckpointLayout::kCurrent) << name;
    EXPECT_EQ(after.header.kind, before.header.kind) << name;
    EXPECT_EQ(after.header.options, before.header.options) << name;
    EXPECT_EQ(after.fingerprint, before.fingerprint) << name;
    return before.fingerprint;
  };
  const std::string sem =
      same("sem.pt", [](const std::string& p) { return SymmetryEncoder::Load(p); });
  EXPECT_EQ(sem, SymmetryEncoder::Load(ModelFile("caoa/sem.pt")).Fingerprint());
  const std::string retrieval =
      same("retrieval.pt", [](const std::string& p) { return DescriptorNet::Load(p); });
  EXPECT_EQ(retrieval, DescriptorNet::Load(ModelFile("caoa/retrieval.pt")).Fingerprint());
  same("ocam.pt", [](const std::string& p) { return AlignmentNet::Load(p); });
  same("capcm.pt", [](const std::string& p) { return CapcmModel::Load(p); });
}

}  // namespace
}  // namespace caoa
