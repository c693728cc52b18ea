#include "caoa/io/ply.h"

#include <gtest/gtest.h>

#include <map>

#include "caoa/testing/testing.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"

namespace caoa {
namespace {

TriangleMesh SmallMesh() {
  TriangleMesh mesh;
  mesh.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  mesh.faces = {{0, 1, 2}, {0, 1, 3}, {0, 2, 3}, {1, 2, 3}};
  mesh.vertex_colors = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {0.5f, 0.5f, 0.5f}};
  return mesh;
}

class PlyFormats : public ::testing::TestWithParam<PlyFormat> {};

TEST_P(PlyFormats, MeshRoundTripWithExtraProperty) {
  ScopedTempDir dir;
  const TriangleMesh mesh = SmallMesh();
  PlyWriteOptions options;
  options.format = GetParam();
  WritePlyMesh(dir.File("m.ply"), mesh, {{"label", PlyType::kUint16, {3, 5, 7, 65535}}}, options);
  VertexAttributes extra;
  const TriangleMesh back = ReadPlyMesh(dir.File("m.ply"), &extra);
  EXPECT_EQ(back.vertices, mesh.vertices);
  EXPECT_EQ(back.faces, mesh.faces);
  ASSERT_EQ(back.vertex_colors.size(), 4u);
  EXPECT_NEAR(back.vertex_colors[3].x(), 128 / 255.0f, 1e-6f);
  ASSERT_TRUE(extra.count("label"));
  EXPECT_EQ(extra["label"], (std::vector<double>{3, 5, 7, 65535}));
  EXPECT_TRUE(extra.count("alpha"));
}

INSTANTIATE_TEST_SUITE_P(AllFormats, PlyFormats,
                         ::testing::Values(PlyFormat::kAscii, PlyFormat::kBinaryLittleEndian,
                                           PlyFormat::kBinaryBigEndian));

TEST(Ply, PointCloudWithNormals) {
  ScopedTempDir dir;
  PointCloud cloud;
  cloud.points = {{1, 2, 3}, {4, 5, 6}};
  cloud.normals = {{0, 0, 1}, {0, 1, 0}};
  WritePlyPointCloud(dir.File("c.ply"), cloud);
  const PointCloud back = ReadPlyPointCloud(dir.File("c.ply"));
  EXPECT_EQ(back.points, cloud.points);
  EXPECT_EQ(back.normals, cloud.normals);
  EXPECT_FALSE(back.HasColors());
}

TEST(Ply, PolygonsAreFanTriangulated) {
  const std::string text =
      "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
      "property float z\nelement face 1\nproperty list uchar int vertex_index\nend_header\n"
      "0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n";
  const TriangleMesh mesh = PlyToMesh(ParsePly(text, "quad.ply"), "quad.ply", nullptr);
  ASSERT_EQ(mesh.faces.size(), 2u);
  EXPECT_EQ(mesh.faces[1], Vector3i(0, 2, 3));
}

std::string ErrorOf(const std::string& contents) {
  try {
    PlyToMesh(ParsePly(contents, "bad.ply"), "bad.ply", nullptr);
  } catch (const InputError& error) {
    EXPECT_EQ(error.path(), "bad.ply");
    return error.reason();
  }
  return "";
}

const char* kHeader =
    "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
    "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";

TEST(Ply, MalformedInputsGiveClearErrors) {
  EXPECT_NE(ErrorOf("").find("empty"), std::string::npos);
  EXPECT_NE(ErrorOf("plx\n").find("magic"), std::string::npos);
  EXPECT_NE(ErrorOf("ply\nformat ascii 1.0\nelement vertex 1\n").find("end_header"),
            std::string::npos);
  EXPECT_NE(ErrorOf("ply\nformat fancy 1.0\nend_header\n").find("unknown PLY format"),
            std::string::npos);
  EXPECT_NE(ErrorOf("ply\nformat ascii 1.0\nelement vertex 1\nproperty float128 x\nend_header\n")
                .find("unknown type"),
            std::string::npos);
  // Truncated ASCII data.
  EXPECT_NE(ErrorOf(std::string(kHeader) + "0 0 0\n1 0").find("ends"), std::string::npos);
  // Counts that disagree with the data (extra rows).
  EXPECT_NE(ErrorOf(std::string(kHeader) + "0 0 0\n1 0 0\n3 0 1 1\n9 9 9\n").find("disagree"),
            std::string::npos);
  // Face indexing past the vertices.
  EXPECT_NE(ErrorOf(std::string(kHeader) + "0 0 0\n1 0 0\n3 0 1 2\n").find("indexes vertex"),
            std::string::npos);
  // NaN coordinates.
  EXPECT_NE(ErrorOf(std::string(kHeader) + "nan 0 0\n1 0 0\n3 0 1 1\n").find("non-finite"),
            std::string::npos);
  // Garbage numbers.
  EXPECT_NE(ErrorOf(std::string(kHeader) + "0 zero 0\n1 0 0\n3 0 1 1\n").find("unparsable"),
            std::string::npos);
}

TEST(Ply, BinaryTruncationAndAbsurdCountsDoNotAllocate) {
  ScopedTempDir dir;
  const TriangleMesh mesh = SmallMesh();
  WritePlyMesh(dir.File("m.ply"), mesh);
  const std::string good = ReadFileToString(dir.File("m.ply"));
  // Cut in the middle of the faces.
  const std::string cut = ErrorOf(good.substr(0, good.size() - 7));
  EXPECT_TRUE(cut.find("truncated") != std::string::npos ||
              cut.find("past the end") != std::string::npos)
      << cut;
  // A header claiming four billion vertices is refused before anything is allocated.
  std::string absurd = good;
  absurd.replace(absurd.find("element vertex 4"), 16, "element vertex 4000000000");
  const std::string reason = ErrorOf(absurd);
  EXPECT_TRUE(reason.find("limit") != std::string::npos ||
              reason.find("remain") != std::string::npos)
      << reason;
  std::string many = good;
  many.replace(many.find("element vertex 4"), 16, "element vertex 40000000");
  EXPECT_NE(ErrorOf(many).find("remain"), std::string::npos);
}

TEST(Ply, MissingFileNamesPath) {
  try {
    ReadPlyMesh("/no/such/scan.ply");
    FAIL();
  } catch (const InputError& error) {
    EXPECT_EQ(error.path(), "/no/such/scan.ply");
  }
}

TEST(Ply, RealScanNetScene) {
  CAOA_REQUIRE_REAL_DATA();
  const std::string dir = RealDataDir() + "/scannet/scene0000_00/";
  const PlyData ply = ReadPly(dir + "scene0000_00_vh_clean_2.ply");
  EXPECT_EQ(ply.format, PlyFormat::kBinaryLittleEndian);
  const TriangleMesh mesh = PlyToMesh(ply, "scene0000_00_vh_clean_2.ply", nullptr);
  EXPECT_EQ(mesh.NumVertices(), 81369u);
  EXPECT_EQ(mesh.NumFaces(), 153587u);
  ASSERT_EQ(mesh.vertex_colors.size(), mesh.NumVertices());
  mesh.Check();
  const Aabb box = Aabb::FromPoints(mesh.vertices);
  // A bedroom-sized scan in metres, Z up.
  EXPECT_GT(box.Extent().x(), 3.0f);
  EXPECT_LT(box.Extent().maxCoeff(), 15.0f);
  EXPECT_GT(box.Extent().z(), 1.5f);
  EXPECT_LT(box.Extent().z(), 4.0f);

  VertexAttributes extra;
  const TriangleMesh labelled = ReadPlyMesh(dir + "scene0000_00_vh_clean_2.labels.ply", &extra);
  EXPECT_EQ(labelled.NumVertices(), 81369u);
  ASSERT_TRUE(extra.count("label"));
  std::map<int, int> histogram;
  for (double label : extra["label"]) ++histogram[static_cast<int>(label)];
  // The labels are ScanNet label ids (scannetv2-labels.combined.tsv "id": 1 wall, 2 chair,
  // 3 floor, ... up to 1357), not NYU40 ids: this scan has ids up to 230. Walls and floor
  // dominate; 0 is unannotated.
  EXPECT_GT(histogram[1], 10000);
  EXPECT_GT(histogram[3], 8000);
  EXPECT_GT(histogram[0], 10000);
  for (const auto& [label, count] : histogram) {
    EXPECT_GE(label, 0);
    EXPECT_LE(label, 1357);
  }
}

}  // namespace
}  // namespace caoa
