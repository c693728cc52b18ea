// The weights trained on the real CAD pool (models/pool): each file is the one its manifest names
// (sha256, size), SEM loads as the binary encoder, and it classifies the 48 real ShapeNet meshes
// of ../shared/data/real (labels from the S2C annotation) as measured when it was committed.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>
#include <vector>

#include "caoa/align/sem.h"
#include "caoa/io/cad_labels.h"
#include "caoa/io/cad_library.h"
#include "caoa/io/json.h"
#include "caoa/testing/testing.h"
#include "caoa/util/file.h"
#include "caoa/util/sha256.h"

namespace caoa {
namespace {

std::string PoolModels() { return std::string(CAOA_SOURCE_DIR) + "/models/pool"; }

TEST(PoolWeights, FilesMatchTheirManifest) {
  if (!FileExists(PoolModels() + "/manifest.json")) GTEST_SKIP() << "models/pool not present";
  const Json manifest = ReadJsonFile(PoolModels() + "/manifest.json");
  ASSERT_TRUE(manifest.contains("files"));
  int checked = 0;
  for (const auto& [name, entry] : manifest["files"].items()) {
    const std::string path = PoolModels() + "/" + name;
    ASSERT_TRUE(FileExists(path)) << path;
    EXPECT_EQ(Sha256OfFile(path), entry["sha256"].get<std::string>()) << name;
    EXPECT_EQ(FileSize(path), entry["bytes"].get<uint64_t>()) << name;
    ++checked;
  }
  EXPECT_GE(checked, 1);
  const SymmetryEncoder sem = SymmetryEncoder::Load(PoolModels() + "/sem.pt");
  EXPECT_EQ(sem.options().task, SemTask::kBinary);
}

TEST(PoolWeights, SemOnTheRealShapeNetMeshes) {
  CAOA_REQUIRE_REAL_DATA();
  if (!FileExists(PoolModels() + "/sem.pt")) GTEST_SKIP() << "models/pool not present";
  const CadLabelTable labels =
      ReadCadLabels({RealDataDir() + "/s2c_completion/per_scene", RealDataDir() + "/scannet/meta"});
  std::vector<CadModel> models;
  for (const char* part : {"shapenet", "shapenet_extra"}) {
    std::vector<CadLibraryEntry> entries = ListCadLibrary(RealDataDir() + "/" + part);
    ApplyCadLabels(labels, &entries);
    for (const CadLibraryEntry& entry : entries) models.push_back(LoadCadModel(entry));
  }
  ASSERT_EQ(models.size(), 48u);
  const SymmetryEncoder sem = SymmetryEncoder::Load(PoolModels() + "/sem.pt");
  const ClassificationMetrics metrics = EvaluateSem(sem, MakeSemExamples(models, 1024, 1));
  std::printf(
      "[ pool SEM ] 48 real ShapeNet meshes (train models; trained on their isosurface "
      "meshes): accuracy %.4f, F1 %.4f\n",
      metrics.accuracy, metrics.f1);
  EXPECT_EQ(metrics.count, 48);
  // Measured with the committed weights (docs/real-cad-pool.md, "SEM on real shapes"); the
  // margin allows for other thread counts and BLAS builds, not for other weights.
  constexpr double kMeasuredAccuracy = 43.0 / 48.0;
  EXPECT_GE(metrics.accuracy, kMeasuredAccuracy - 0.03);
}

}  // namespace
}  // namespace caoa
