#include "caoa/nn/sparse/serialization.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <set>

#include "caoa/nn/sparse/ptv3_options.h"
#include "caoa/util/check.h"

namespace caoa {
namespace sparse {
namespace {

// Every cell of a 2^depth cube, in x-major order.
std::vector<std::array<uint32_t, 3>> Cube(int depth) {
  const uint32_t n = 1u << depth;
  std::vector<std::array<uint32_t, 3>> cells;
  for (uint32_t x = 0; x < n; ++x) {
    for (uint32_t y = 0; y < n; ++y) {
      for (uint32_t z = 0; z < n; ++z) cells.push_back({x, y, z});
    }
  }
  return cells;
}

TEST(Serialization, ZOrderAndHilbertAreBijectiveOnSmallGrids) {
  for (int depth : {1, 2, 3, 4}) {
    const uint64_t count = 1ull << (3 * depth);
    std::set<uint64_t> z_codes, h_codes;
    for (const auto& cell : Cube(depth)) {
      const uint64_t z = ZOrderEncode(cell, depth);
      const uint64_t h = HilbertEncode(cell, depth);
      ASSERT_LT(z, count);
      ASSERT_LT(h, count);
      EXPECT_EQ(ZOrderDecode(z, depth), cell);
      EXPECT_EQ(HilbertDecode(h, depth), cell);
      z_codes.insert(z);
      h_codes.insert(h);
    }
    EXPECT_EQ(z_codes.size(), count) << "depth " << depth;
    EXPECT_EQ(h_codes.size(), count) << "depth " << depth;
  }
}

TEST(Serialization, ConsecutiveHilbertCodesAreFaceNeighbours) {
  for (int depth : {1, 2, 3, 4}) {
    const uint64_t count = 1ull << (3 * depth);
    for (uint64_t code = 0; code + 1 < count; ++code) {
      const auto a = HilbertDecode(code, depth), b = HilbertDecode(code + 1, depth);
      int distance = 0;
      for (int d = 0; d < 3; ++d) distance += std::abs(int(a[d]) - int(b[d]));
      ASSERT_EQ(distance, 1) << "depth " << depth << " code " << code;
    }
  }
  // Z-order is not: it jumps between octants (from (0, 1, 1) to (1, 0, 0) at depth 1).
  EXPECT_EQ(ZOrderDecode(3, 1), (std::array<uint32_t, 3>{0, 1, 1}));
  EXPECT_EQ(ZOrderDecode(4, 1), (std::array<uint32_t, 3>{1, 0, 0}));
}

TEST(Serialization, CodesGroupBatchItemsAndTransposeSwapsXY) {
  const std::vector<Coordinate> grid = {{1, 0, 0, 0}, {0, 3, 1, 2}, {1, 2, 2, 2}, {0, 0, 0, 1}};
  for (SerializationOrder order : AllSerializationOrders()) {
    const std::vector<int64_t> rows = SerializedOrder(grid, order);
    ASSERT_EQ(rows.size(), 4u);
    EXPECT_EQ(grid[rows[0]][0], 0);
    EXPECT_EQ(grid[rows[1]][0], 0);
    EXPECT_EQ(grid[rows[2]][0], 1);
    EXPECT_EQ(grid[rows[3]][0], 1);
  }
  const std::vector<Coordinate> swapped = {{0, 1, 3, 2}};
  EXPECT_EQ(SerializationCodes({{0, 3, 1, 2}}, SerializationOrder::kZTrans),
            SerializationCodes(swapped, SerializationOrder::kZ));
  EXPECT_EQ(SerializationCodes({{0, 3, 1, 2}}, SerializationOrder::kHilbertTrans),
            SerializationCodes(swapped, SerializationOrder::kHilbert));
  EXPECT_THROW(SerializationCodes({{0, -1, 0, 0}}, SerializationOrder::kZ), Error);
}

TEST(Serialization, ShuffledOrdersAreDeterministicPerSeed) {
  const auto all = AllSerializationOrders();
  std::set<std::vector<SerializationOrder>> seen;
  for (uint64_t seed = 0; seed < 32; ++seed) {
    const auto shuffled = ShuffledOrders(all, seed);
    EXPECT_EQ(shuffled, ShuffledOrders(all, seed));
    EXPECT_EQ(std::multiset<SerializationOrder>(shuffled.begin(), shuffled.end()),
              std::multiset<SerializationOrder>(all.begin(), all.end()));
    seen.insert(shuffled);
  }
  EXPECT_GT(seen.size(), 4u);  // Different seeds give different permutations.
}

TEST(Serialization, OptionListsRoundTrip) {
  EXPECT_EQ(ParseInts(JoinInts({32, 64, 128})), (std::vector<int>{32, 64, 128}));
  EXPECT_EQ(ParseOrders(JoinOrders(AllSerializationOrders())), AllSerializationOrders());
  EXPECT_EQ(JoinOrders(AllSerializationOrders()), "z,z-trans,hilbert,hilbert-trans");
  EXPECT_THROW(ParseInts("32,x"), Error);
  EXPECT_THROW(ParseOrders("z,peano"), Error);
  PointTransformerV3Options::Paper().Check();
  PointTransformerV3Options::Compact().Check();
  PointTransformerV3Options bad = PointTransformerV3Options::Compact();
  bad.num_heads = {3, 4, 8};
  EXPECT_THROW(bad.Check(), Error);
}

}  // namespace
}  // namespace sparse
}  // namespace caoa
