// The .npy reader and the ScanNet labelled-point reader: round trips of arrays written here, the
// reader's refusals (the .npy corpus is in tests/malformed/npy, run by malformed_corpus_test.cc),
// and the facts of the real scene0000_01 (../shared/data/real/scannet_points; skipped when absent).
#include "caoa/io/scannet_points.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <map>

#include "caoa/io/npy.h"
#include "caoa/testing/testing.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"

namespace caoa {
namespace {

// A version 1.0 .npy file as NumPy writes it (header padded to 64 bytes, newline-terminated).
template <typename T>
void WriteNpy(const std::string& path, const std::string& descr, const std::string& shape,
              const std::vector<T>& values) {
  std::string header =
      "{'descr': '" + descr + "', 'fortran_order': False, 'shape': " + shape + ", }";
  while ((10 + header.size() + 1) % 64 != 0) header += ' ';
  header += '\n';
  std::string bytes = std::string("\x93NUMPY\x01\x00", 8);
  bytes += static_cast<char>(header.size() & 0xff);
  bytes += static_cast<char>(header.size() >> 8);
  bytes += header;
  bytes.append(reinterpret_cast<const char*>(values.data()), values.size() * sizeof(T));
  WriteTestFile(path, bytes);
}

TEST(Npy, ReadsWhatNumpyWrites) {
  const ScopedTempDir dir;
  WriteNpy<float>(dir.File("a.npy"), "<f4", "(2, 3)", {0, 1, 2, 3, 4, 5});
  const NpyArray array = ReadNpy(dir.File("a.npy"));
  EXPECT_EQ(array.descr, "<f4");
  EXPECT_EQ(array.shape, (std::vector<int64_t>{2, 3}));
  EXPECT_EQ(array.As<float>({-1, 3}), (std::vector<float>{0, 1, 2, 3, 4, 5}));
  // The wrong element type or shape names the file.
  EXPECT_THROW(array.As<double>(), InputError);
  EXPECT_THROW(array.As<float>({3, -1}), InputError);
  WriteNpy<uint32_t>(dir.File("b.npy"), "<u4", "(3,)", {7, 8, 9});
  EXPECT_EQ(ReadNpy(dir.File("b.npy")).As<uint32_t>({3}), (std::vector<uint32_t>{7, 8, 9}));
  WriteNpy<float>(dir.File("empty.npy"), "<f4", "(0, 6)", {});
  EXPECT_TRUE(ReadNpy(dir.File("empty.npy")).As<float>({0, 6}).empty());
  try {
    ReadNpy(dir.File("missing.npy"));
    FAIL();
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find("missing.npy"), std::string::npos);
  }
}

// A three-point scan in the export's layout, with one array replaced when asked.
void WriteScan(const std::string& dir, const std::string& broken = "") {
  CreateDirectories(dir);
  const std::string stem = JoinPaths(dir, Basename(dir));
  std::vector<float> vert = {0, 0, 0, 10, 20, 30, 1, 0, 0, 255, 0, 0, 0, 1, 2, 0, 0, 255};
  if (broken == "nan") vert[1] = std::nanf("");
  if (broken == "colour") vert[4] = 300;
  WriteNpy<float>(stem + "_vert_all.npy", "<f4", "(3, 6)", vert);
  if (broken == "labels_length") {
    WriteNpy<uint32_t>(stem + "_ins_label_all.npy", "<u4", "(2,)", {1, 1});
  } else {
    WriteNpy<uint32_t>(stem + "_ins_label_all.npy", "<u4", "(3,)", {1, 1, 0});
  }
  if (broken == "labels_dtype") {
    WriteNpy<float>(stem + "_sem_label_all.npy", "<f4", "(3,)", {5, 5, 0});
  } else if (broken != "no_sem") {
    WriteNpy<uint32_t>(stem + "_sem_label_all.npy", "<u4", "(3,)",
                       {broken == "class_41" ? 41u : 5u, 5, 0});
  }
  WriteNpy<double>(stem + "_bbox.npy", "<f8", "(1, 7)",
                   {0.5, 0, 0, 1, 0, 0, broken == "box_class" ? 0.0 : 5.0});
}

TEST(ScanNetPoints, ReadsTheExportAndRefusesBrokenOnes) {
  const ScopedTempDir dir;
  WriteScan(dir.File("scene4242_00"));
  const ScanNetPointCloud cloud = ReadScanNetPoints(dir.File("scene4242_00"));
  EXPECT_EQ(cloud.scene_id, "scene4242_00");
  ASSERT_EQ(cloud.positions.size(), 3u);
  EXPECT_FLOAT_EQ(cloud.positions[2].z(), 2.0f);
  EXPECT_FLOAT_EQ(cloud.colors[1].x(), 1.0f);
  EXPECT_EQ(cloud.instance, (std::vector<int>{1, 1, 0}));
  ASSERT_EQ(cloud.boxes.size(), 1u);
  EXPECT_EQ(cloud.boxes[0].nyu40, 5);
  const auto classes = cloud.InstanceClasses();
  ASSERT_EQ(classes.size(), 2u);
  EXPECT_EQ(classes[1], std::make_pair(1, 5));
  for (const char* broken :
       {"nan", "colour", "labels_length", "labels_dtype", "no_sem", "class_41", "box_class"}) {
    const std::string scan = dir.File(std::string("broken_") + broken + "/scene4343_00");
    WriteScan(scan, broken);
    try {
      ReadScanNetPoints(scan);
      ADD_FAILURE() << broken << ": read without an error";
    } catch (const InputError& error) {
      EXPECT_NE(std::string(error.what()).find("scene4343_00"), std::string::npos)
          << broken << ": " << error.what();
    }
  }
}

// The data README's facts of the real scene0000_01.
TEST(ScanNetPoints, RealScene0000_01) {
  CAOA_REQUIRE_REAL_DATA();
  const ScanNetPointCloud cloud =
      ReadScanNetPoints(JoinPaths(RealDataDir(), "scannet_points/scene0000_01"));
  ASSERT_EQ(cloud.positions.size(), 80583u);
  std::map<int, std::vector<int>> points_of;
  int unannotated = 0;
  for (size_t i = 0; i < cloud.instance.size(); ++i) {
    points_of[cloud.instance[i]].push_back(static_cast<int>(i));
    // Instance 0 is exactly class 0.
    EXPECT_EQ(cloud.instance[i] == 0, cloud.nyu40[i] == 0) << "point " << i;
    unannotated += cloud.instance[i] == 0;
  }
  EXPECT_EQ(unannotated, 3854);
  EXPECT_EQ(points_of.size(), 73u);  // 0 and 1..72, every id used.
  EXPECT_EQ(points_of.rbegin()->first, 72);
  // Each instance has one class.
  for (const auto& [id, points] : points_of) {
    for (const int p : points) ASSERT_EQ(cloud.nyu40[p], cloud.nyu40[points.front()]) << id;
  }
  // The boxes: the min/max box of each instance of the 18 detection classes, ascending id.
  const std::vector<int>& detection = ScanNetDetectionNyu40Classes();
  std::vector<int> boxed;
  for (const auto& [id, klass] : cloud.InstanceClasses()) {
    if (id > 0 && std::count(detection.begin(), detection.end(), klass)) boxed.push_back(id);
  }
  ASSERT_EQ(cloud.boxes.size(), 29u);
  ASSERT_EQ(boxed.size(), cloud.boxes.size());
  for (size_t b = 0; b < boxed.size(); ++b) {
    Aabb box;
    for (const int p : points_of[boxed[b]]) box.Extend(cloud.positions[p]);
    const Eigen::Vector3d center = box.Center().cast<double>();
    const Eigen::Vector3d size = box.Extent().cast<double>();
    EXPECT_LT((center - cloud.boxes[b].center).cwiseAbs().maxCoeff(), 1e-6) << b;
    EXPECT_LT((size - cloud.boxes[b].size).cwiseAbs().maxCoeff(), 1e-6) << b;
    EXPECT_EQ(cloud.boxes[b].nyu40, cloud.nyu40[points_of[boxed[b]].front()]);
  }
  // The floor (class 2) has median z -0.007 m, the ceiling (22) 2.53 m.
  auto median_z = [&](int klass) {
    std::vector<float> z;
    for (size_t i = 0; i < cloud.nyu40.size(); ++i) {
      if (cloud.nyu40[i] == klass) z.push_back(cloud.positions[i].z());
    }
    std::nth_element(z.begin(), z.begin() + z.size() / 2, z.end());
    return z[z.size() / 2];
  };
  EXPECT_NEAR(median_z(2), -0.007, 0.002);
  EXPECT_NEAR(median_z(22), 2.53, 0.01);
}

}  // namespace
}  // namespace caoa
