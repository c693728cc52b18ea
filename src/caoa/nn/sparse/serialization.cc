#include "caoa/nn/sparse/serialization.h"

#include <algorithm>
#include <numeric>

#include "caoa/util/check.h"
#include "caoa/util/random.h"

namespace caoa {
namespace sparse {

namespace {

constexpr int kMaxDepth = 16;

void CheckDepth(int depth) {
  CAOA_CHECK(depth >= 1 && depth <= kMaxDepth)
      << "serialisation depth " << depth << " outside [1, " << kMaxDepth << "]";
}

// Skilling's axes -> transposed Hilbert index, in place (n = 3 axes, `bits` bits each).
void AxesToTranspose(std::array<uint32_t, 3>& x, int bits) {
  const uint32_t m = 1u << (bits - 1);
  for (uint32_t q = m; q > 1; q >>= 1) {  // Inverse undo.
    const uint32_t p = q - 1;
    for (int i = 0; i < 3; ++i) {
      if (x[i] & q) {
        x[0] ^= p;  // Invert.
      } else {
        const uint32_t t = (x[0] ^ x[i]) & p;  // Exchange.
        x[0] ^= t;
        x[i] ^= t;
      }
    }
  }
  for (int i = 1; i < 3; ++i) x[i] ^= x[i - 1];  // Gray encode.
  uint32_t t = 0;
  for (uint32_t q = m; q > 1; q >>= 1) {
    if (x[2] & q) t ^= q - 1;
  }
  for (int i = 0; i < 3; ++i) x[i] ^= t;
}

void TransposeToAxes(std::array<uint32_t, 3>& x, int bits) {
  const uint32_t n = 2u << (bits - 1);
  uint32_t t = x[2] >> 1;  // Gray decode.
  for (int i = 2; i > 0; --i) x[i] ^= x[i - 1];
  x[0] ^= t;
  for (uint32_t q = 2; q != n; q <<= 1) {  // Undo the excess work.
    const uint32_t p = q - 1;
    for (int i = 2; i >= 0; --i) {
      if (x[i] & q) {
        x[0] ^= p;
      } else {
        t = (x[0] ^ x[i]) & p;
        x[0] ^= t;
        x[i] ^= t;
      }
    }
  }
}

// Bit b of axis i goes to bit 3 b + (2 - i): axis 0 most significant within each triple.
uint64_t Interleave(const std::array<uint32_t, 3>& x, int depth) {
  uint64_t code = 0;
  for (int b = depth - 1; b >= 0; --b) {
    for (int i = 0; i < 3; ++i) code = (code << 1) | ((x[i] >> b) & 1u);
  }
  return code;
}

std::array<uint32_t, 3> Deinterleave(uint64_t code, int depth) {
  std::array<uint32_t, 3> x = {0, 0, 0};
  for (int b = 0; b < depth; ++b) {
    for (int i = 0; i < 3; ++i) x[i] |= static_cast<uint32_t>((code >> (3 * b + 2 - i)) & 1u) << b;
  }
  return x;
}

void CheckCell(const std::array<uint32_t, 3>& xyz, int depth) {
  CheckDepth(depth);
  for (uint32_t v : xyz) {
    CAOA_CHECK(v < (1u << depth)) << "serialisation: cell " << v << " outside 2^" << depth;
  }
}

}  // namespace

std::string SerializationOrderName(SerializationOrder order) {
  switch (order) {
    case SerializationOrder::kZ:
      return "z";
    case SerializationOrder::kZTrans:
      return "z-trans";
    case SerializationOrder::kHilbert:
      return "hilbert";
    case SerializationOrder::kHilbertTrans:
      return "hilbert-trans";
  }
  return "?";
}

SerializationOrder SerializationOrderFromName(const std::string& name) {
  for (SerializationOrder order : AllSerializationOrders()) {
    if (SerializationOrderName(order) == name) return order;
  }
  CAOA_CHECK(false) << "unknown serialisation order '" << name
                    << "' (z, z-trans, hilbert, hilbert-trans)";
  return SerializationOrder::kZ;
}

std::vector<SerializationOrder> AllSerializationOrders() {
  return {SerializationOrder::kZ, SerializationOrder::kZTrans, SerializationOrder::kHilbert,
          SerializationOrder::kHilbertTrans};
}

uint64_t ZOrderEncode(const std::array<uint32_t, 3>& xyz, int depth) {
  CheckCell(xyz, depth);
  return Interleave(xyz, depth);
}

std::array<uint32_t, 3> ZOrderDecode(uint64_t code, int depth) {
  CheckDepth(depth);
  return Deinterleave(code, depth);
}

uint64_t HilbertEncode(const std::array<uint32_t, 3>& xyz, int depth) {
  CheckCell(xyz, depth);
  std::array<uint32_t, 3> x = xyz;
  AxesToTranspose(x, depth);
  return Interleave(x, depth);
}

std::array<uint32_t, 3> HilbertDecode(uint64_t code, int depth) {
  CheckDepth(depth);
  std::array<uint32_t, 3> x = Deinterleave(code, depth);
  TransposeToAxes(x, depth);
  return x;
}

int SerializationDepth(uint32_t max_value) {
  int depth = 1;
  while (depth < 32 && (max_value >> depth) != 0) ++depth;
  return depth;
}

std::vector<uint64_t> SerializationCodes(const std::vector<Coordinate>& grid,
                                         SerializationOrder order) {
  uint32_t max_value = 0;
  for (const Coordinate& c : grid) {
    CAOA_CHECK(c[0] >= 0 && c[1] >= 0 && c[2] >= 0 && c[3] >= 0)
        << "serialisation: negative grid coordinate (" << c[0] << ", " << c[1] << ", " << c[2]
        << ", " << c[3] << ")";
    max_value = std::max({max_value, static_cast<uint32_t>(c[1]), static_cast<uint32_t>(c[2]),
                          static_cast<uint32_t>(c[3])});
  }
  const int depth = SerializationDepth(max_value);
  CheckDepth(depth);
  const bool transposed =
      order == SerializationOrder::kZTrans || order == SerializationOrder::kHilbertTrans;
  const bool hilbert =
      order == SerializationOrder::kHilbert || order == SerializationOrder::kHilbertTrans;
  std::vector<uint64_t> codes;
  codes.reserve(grid.size());
  for (const Coordinate& c : grid) {
    std::array<uint32_t, 3> xyz = {static_cast<uint32_t>(c[1]), static_cast<uint32_t>(c[2]),
                                   static_cast<uint32_t>(c[3])};
    if (transposed) std::swap(xyz[0], xyz[1]);
    const uint64_t curve = hilbert ? HilbertEncode(xyz, depth) : ZOrderEncode(xyz, depth);
    codes.push_back(static_cast<uint64_t>(c[0]) << (3 * depth) | curve);
  }
  return codes;
}

std::vector<int64_t> SerializedOrder(const std::vector<Coordinate>& grid,
                                     SerializationOrder order) {
  const std::vector<uint64_t> codes = SerializationCodes(grid, order);
  std::vector<int64_t> rows(grid.size());
  std::iota(rows.begin(), rows.end(), 0);
  std::stable_sort(rows.begin(), rows.end(),
                   [&](int64_t a, int64_t b) { return codes[a] < codes[b]; });
  return rows;
}

std::vector<SerializationOrder> ShuffledOrders(std::vector<SerializationOrder> orders,
                                               uint64_t seed) {
  Rng rng(MixBits(seed));
  for (size_t i = orders.size(); i > 1; --i) {
    std::swap(orders[i - 1], orders[rng.UniformInt(0, static_cast<int>(i) - 1)]);
  }
  return orders;
}

}  // namespace sparse
}  // namespace caoa
