#include "caoa/io/obj.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "caoa/testing/testing.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"

namespace caoa {
namespace {

TEST(Obj, ParsesShapeNetStyleFaces) {
  const std::string text =
      "# test\nmtllib model_normalized.mtl\no part\ng group0\nv 0 0 0\nv 1 0 0\nv 1 1 0\n"
      "v 0 1 0\nvt 0 0\nvt 1 0\nvn 0 0 1\nusemtl mat0\ns 1\nf 1/1/1 2/2/1 3/1/1\n"
      "f -4//1 -2//1 -1//1\nf 1/1 2/2 3/1 4/2\n";
  const TriangleMesh mesh = ParseObj(text, "m.obj");
  EXPECT_EQ(mesh.NumVertices(), 4u);
  ASSERT_EQ(mesh.NumFaces(), 4u);
  EXPECT_EQ(mesh.faces[1], Vector3i(0, 2, 3));  // Relative indices.
  EXPECT_EQ(mesh.faces[3], Vector3i(0, 2, 3));  // Fan of the quad.
}

TEST(Obj, RoundTrip) {
  ScopedTempDir dir;
  TriangleMesh mesh;
  mesh.vertices = {{0, 0, 0}, {1, 0.5f, 0}, {0, 1, -0.25f}};
  mesh.faces = {{0, 1, 2}};
  WriteObj(dir.File("m.obj"), mesh);
  const TriangleMesh back = ReadObj(dir.File("m.obj"));
  EXPECT_EQ(back.vertices, mesh.vertices);
  EXPECT_EQ(back.faces, mesh.faces);
}

TEST(Obj, MalformedInputs) {
  EXPECT_THROW(ParseObj("", "e.obj"), InputError);
  EXPECT_THROW(ParseObj("v 0 0\n", "e.obj"), InputError);
  EXPECT_THROW(ParseObj("v 0 0 x\n", "e.obj"), InputError);
  EXPECT_THROW(ParseObj("v 0 0 nan\n", "e.obj"), InputError);
  EXPECT_THROW(ParseObj("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n", "e.obj"), InputError);
  EXPECT_THROW(ParseObj("v 0 0 0\nf 1 1\n", "e.obj"), InputError);
  EXPECT_THROW(ParseObj("v 0 0 0\nbogus 1\n", "e.obj"), InputError);
  try {
    ParseObj("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n", "chair.obj");
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find("chair.obj: line 4"), std::string::npos);
  }
}

// A garbage file's bytes reach the log only escaped: no control or non-ASCII byte in the message.
TEST(Obj, ErrorsEscapeNonPrintableBytes) {
  const std::string garbage =
      std::string("\x89PNG\r\n\x1a\n\x1b[2J\xff\xfe") + std::string(200, 'A');
  for (const std::string& contents : std::vector<std::string>{
           garbage, "v 0 0 \x1b[31m\xc3\xa9\n", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 \x07\x80\n"}) {
    try {
      ParseObj(contents, "garbage.obj");
      ADD_FAILURE() << "accepted";
    } catch (const InputError& error) {
      const std::string message = error.what();
      EXPECT_NE(message.find("garbage.obj"), std::string::npos) << message;
      for (char c : message) {
        const unsigned char byte = static_cast<unsigned char>(c);
        EXPECT_TRUE(byte >= 0x20 && byte < 0x7f) << "byte " << int(byte) << " in: " << message;
      }
      EXPECT_LT(message.size(), 160u) << message;
    }
  }
  try {
    ParseObj(garbage, "garbage.obj");
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find("\\x89PNG"), std::string::npos) << error.what();
  }
}

TEST(Obj, RealShapeNetModels) {
  CAOA_REQUIRE_REAL_DATA();
  const std::string root = RealDataDir() + "/shapenet";
  int models = 0;
  for (const std::string& synset : ListDirectories(root)) {
    for (const std::string& model : ListDirectories(synset)) {
      const TriangleMesh mesh = ReadObj(model + "/models/model_normalized.obj");
      mesh.Check();
      EXPECT_GT(mesh.NumFaces(), 50u);
      // ShapeNet normalised: box diagonal 1.
      EXPECT_NEAR(Aabb::FromPoints(mesh.vertices).Extent().norm(), 1.0f, 0.01f) << model;
      ++models;
    }
  }
  EXPECT_EQ(models, 6);
}

}  // namespace
}  // namespace caoa
