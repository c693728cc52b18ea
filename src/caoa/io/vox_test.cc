#include "caoa/io/vox.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>

#include "caoa/testing/testing.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"
#include "caoa/util/string.h"

namespace caoa {
namespace {

VoxGrid SmallGrid() {
  VoxGrid grid;
  grid.dims = Eigen::Vector3i(2, 3, 4);
  grid.voxel_size = 0.25f;
  grid.grid_to_world = Eigen::Matrix4f::Identity();
  grid.grid_to_world(0, 3) = -1.5f;
  grid.grid_to_world(2, 1) = 0.125f;  // Off-diagonal: catches a row / column mix-up.
  for (int i = 0; i < 24; ++i) grid.distances.push_back(0.1f * i - 1.0f);
  return grid;
}

void ExpectInputErrorNaming(const std::string& path, const std::string& reason_part) {
  try {
    ReadVox(path);
    ADD_FAILURE() << path << " read without an error";
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find(path), std::string::npos) << error.what();
    EXPECT_NE(std::string(error.what()).find(reason_part), std::string::npos) << error.what();
  }
}

TEST(Vox, WriteThenReadGivesTheSameGridWithXFastest) {
  ScopedTempDir dir;
  const VoxGrid grid = SmallGrid();
  WriteVox(dir.File("a.vox"), grid);
  EXPECT_EQ(FileSize(dir.File("a.vox")), 80u + 24u * 4u);
  const VoxGrid read = ReadVox(dir.File("a.vox"));
  EXPECT_EQ(read.dims, grid.dims);
  EXPECT_EQ(read.voxel_size, grid.voxel_size);
  EXPECT_EQ(read.grid_to_world, grid.grid_to_world);
  EXPECT_EQ(read.distances, grid.distances);
  EXPECT_TRUE(read.probabilities.empty());
  EXPECT_EQ(read.At(1, 2, 3), grid.distances[23]);
  EXPECT_EQ(read.At(1, 0, 0), grid.distances[1]);
  EXPECT_EQ(read.At(0, 1, 0), grid.distances[2]);
  EXPECT_EQ(read.At(0, 0, 1), grid.distances[6]);
  // The matrix is stored column-major: the translation comes in bytes 16 + 4 * 12.
  const std::string bytes = ReadFileToString(dir.File("a.vox"));
  float translation_x = 0.0f;
  std::memcpy(&translation_x, bytes.data() + 16 + 4 * 12, 4);
  EXPECT_EQ(translation_x, -1.5f);
}

TEST(Vox, ProbabilitiesBlockIsRead) {
  ScopedTempDir dir;
  VoxGrid grid = SmallGrid();
  grid.probabilities.assign(24, 0.5f);
  WriteVox(dir.File("p.vox"), grid);
  EXPECT_EQ(ReadVox(dir.File("p.vox")).probabilities, grid.probabilities);
}

TEST(Vox, MalformedFilesGiveInputErrorsNamingTheFile) {
  ScopedTempDir dir;
  const VoxGrid grid = SmallGrid();
  WriteVox(dir.File("good.vox"), grid);
  const std::string good = ReadFileToString(dir.File("good.vox"));

  WriteTestFile(dir.File("short.vox"), good.substr(0, 30));
  ExpectInputErrorNaming(dir.File("short.vox"), "truncated");
  WriteTestFile(dir.File("one_value_short.vox"), good.substr(0, good.size() - 4));
  ExpectInputErrorNaming(dir.File("one_value_short.vox"), "needs 176 bytes");
  WriteTestFile(dir.File("trailing.vox"), good + "x");
  ExpectInputErrorNaming(dir.File("trailing.vox"), "the file has 177");
  ExpectInputErrorNaming(dir.File("missing.vox"), "");

  auto with_float_at = [&](size_t offset, float value) {
    std::string bytes = good;
    std::memcpy(&bytes[offset], &value, 4);
    return bytes;
  };
  auto with_int_at = [&](size_t offset, int32_t value) {
    std::string bytes = good;
    std::memcpy(&bytes[offset], &value, 4);
    return bytes;
  };
  WriteTestFile(dir.File("dim_zero.vox"), with_int_at(4, 0));
  ExpectInputErrorNaming(dir.File("dim_zero.vox"), "dims[1] = 0");
  WriteTestFile(dir.File("dim_negative.vox"), with_int_at(0, -32));
  ExpectInputErrorNaming(dir.File("dim_negative.vox"), "dims[0] = -32");
  WriteTestFile(dir.File("dim_huge.vox"), with_int_at(8, 1 << 30));
  ExpectInputErrorNaming(dir.File("dim_huge.vox"), "dims[2]");
  const float nan = std::numeric_limits<float>::quiet_NaN();
  WriteTestFile(dir.File("res_nan.vox"), with_float_at(12, nan));
  ExpectInputErrorNaming(dir.File("res_nan.vox"), "voxel size");
  WriteTestFile(dir.File("res_negative.vox"), with_float_at(12, -0.1f));
  ExpectInputErrorNaming(dir.File("res_negative.vox"), "voxel size");
  WriteTestFile(dir.File("matrix_inf.vox"),
                with_float_at(16 + 4 * 5, std::numeric_limits<float>::infinity()));
  ExpectInputErrorNaming(dir.File("matrix_inf.vox"), "grid2world entry (1, 1)");
  WriteTestFile(dir.File("distance_nan.vox"), with_float_at(80 + 4 * 7, nan));
  ExpectInputErrorNaming(dir.File("distance_nan.vox"), "voxel 7 (byte 108)");
}

TEST(Vox, ModelFrameFromBoxPutsTheBoxCentreAtIndex16) {
  VoxGrid grid;
  grid.dims = Eigen::Vector3i::Constant(32);
  const Eigen::Vector3d center(0.01, -0.2, 0.05);
  const Eigen::Vector3d half(0.28, 0.42, 0.21);
  const VoxModelFrame frame = ModelFrameFromBox(grid, center, half);
  const Eigen::Matrix4d model_from_grid = frame.ModelFromGrid();
  const Eigen::Vector3d middle = (model_from_grid * Eigen::Vector4d(16, 16, 16, 1)).head<3>();
  EXPECT_LT((middle - center).norm(), 1e-12);
  // The longest half-extent (y) spans 14 voxels.
  const Eigen::Vector3d top = (model_from_grid * Eigen::Vector4d(16, 30, 16, 1)).head<3>();
  EXPECT_NEAR(top.y() - center.y(), 0.42, 1e-12);
  grid.dims = Eigen::Vector3i::Constant(64);
  EXPECT_THROW(ModelFrameFromBox(grid, center, half), Error);
  grid.dims = Eigen::Vector3i::Constant(32);
  EXPECT_THROW(ModelFrameFromBox(grid, center, Eigen::Vector3d::Zero()), Error);
}

// Every one of the pool's 3,184 files, streamed out of the tarball (tar -O, split by the sizes
// that tar -tv lists): the README's facts on the whole pool.
TEST(Vox, EveryRealPoolFileReadsWithTheDocumentedHeader) {
  CAOA_REQUIRE_REAL_DATA();
  const std::string tarball = RealDataDir() + "/scan2cad_cads/shapenet_vox32.tar.xz";
  ScopedTempDir dir;
  const CommandResult untar = RunShellCommand("tar -tvJf '" + tarball + "' > '" +
                                              dir.File("list.txt") + "' && tar -xJOf '" + tarball +
                                              "' > '" + dir.File("all.bin") + "'");
  ASSERT_EQ(untar.exit_code, 0) << untar.output;
  const std::string all = ReadFileToString(dir.File("all.bin"));
  size_t offset = 0, files = 0, negative = 0;
  float largest = 0.0f;
  std::string first_header;
  for (const std::string& line : Split(ReadFileToString(dir.File("list.txt")), '\n')) {
    const std::vector<std::string> fields = SplitWhitespace(line);
    if (fields.size() < 6 || fields[0][0] != '-') continue;  // Folders.
    const size_t size = std::stoul(fields[2]);
    const std::string name = fields.back();
    ASSERT_LE(offset + size, all.size());
    const std::string bytes = all.substr(offset, size);
    offset += size;
    const VoxGrid grid = ParseVox(bytes, name);
    ++files;
    EXPECT_EQ(size, 131152u) << name;
    EXPECT_EQ(grid.dims, Eigen::Vector3i::Constant(32)) << name;
    if (first_header.empty()) first_header = bytes.substr(0, 80);
    EXPECT_EQ(bytes.substr(0, 80), first_header) << name << ": another header";
    for (float d : grid.distances) {
      largest = std::max(largest, std::abs(d));
      negative += d < 0.0f;
    }
  }
  EXPECT_EQ(offset, all.size());
  EXPECT_EQ(files, 3184u);
  EXPECT_NEAR(largest, 1.94f, 0.005f);
  EXPECT_EQ(negative, 64767u);  // 0.062 % of the voxels (README).
  const VoxGrid grid = ParseVox(first_header + std::string(32768 * 4, '\0'), "header");
  EXPECT_NEAR(grid.voxel_size, 1.0 / 14.0, 1e-7);
  for (int axis = 0; axis < 3; ++axis) {
    EXPECT_NEAR(grid.grid_to_world(axis, axis), 1.0 / 14.0, 1e-7);
    EXPECT_NEAR(grid.grid_to_world(axis, 3), -1.0625, 1e-7);
  }
}

}  // namespace
}  // namespace caoa
