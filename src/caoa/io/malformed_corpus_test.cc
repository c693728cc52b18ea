// Runs every file of the malformed-input corpus tests/malformed/<folder>/ through its reader and
// expects caoa::InputError whose message names the file: never a crash, never another exception,
// never success. Also the inputs that are better made at test time (non-UTF-8 file names, a 1 MiB
// OBJ line) and the reader limits. The CAD library index corpus is run by
// src/caoa/sim/malformed_cad_library_test.cc (it needs caoa_sim); see docs/reliability.md.
#include <gtest/gtest.h>

#include <algorithm>
#include <functional>
#include <set>
#include <string>
#include <vector>

#include "caoa/io/instance_masks.h"
#include "caoa/io/json.h"
#include "caoa/io/npy.h"
#include "caoa/io/obj.h"
#include "caoa/io/ply.h"
#include "caoa/io/prediction_csv.h"
#include "caoa/io/scan2cad.h"
#include "caoa/io/scannet.h"
#include "caoa/io/vox.h"
#include "caoa/testing/testing.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"

namespace caoa {
namespace {

using ReadFunction = std::function<void(const std::string& path)>;

struct CorpusReader {
  std::string folder;  // Below tests/malformed/.
  ReadFunction read;
};

// The vertex count the mask corpus is read with.
constexpr size_t kMaskVertices = 4;

const std::vector<CorpusReader>& CorpusReaders() {
  static const std::vector<CorpusReader> readers = {
      {"ply", [](const std::string& p) { ReadPlyMesh(p); }},
      {"ply_point_cloud", [](const std::string& p) { ReadPlyPointCloud(p); }},
      {"obj", [](const std::string& p) { ReadObj(p); }},
      {"vox", [](const std::string& p) { ReadVox(p); }},
      {"npy", [](const std::string& p) { ReadNpy(p); }},
      {"json", [](const std::string& p) { ReadJsonFile(p); }},
      {"scan2cad_annotations", [](const std::string& p) { ReadFullAnnotations(p); }},
      {"s2c_scene", [](const std::string& p) { ReadS2cScene(p); }},
      {"cad_appearances", [](const std::string& p) { ReadCadAppearances(p); }},
      {"scannet_aggregation", [](const std::string& p) { ReadAggregation(p); }},
      {"scannet_segs", [](const std::string& p) { ReadSegmentation(p); }},
      {"scannet_meta", [](const std::string& p) { ReadSceneMeta(p); }},
      {"instance_mask_4_vertices", [](const std::string& p) { ReadInstanceMask(p, kMaskVertices); }},
      {"instance_list_4_vertices",
       [](const std::string& p) { ReadInstancePredictions(p, kMaskVertices); }},
      // Prediction CSVs read strictly (what `caoa eval --strict` refuses in a scored row) ...
      {"prediction_csv", [](const std::string& p) { ReadPredictionCsv(p); }},
      // ... and those `caoa eval` refuses even without --strict, once the row's CAD key is
      // allowed: the rows the public script stops on (too few fields, a number Python's float()
      // refuses). Rows of fewer than two fields are skipped there, as here.
      {"prediction_csv_eval",
       [](const std::string& p) {
         for (const PredictionRow& row : ReadPredictionRows(p)) {
           if (!row.header && row.num_fields >= 2) CheckPredictionRowScorable(row, false);
         }
       }},
  };
  return readers;
}

// Folders of tests/malformed/ run by other test binaries.
const std::set<std::string>& FoldersTestedElsewhere() {
  static const std::set<std::string> folders = {"cad_library_index"};
  return folders;
}

std::string CorpusDir() { return std::string(CAOA_SOURCE_DIR) + "/tests/malformed"; }

// Expects `read(path)` to throw InputError whose message contains `must_name`.
void ExpectInputError(const ReadFunction& read, const std::string& path,
                      const std::string& must_name) {
  try {
    read(path);
    ADD_FAILURE() << path << ": read without an error";
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find(must_name), std::string::npos)
        << "the error does not name " << must_name << ": " << error.what();
    EXPECT_FALSE(error.reason().empty()) << path;
  } catch (const std::exception& error) {
    ADD_FAILURE() << path << ": threw something else than caoa::InputError: " << error.what();
  }
}

TEST(MalformedCorpus, EveryFileGivesAnInputErrorNamingIt) {
  ASSERT_TRUE(DirectoryExists(CorpusDir())) << CorpusDir();
  std::set<std::string> covered = FoldersTestedElsewhere();
  size_t tried = 0;
  for (const CorpusReader& reader : CorpusReaders()) {
    const std::string dir = JoinPaths(CorpusDir(), reader.folder);
    const std::vector<std::string> files = ListFiles(dir);
    EXPECT_GE(files.size(), 4u) << dir;
    for (const std::string& file : files) {
      // A list's error may be about one of its masks, which live in the same folder.
      const bool is_list = reader.folder == "instance_list_4_vertices";
      ExpectInputError(reader.read, file, is_list ? dir : file);
      ++tried;
    }
    covered.insert(reader.folder);
  }
  for (const std::string& dir : ListDirectories(CorpusDir())) {
    EXPECT_TRUE(covered.count(Basename(dir))) << dir << " has no reader in this test";
  }
  std::printf("[ malformed ] %zu corpus files, each refused with an InputError naming it\n", tried);
  RecordProperty("malformed_corpus_files", static_cast<int>(tried));
  EXPECT_GE(tried, 150u);
}

// The corpus read again under file names that are not valid UTF-8 (made here: such names are
// awkward in git), and missing files under such names.
TEST(MalformedCorpus, NonUtf8FileNames) {
  ScopedTempDir dir;
  const std::string odd = "\xff\xfe\x80_caf\xe9";  // Latin-1 "café" after invalid bytes.
  struct Case {
    std::string corpus_file;  // Relative to tests/malformed/.
    std::string suffix;
    ReadFunction read;
  };
  const std::vector<Case> cases = {
      {"ply/truncated_binary.ply", ".ply", [](const std::string& p) { ReadPlyMesh(p); }},
      {"obj/face_past_vertices.obj", ".obj", [](const std::string& p) { ReadObj(p); }},
      {"json/truncated_object.json", ".json", [](const std::string& p) { ReadJsonFile(p); }},
      {"scan2cad_annotations/rotation_zero.json", ".json",
       [](const std::string& p) { ReadFullAnnotations(p); }},
      {"scannet_aggregation/segment_string.json", ".json",
       [](const std::string& p) { ReadAggregation(p); }},
      {"scannet_segs/index_float.json", ".json", [](const std::string& p) { ReadSegmentation(p); }},
      {"scannet_meta/depthWidth_nan.txt", ".txt", [](const std::string& p) { ReadSceneMeta(p); }},
      {"instance_mask_4_vertices/value_2.txt", ".txt",
       [](const std::string& p) { ReadInstanceMask(p, kMaskVertices); }},
      {"prediction_csv/zero_quaternion.csv", ".csv",
       [](const std::string& p) { ReadPredictionCsv(p); }},
  };
  for (const Case& c : cases) {
    const std::string path = dir.File(odd + c.suffix);
    WriteTestFile(path, ReadFileToString(JoinPaths(CorpusDir(), c.corpus_file)));
    ASSERT_TRUE(FileExists(path));
    ExpectInputError(c.read, path, path);
    const std::string missing = dir.File("missing_" + odd + c.suffix);
    ExpectInputError(c.read, missing, missing);
  }
  // A prediction list in a folder with a non-UTF-8 name naming a mask with a non-UTF-8 name.
  const std::string sub = dir.File(odd);
  WriteTestFile(JoinPaths(sub, odd + "_mask.txt"), "0\n1\n7\n0\n");
  WriteTestFile(JoinPaths(sub, "list.txt"), odd + "_mask.txt 5 0.5\n");
  ExpectInputError([](const std::string& p) { ReadInstancePredictions(p, kMaskVertices); },
                   JoinPaths(sub, "list.txt"), JoinPaths(sub, odd + "_mask.txt"));
}

TEST(MalformedCorpus, ObjLineOverTheLimit) {
  ScopedTempDir dir;
  std::string text = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf";
  while (text.size() < (1u << 20) + 100) text += " 1 2 3";
  WriteTestFile(dir.File("long.obj"), text + "\n");
  ExpectInputError([](const std::string& p) { ReadObj(p); }, dir.File("long.obj"),
                   dir.File("long.obj"));
}

// Real ScanNet and S2C-Completion files (../shared/data/real) cut short at 8 places each.
TEST(MalformedCorpus, TruncatedRealFiles) {
  CAOA_REQUIRE_REAL_DATA();
  const std::string scene = RealDataDir() + "/scannet/scene0000_00/scene0000_00";
  const std::vector<std::pair<std::string, ReadFunction>> files = {
      {scene + "_vh_clean_2.ply", [](const std::string& p) { ReadPlyMesh(p); }},
      {scene + "_vh_clean_2.labels.ply", [](const std::string& p) { ReadPlyPointCloud(p); }},
      {scene + "_vh_clean_2.0.010000.segs.json", [](const std::string& p) { ReadSegmentation(p); }},
      {scene + ".aggregation.json", [](const std::string& p) { ReadAggregation(p); }},
      {RealDataDir() + "/s2c_completion/per_scene/s2c_v2_completion_scene0000_00.json",
       [](const std::string& p) { ReadS2cScene(p); }},
  };
  ScopedTempDir dir;
  size_t tried = 0;
  for (const auto& [file, read] : files) {
    if (!FileExists(file)) continue;
    const std::string bytes = ReadFileToString(file);
    EXPECT_NO_THROW(read(file)) << file;
    for (int k = 0; k < 8; ++k) {
      // Cuts spread over the file, the first inside the header (or first JSON object).
      const size_t keep = k == 0 ? 40 : bytes.size() * k / 8 + 3;
      const std::string cut = dir.File(StrCat("cut_", tried, "_", Basename(file)));
      WriteTestFile(cut, bytes.substr(0, std::min(keep, bytes.size() - 1)));
      ExpectInputError(read, cut, cut);
      ++tried;
    }
  }
  EXPECT_GE(tried, 8u);
}

// The documented limits refuse inputs before allocating (small limits stand in for the real
// ones, which need gigabyte files).
TEST(MalformedCorpus, ReaderLimits) {
  ScopedTempDir dir;
  const std::string ply = dir.File("cloud.ply");
  WriteTestFile(ply, "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                     "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
                     "end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  EXPECT_NO_THROW(ReadPlyMesh(ply));
  PlyReadOptions options;
  options.max_element_count = 2;
  ExpectInputError([&](const std::string& p) { ReadPlyMesh(p, nullptr, options); }, ply, ply);
  options = PlyReadOptions();
  options.max_total_values = 10;  // 9 scalars + 1 list offset fit, the 3 list items do not.
  ExpectInputError([&](const std::string& p) { ReadPlyMesh(p, nullptr, options); }, ply, ply);
  options = PlyReadOptions();
  options.max_file_bytes = 64;
  ExpectInputError([&](const std::string& p) { ReadPlyMesh(p, nullptr, options); }, ply, ply);

  const std::string obj = dir.File("m.obj");
  WriteTestFile(obj, "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3 4\n");
  EXPECT_NO_THROW(ReadObj(obj));
  ObjReadOptions obj_options;
  obj_options.max_vertices = 3;
  ExpectInputError([&](const std::string& p) { ReadObj(p, obj_options); }, obj, obj);
  obj_options = ObjReadOptions();
  obj_options.max_triangles = 1;  // The quad gives two.
  ExpectInputError([&](const std::string& p) { ReadObj(p, obj_options); }, obj, obj);

  const std::string json = dir.File("a.json");
  WriteTestFile(json, "[1, 2, 3]");
  EXPECT_NO_THROW(ReadJsonFile(json));
  ExpectInputError([](const std::string& p) { ReadJsonFile(p, 8); }, json, json);
}

}  // namespace
}  // namespace caoa
