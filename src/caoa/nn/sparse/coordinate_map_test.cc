#include "caoa/nn/sparse/coordinate_map.h"

#include <gtest/gtest.h>

#include <set>
#include <string>

#include "caoa/util/check.h"
#include "caoa/util/random.h"

namespace caoa {
namespace sparse {
namespace {

std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

std::vector<Coordinate> RandomCoordinates(int batch, int extent, int count, uint64_t seed) {
  Rng rng(seed);
  std::set<Coordinate> unique;
  while (static_cast<int>(unique.size()) < count) {
    unique.insert({static_cast<int32_t>(rng.UniformInt(0, batch - 1)),
                   static_cast<int32_t>(rng.UniformInt(-extent, extent)),
                   static_cast<int32_t>(rng.UniformInt(-extent, extent)),
                   static_cast<int32_t>(rng.UniformInt(-extent, extent))});
  }
  std::vector<Coordinate> out(unique.begin(), unique.end());
  // A shuffled order: maps keep the caller's row order.
  for (size_t i = out.size(); i > 1; --i)
    std::swap(out[i - 1], out[rng.UniformInt(0, static_cast<int>(i) - 1)]);
  return out;
}

TEST(SparseKey, PacksAndUnpacksTheWholeRange) {
  for (const Coordinate& c : std::vector<Coordinate>{
           {0, 0, 0, 0}, {3, -1, 2, -3}, {65535, 32767, -32768, 0}, {0, -32768, -32768, -32768}}) {
    EXPECT_EQ(UnpackKey(PackKey(c)), c);
  }
  // Keys order by batch first, then x, y, z.
  EXPECT_LT(PackKey({0, 5, 5, 5}), PackKey({1, -5, -5, -5}));
  EXPECT_LT(PackKey({0, -1, 9, 9}), PackKey({0, 0, -9, -9}));
  EXPECT_NE(ErrorOf([] { PackKey({0, 40000, 0, 0}); }).find("outside"), std::string::npos);
  EXPECT_NE(ErrorOf([] { PackKey({-1, 0, 0, 0}); }).find("batch index"), std::string::npos);
}

TEST(SparseKey, FloorToMultipleRoundsTowardsMinusInfinity) {
  EXPECT_EQ(FloorToMultiple(5, 2), 4);
  EXPECT_EQ(FloorToMultiple(4, 2), 4);
  EXPECT_EQ(FloorToMultiple(-1, 2), -2);
  EXPECT_EQ(FloorToMultiple(-2, 2), -2);
  EXPECT_EQ(FloorToMultiple(-5, 4), -8);
  EXPECT_EQ(FloorToMultiple(0, 8), 0);
}

TEST(CoordinateMap, FindsEveryRowAndRejectsDuplicates) {
  const std::vector<Coordinate> coordinates = RandomCoordinates(3, 20, 500, 1);
  const CoordinateMap map = CoordinateMap::FromCoordinates(coordinates, 1);
  ASSERT_EQ(map.size(), 500);
  EXPECT_EQ(map.batch_size(), 3);
  for (int64_t i = 0; i < map.size(); ++i) EXPECT_EQ(map.Find(coordinates[i]), i);
  EXPECT_EQ(map.Find({0, 21, 0, 0}), -1);
  EXPECT_EQ(map.Find({0, 99999, 0, 0}), -1);  // Out of the key range: absent, no throw.
  std::vector<Coordinate> twice = {{0, 1, 2, 3}, {1, 1, 2, 3}, {0, 1, 2, 3}};
  EXPECT_NE(ErrorOf([&] { CoordinateMap::FromCoordinates(twice, 1); }).find("appears twice"),
            std::string::npos);
  EXPECT_NE(ErrorOf([] {
              CoordinateMap::FromCoordinates({{0, 2, 3, 4}}, 2);
            }).find("not a multiple of its tensor stride 2"),
            std::string::npos);
}

TEST(CoordinateMap, StridedMapIsTheFlooredUniqueSetInKeyOrder) {
  const std::vector<Coordinate> coordinates = RandomCoordinates(2, 9, 300, 2);
  const CoordinateMap map = CoordinateMap::FromCoordinates(coordinates, 1);
  for (int stride : {2, 3, 4}) {
    std::set<uint64_t> expected;
    for (const Coordinate& c : coordinates) {
      expected.insert(PackKey({c[0], FloorToMultiple(c[1], stride), FloorToMultiple(c[2], stride),
                               FloorToMultiple(c[3], stride)}));
    }
    const CoordinateMap strided = map.Strided(stride);
    EXPECT_EQ(strided.tensor_stride(), stride);
    ASSERT_EQ(strided.size(), static_cast<int64_t>(expected.size()));
    int64_t row = 0;
    for (uint64_t key : expected) EXPECT_EQ(PackKey(strided.coordinates()[row++]), key);
    // Strides compose: (s then 2) == 2s.
    const CoordinateMap twice = strided.Strided(2);
    const CoordinateMap once = map.Strided(2 * stride);
    EXPECT_EQ(twice.coordinates(), once.coordinates());
  }
}

TEST(CoordinateMap, HashAndDenseIndicesAgree) {
  // Compact objects get the direct-address table, scattered coordinates the hash (kAuto).
  const std::vector<Coordinate> compact = RandomCoordinates(2, 6, 900, 5);
  const std::vector<Coordinate> scattered = RandomCoordinates(2, 3000, 300, 6);
  EXPECT_TRUE(CoordinateMap::FromCoordinates(compact, 1).has_dense_index());
  EXPECT_FALSE(CoordinateMap::FromCoordinates(scattered, 1).has_dense_index());
  for (const auto* coordinates : {&compact, &scattered}) {
    const CoordinateMap hash =
        CoordinateMap::FromCoordinates(*coordinates, 1, CoordinateIndex::kHash);
    const CoordinateMap dense = CoordinateMap::FromCoordinates(
        *coordinates, 1,
        coordinates == &compact ? CoordinateIndex::kDense : CoordinateIndex::kAuto);
    for (const Coordinate& c : *coordinates) {
      for (const Coordinate& probe :
           {c, Coordinate{c[0], c[1] + 1, c[2], c[3]}, Coordinate{c[0] + 1, c[1], c[2], c[3] - 1},
            Coordinate{c[0], c[1], c[2] - 7, c[3]}}) {
        EXPECT_EQ(hash.Find(probe), dense.Find(probe));
      }
    }
    for (int stride : {2, 3}) {
      const CoordinateMap a = hash.Strided(stride);
      const CoordinateMap b = dense.Strided(stride);
      EXPECT_EQ(a.coordinates(), b.coordinates());
      const KernelMap ka = BuildKernelMap(hash, a, 3, 1);
      const KernelMap kb = BuildKernelMap(dense, b, 3, 1);
      EXPECT_EQ(ka.begin, kb.begin);
      EXPECT_EQ(ka.in_rows, kb.in_rows);
      EXPECT_EQ(ka.out_rows, kb.out_rows);
    }
  }
}

TEST(CoordinateMap, UniqueSortsByKeyAndReturnsTheInverse) {
  for (CoordinateIndex index : {CoordinateIndex::kHash, CoordinateIndex::kDense}) {
    const std::vector<Coordinate> with_duplicates = {
        {1, 0, 0, 0}, {0, 5, -2, 1}, {1, 0, 0, 0}, {0, -3, 4, 4}, {0, 5, -2, 1}};
    std::vector<int64_t> inverse;
    const CoordinateMap map = CoordinateMap::Unique(with_duplicates, 1, &inverse, index);
    ASSERT_EQ(map.size(), 3);
    EXPECT_EQ(map.coordinates()[0], (Coordinate{0, -3, 4, 4}));
    EXPECT_EQ(map.coordinates()[1], (Coordinate{0, 5, -2, 1}));
    EXPECT_EQ(map.coordinates()[2], (Coordinate{1, 0, 0, 0}));
    EXPECT_EQ(inverse, (std::vector<int64_t>{2, 1, 2, 0, 1}));
    for (int64_t r = 0; r < map.size(); ++r) EXPECT_EQ(map.Find(map.coordinates()[r]), r);
    EXPECT_EQ(map.batch_size(), 2);
  }
}

TEST(KernelRegion, OffsetsFollowTheDenseWeightOrder) {
  const auto odd = KernelOffsets(3, 1, 1);
  ASSERT_EQ(odd.size(), 27u);
  EXPECT_EQ(odd.front(), (std::array<int32_t, 3>{-1, -1, -1}));
  EXPECT_EQ(odd[1], (std::array<int32_t, 3>{-1, -1, 0}));  // z fastest.
  EXPECT_EQ(odd[13], (std::array<int32_t, 3>{0, 0, 0}));
  EXPECT_EQ(odd.back(), (std::array<int32_t, 3>{1, 1, 1}));
  const auto even = KernelOffsets(2, 1, 4);  // At tensor stride 4.
  ASSERT_EQ(even.size(), 8u);
  EXPECT_EQ(even.front(), (std::array<int32_t, 3>{0, 0, 0}));
  EXPECT_EQ(even.back(), (std::array<int32_t, 3>{4, 4, 4}));
  EXPECT_EQ(KernelOffsets(3, 2, 1).back(), (std::array<int32_t, 3>{2, 2, 2}));
}

TEST(KernelMap, SubmanifoldPairsAreTheOccupiedNeighbours) {
  // A 3-voxel line along x and one far voxel in another batch item.
  const CoordinateMap map =
      CoordinateMap::FromCoordinates({{0, 0, 0, 0}, {0, 1, 0, 0}, {0, 2, 0, 0}, {1, 1, 0, 0}}, 1);
  const KernelMap kernel = BuildKernelMap(map, map, 3, 1);
  EXPECT_EQ(kernel.kernel_volume, 27);
  // Centre: 4 identity pairs; offset -x: 2 pairs; offset +x: 2 pairs; nothing else.
  EXPECT_EQ(kernel.num_pairs(), 8);
  EXPECT_EQ(kernel.begin[14] - kernel.begin[13], 4);
  EXPECT_TRUE(kernel.identity[13]);
  const int minus_x = 4, plus_x = 22;  // (-1, 0, 0) and (1, 0, 0) in weight order.
  ASSERT_EQ(kernel.begin[minus_x + 1] - kernel.begin[minus_x], 2);
  // Output 1 reads input 0 through -x; output 2 reads input 1.
  EXPECT_EQ(kernel.in_rows[kernel.begin[minus_x]], 0);
  EXPECT_EQ(kernel.out_rows[kernel.begin[minus_x]], 1);
  EXPECT_EQ(kernel.in_rows[kernel.begin[plus_x]], 1);
  EXPECT_EQ(kernel.out_rows[kernel.begin[plus_x]], 0);
  // The neighbour table: output 3 (alone in item 1) has only itself.
  for (int k = 0; k < 27; ++k) {
    EXPECT_EQ(kernel.neighbours[3 * 27 + k], k == 13 ? 3 : 4) << k;
  }
}

TEST(KernelMap, NoRowRepeatsWithinAnOffset) {
  const CoordinateMap map = CoordinateMap::FromCoordinates(RandomCoordinates(2, 6, 400, 3), 1);
  for (int stride : {1, 2}) {
    for (int kernel_size : {2, 3}) {
      const CoordinateMap out =
          stride == 1 ? CoordinateMap::FromCoordinates(map.coordinates(), 1) : map.Strided(stride);
      const KernelMap kernel = BuildKernelMap(map, out, kernel_size, 1);
      for (const KernelMap& m : {kernel, kernel.Transposed()}) {
        for (int k = 0; k < m.kernel_volume; ++k) {
          std::set<int64_t> ins, outs;
          for (int64_t p = m.begin[k]; p < m.begin[k + 1]; ++p) {
            EXPECT_TRUE(ins.insert(m.in_rows[p]).second);
            EXPECT_TRUE(outs.insert(m.out_rows[p]).second);
            if (p > m.begin[k]) {
              EXPECT_LT(m.out_rows[p - 1], m.out_rows[p]);
            }
          }
        }
      }
    }
  }
}

TEST(CoordinateManager, CachesKernelMapsAndReturnsToFinerStrides) {
  const std::vector<Coordinate> coordinates = RandomCoordinates(2, 12, 600, 4);
  CoordinateManager manager(CoordinateMap::FromCoordinates(coordinates, 1));
  const auto a = manager.GetKernelMap(1, 1, 3, 1);
  const auto b = manager.GetKernelMap(1, 1, 3, 1);
  EXPECT_EQ(a.get(), b.get());
  EXPECT_EQ(manager.kernel_maps_built(), 1);
  const auto down = manager.GetKernelMap(1, 2, 2, 1);
  EXPECT_TRUE(manager.HasMap(2));
  const auto up = manager.GetTransposedKernelMap(2, 1, 2, 1);
  EXPECT_EQ(manager.kernel_maps_built(), 3);
  EXPECT_EQ(up->num_outputs, static_cast<int64_t>(coordinates.size()));
  EXPECT_EQ(up->num_inputs, manager.Map(2).size());
  // Kernel 2, stride 2: every fine voxel has exactly one coarse parent.
  EXPECT_EQ(down->num_pairs(), static_cast<int64_t>(coordinates.size()));
  EXPECT_NE(
      ErrorOf([&] { manager.GetTransposedKernelMap(8, 4, 2, 1); }).find("no such coordinate map"),
      std::string::npos);
}

}  // namespace
}  // namespace sparse
}  // namespace caoa
