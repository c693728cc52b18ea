// The CAD pool index (`caoa library index`): a library of five procedural meshes indexed with the
// shipped weights; the indexed samples equal the library's own, an aligner reads its embeddings
// without re-embedding, a changed mesh is detected, and a corrupt index falls back with a warning.
#include "caoa/pipeline/cad_pool_index.h"

#include <gtest/gtest.h>

#include <fstream>

#include "caoa/geometry/primitives.h"
#include "caoa/io/obj.h"
#include "caoa/pipeline/aligner.h"
#include "caoa/pipeline/cad_pool.h"
#include "caoa/pipeline/shipped_models.h"
#include "caoa/testing/testing.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"

namespace caoa {
namespace {

// Five models in the ShapeNet layout (no caoa_library.json: listed from the folders).
std::string MakeLibrary(const ScopedTempDir& dir) {
  const std::string root = dir.File("library");
  const char* ids[] = {"aaaa0000000000000000000000000001", "aaaa0000000000000000000000000002",
                       "aaaa0000000000000000000000000003", "aaaa0000000000000000000000000004",
                       "aaaa0000000000000000000000000005"};
  for (int i = 0; i < 5; ++i) {
    const std::string synset = i < 3 ? "03001627" : "04379243";
    TriangleMesh mesh =
        MakeBox(Vector3f(-0.3f, -0.4f, -0.2f - 0.05f * i), Vector3f(0.3f, 0.4f + 0.1f * i, 0.2f));
    mesh.Append(MakeCylinderY(Vector3f(0.1f * i, -0.5f, 0.0f), 0.05f, 0.1f, 12));
    const std::string folder = JoinPaths(JoinPaths(JoinPaths(root, synset), ids[i]), "models");
    CreateDirectories(folder);
    WriteObj(JoinPaths(folder, "model_normalized.obj"), mesh);
  }
  return root;
}

TEST(CadPoolIndex, IndexedSamplesAndEmbeddingsAreTheLibrarysOwn) {
  const ScopedTempDir dir;
  const std::string library = MakeLibrary(dir);
  CadPool plain(library);  // Before the index: samples from the meshes.
  EXPECT_EQ(plain.index_info(), nullptr);
  const std::vector<std::string> keys = plain.KeysOfSynsets({"*"});
  ASSERT_EQ(keys.size(), 5u);

  CadPoolIndexOptions options;
  options.library = library;
  options.models_dir = DefaultModelsDir();
  options.num_threads = 1;
  const CadPoolIndexReport report = BuildCadPoolIndex(options);
  EXPECT_EQ(report.info.models, 5);
  EXPECT_EQ(report.unreadable, 0);
  EXPECT_TRUE(FileExists(JoinPaths(report.index_dir, "index.json")));
  EXPECT_TRUE(FileExists(JoinPaths(report.index_dir, "points_2048.bin")));

  CadPool indexed(library);
  ASSERT_NE(indexed.index_info(), nullptr);
  EXPECT_EQ(indexed.stale_index_entries(), 0);
  for (const std::string& key : keys) {
    EXPECT_EQ(indexed.MeshHash(key), plain.MeshHash(key)) << key;
    const Points* a = indexed.SurfacePoints(key, 2048);
    const Points* b = plain.SurfacePoints(key, 2048);
    ASSERT_TRUE(a != nullptr && b != nullptr);
    ASSERT_EQ(a->size(), b->size());
    for (size_t i = 0; i < a->size(); ++i) ASSERT_EQ((*a)[i], (*b)[i]) << key << " point " << i;
  }

  // An aligner on the indexed library needs no cache of its own: nothing is embedded again, so
  // nothing is written to its cache folder.
  AlignerOptions aligner_options;
  aligner_options.num_threads = 1;
  aligner_options.cache_dir = dir.File("run_cache");
  {
    SceneAligner aligner(library, DefaultModelsDir(), aligner_options);
    const CadPoolIndexInfo info = aligner.WriteLibraryIndex(dir.File("second_index"), nullptr);
    EXPECT_EQ(info.retrieval_tag, report.info.retrieval_tag);
    aligner.SaveCaches();
  }
  EXPECT_FALSE(DirectoryExists(dir.File("run_cache")));
}

TEST(CadPoolIndex, ChangedMeshesAndCorruptFilesAreDetected) {
  const ScopedTempDir dir;
  const std::string library = MakeLibrary(dir);
  CadPoolIndexOptions options;
  options.library = library;
  options.models_dir = DefaultModelsDir();
  options.num_threads = 1;
  const CadPoolIndexReport report = BuildCadPoolIndex(options);
  CadPool before(library);
  const std::string key = before.KeysOfSynsets({"*"}).front();
  const std::string old_hash = before.MeshHash(key);

  // A changed mesh file: not taken from the index.
  {
    std::ofstream out(before.Entry(key).obj_path, std::ios::app);
    out << "# changed\n";
  }
  CadPool after(library);
  ASSERT_NE(after.index_info(), nullptr);
  EXPECT_EQ(after.stale_index_entries(), 1);
  EXPECT_NE(after.MeshHash(key), old_hash);

  // A corrupt points block: the mesh is sampled instead (same points).
  const std::string points_path = JoinPaths(report.index_dir, "points_2048.bin");
  std::string bytes = ReadFileToString(points_path);
  bytes[bytes.size() - 20] ^= 0x5a;
  WriteTestFile(points_path, bytes);
  CadPool corrupt(library);
  const std::string last = corrupt.KeysOfSynsets({"*"}).back();
  const Points* points = corrupt.SurfacePoints(last, 2048);
  ASSERT_NE(points, nullptr);
  EXPECT_EQ(points->size(), 2048u);

  // A malformed index.json: the index is ignored (warned), the library still opens.
  WriteTestFile(JoinPaths(report.index_dir, "index.json"), "{\"version\": 1");
  CadPool ignored(library);
  EXPECT_EQ(ignored.index_info(), nullptr);
  // Another version: also ignored.
  WriteTestFile(JoinPaths(report.index_dir, "index.json"),
                R"({"version": 99, "models": 5, "point_counts": [2048], "retrieval_tag": "x"})");
  CadPool other_version(library);
  EXPECT_EQ(other_version.index_info(), nullptr);

  // A truncated offset table refuses to open, naming the file.
  WriteTestFile(points_path, bytes.substr(0, 30));
  EXPECT_THROW(IndexedPoints{points_path}, InputError);
}

TEST(CadPoolIndex, OptionsAreChecked) {
  CadPoolIndexOptions options;
  EXPECT_THROW(options.Check(), InputError);
  options.library = "/nonexistent/library";
  options.models_dir = DefaultModelsDir();
  EXPECT_THROW(options.Check(), InputError);
}

}  // namespace
}  // namespace caoa
