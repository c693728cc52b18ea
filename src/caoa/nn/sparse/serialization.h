// Serialisation of voxel coordinates by space-filling curves, Point Transformer V3's way of
// turning an unordered point set into a sequence whose neighbours are mostly neighbours in space
// (Wu et al., CVPR 2024, section 3.1): each voxel (batch, x, y, z) gets a 64-bit code
//   code = batch << (3 depth) | curve(x, y, z)
// with `depth` bits per axis, so that sorting by code groups the batch items and orders each one
// along the curve. Four curves: z-order (Morton: the bits of x, y, z interleaved), Hilbert
// (Skilling's transpose algorithm, "Programming the Hilbert curve", 2004: consecutive codes are
// always face neighbours), and their "transposed" variants, which swap x and y before encoding (so
// the curve first sweeps the other horizontal axis). Torch-free.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "caoa/nn/sparse/coordinate_map.h"

namespace caoa {
namespace sparse {

enum class SerializationOrder { kZ, kZTrans, kHilbert, kHilbertTrans };
// "z", "z-trans", "hilbert", "hilbert-trans" (PTv3's names) and back; FromName throws
// caoa::Error on an unknown name.
std::string SerializationOrderName(SerializationOrder order);
SerializationOrder SerializationOrderFromName(const std::string& name);
// The four orders in PTv3's default list.
std::vector<SerializationOrder> AllSerializationOrders();

// Codes of one cell of a 2^depth cube (x, y, z in [0, 2^depth), 1 <= depth <= 16); the decoders
// invert them.
uint64_t ZOrderEncode(const std::array<uint32_t, 3>& xyz, int depth);
std::array<uint32_t, 3> ZOrderDecode(uint64_t code, int depth);
uint64_t HilbertEncode(const std::array<uint32_t, 3>& xyz, int depth);
std::array<uint32_t, 3> HilbertDecode(uint64_t code, int depth);

// Bits per axis that hold every value of [0, max_value] (at least 1).
int SerializationDepth(uint32_t max_value);

// Codes (batch << 3 depth | curve code) of coordinates already shifted to non-negative grid cells
// (x, y, z >= 0; batch in [0, 65535]); depth = SerializationDepth of the largest x, y, z. Throws
// caoa::Error on a negative coordinate or a depth over 16.
std::vector<uint64_t> SerializationCodes(const std::vector<Coordinate>& grid,
                                         SerializationOrder order);

// The rows of `grid` sorted by their codes (stable): order[k] is the row at position k of the
// sequence. Batch items come out contiguous, in batch order.
std::vector<int64_t> SerializedOrder(const std::vector<Coordinate>& grid, SerializationOrder order);

// `orders` permuted by a seeded shuffle (PTv3's shuffle_orders: each stage's blocks cycle through
// the orders in a different sequence); the same seed always gives the same permutation.
std::vector<SerializationOrder> ShuffledOrders(std::vector<SerializationOrder> orders,
                                               uint64_t seed);

}  // namespace sparse
}  // namespace caoa
