// Coordinate management of the sparse convolution engine (torch-free): voxel keys, coordinate
// maps, kernel regions, kernel maps and the per-input cache of both. The arithmetic on features
// (gather - GEMM - scatter) is in sparse_conv.h; this file only decides which input row meets which
// output row through which kernel offset (MinkowskiEngine's separation of the two).
//
// Conventions:
// - A coordinate is (batch, x, y, z), int32. A coordinate map at tensor stride `ts` holds only
//   multiples of `ts` in x, y, z (the input map has ts = 1).
// - Keys: the four coordinates packed into one uint64 (batch in the top 16 bits, then x, y, z as
//   16-bit fields offset by 2^15), so x, y, z lie in [-32768, 32767] and batch in [0, 65535]:
//   +-1.6 km at 5 cm voxels. A packed key is exact (no collision to resolve, unlike a hash of the
//   coordinates) and orders maps by (batch, x, y, z), which keeps each batch item contiguous.
// - Index of a map, key -> row: absl::flat_hash_map (Abseil's SwissTable, Debian's
//   libabsl-dev): open addressing with SIMD probing, several times faster than
//   std::unordered_map's node lookups for the 27 x N queries of a kernel map, and a well-kept
//   library rather than a hand-written table. When the map's box (batch items x the bounding box
//   of x, y, z in tensor-stride units) has at most 512 cells per row (+ 2^20), a dense index
//   replaces the hash: a bitmap of the box's cells with a running count of set bits per 64-bit
//   word, so a lookup is one bit test and one popcount, and the bits enumerate the unique
//   coordinates in key order without a sort (spconv's dense index for small grids, made compact).
//   An object at 5 cm fills about 2% of its 32^3 box: 4 KB of bits and 2 KB of counts, which is
//   what lets the sparse path beat the dense one at object sizes (docs/networks.md, "Sparse
//   convolution engine"). A room at 5 cm (200 x 200 x 60 cells, ~100 k surface voxels) still
//   fits in 450 KB; only far-flung coordinates get the hash.
// - Kernel region: kernel_size^3 offsets, x slowest and z fastest (the order of a dense Conv3d
//   weight's [kx][ky][kz]); per axis i * dilation * ts for i in [-(k-1)/2, (k-1)/2] when k is odd
//   and in [0, k-1] when k is even (MinkowskiEngine's hypercube region).
// - Output coordinates: submanifold (stride 1) = the input map; strided (stride s) =
//   floor(c / (ts s)) * (ts s) of every input coordinate, deduplicated, sorted by key; transposed
//   (stride s) = the cached finer map the strided convolution came from.
// - Kernel maps list, per offset, the (input row, output row) pairs in increasing output row.
//   Within one offset no output row and no input row repeats, so a scatter-add of one offset has no
//   two writes to one row; offsets are summed in a fixed order. That is what makes the engine
//   deterministic on the CPU (sparse_conv.h).
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <tuple>
#include <vector>

namespace caoa {
namespace sparse {

using Coordinate = std::array<int32_t, 4>;  // (batch, x, y, z).

constexpr int32_t kMinSpatialCoordinate = -32768;
constexpr int32_t kMaxSpatialCoordinate = 32767;
constexpr int32_t kMaxBatchIndex = 65535;

// Throws caoa::Error naming the coordinate when it is outside the packable range.
uint64_t PackKey(const Coordinate& c);
Coordinate UnpackKey(uint64_t key);

// floor(value / step) * step for any sign of `value` (step > 0).
int32_t FloorToMultiple(int32_t value, int32_t step);

// Which index a map builds (kAuto: the rule above; the others force one, for tests).
enum class CoordinateIndex { kAuto, kHash, kDense };

// Unique coordinates at one tensor stride with a key -> row index.
class CoordinateMap {
 public:
  CoordinateMap();
  ~CoordinateMap();
  CoordinateMap(CoordinateMap&&) noexcept;
  CoordinateMap& operator=(CoordinateMap&&) noexcept;

  // Rows in the given order. Throws caoa::Error on a duplicate coordinate, a negative batch index,
  // a coordinate out of range or one that is not a multiple of `tensor_stride`.
  static CoordinateMap FromCoordinates(std::vector<Coordinate> coordinates, int tensor_stride,
                                       CoordinateIndex index = CoordinateIndex::kAuto);
  // The unique coordinates of `coordinates` (duplicates allowed), sorted by key; `inverse` (if
  // not null) receives the row of each input coordinate (torch.unique's return_inverse).
  static CoordinateMap Unique(const std::vector<Coordinate>& coordinates, int tensor_stride,
                              std::vector<int64_t>* inverse,
                              CoordinateIndex index = CoordinateIndex::kAuto);
  // floor(c / (ts * stride)) * (ts * stride) of this map's coordinates, unique, sorted by key.
  CoordinateMap Strided(int stride) const;

  int64_t size() const { return static_cast<int64_t>(coordinates_.size()); }
  int tensor_stride() const { return tensor_stride_; }
  // Batch items: 1 + the largest batch index (0 for an empty map).
  int batch_size() const { return batch_size_; }
  const std::vector<Coordinate>& coordinates() const { return coordinates_; }
  // Row of the coordinate, or -1.
  int64_t Find(const Coordinate& c) const;
  bool has_dense_index() const;
  // For each offset, for each row o of `out` whose coordinate + offset is a row i of this map,
  // appends (i, o); then appends the pair count to `begin` (KernelMap's layout).
  void AppendPairs(const CoordinateMap& out, const std::vector<std::array<int32_t, 3>>& offsets,
                   std::vector<int64_t>* begin, std::vector<int64_t>* in_rows,
                   std::vector<int64_t>* out_rows) const;

 private:
  struct Index;
  std::vector<Coordinate> coordinates_;
  std::unique_ptr<Index> index_;
  int tensor_stride_ = 1;
  int batch_size_ = 0;
};

// The kernel_size^3 spatial offsets (x, y, z), in weight order (see the conventions above).
std::vector<std::array<int32_t, 3>> KernelOffsets(int kernel_size, int dilation, int tensor_stride);

struct KernelMap {
  int kernel_volume = 0;
  int64_t num_inputs = 0;
  int64_t num_outputs = 0;
  // Pairs of offset k are [begin[k], begin[k + 1]) of in_rows / out_rows.
  std::vector<int64_t> begin;
  std::vector<int64_t> in_rows;
  std::vector<int64_t> out_rows;
  // 1 where offset k pairs every row with itself (the centre of a submanifold convolution): the
  // convolution then skips the gather and the scatter.
  std::vector<uint8_t> identity;
  // num_outputs x kernel_volume input rows, num_inputs where a neighbour is missing (a zero row
  // appended to the features): the single-gather algorithm of sparse_conv.h.
  std::vector<int64_t> neighbours;
  int64_t num_pairs() const { return static_cast<int64_t>(in_rows.size()); }
  // The same pairs with inputs and outputs exchanged (a transposed convolution).
  KernelMap Transposed() const;
};

// Pairs (i, o) with in[i] = out[o] + offset for each offset of the region at the input's tensor
// stride. Submanifold: in == out; strided: out = in.Strided(s).
KernelMap BuildKernelMap(const CoordinateMap& in, const CoordinateMap& out, int kernel_size,
                         int dilation);

// Everything derived from one input's coordinates: the maps at coarser tensor strides and the
// kernel maps, each built once and shared by every layer (and the backward pass) that needs it.
class CoordinateManager {
 public:
  explicit CoordinateManager(CoordinateMap input);

  bool HasMap(int tensor_stride) const { return maps_.count(tensor_stride) > 0; }
  // Throws caoa::Error when no map at that stride has been made.
  const CoordinateMap& Map(int tensor_stride) const;
  // The map at tensor_stride * stride, made from the map at tensor_stride on first use.
  const CoordinateMap& StridedMap(int tensor_stride, int stride);
  // Kernel map from the map at in_stride to the map at out_stride (out_stride = in_stride *
  // stride); built on first use, then cached.
  std::shared_ptr<const KernelMap> GetKernelMap(int in_stride, int out_stride, int kernel_size,
                                                int dilation);
  // The transposed kernel map, from the map at coarse_stride back to the cached finer one.
  std::shared_ptr<const KernelMap> GetTransposedKernelMap(int coarse_stride, int fine_stride,
                                                          int kernel_size, int dilation);
  int batch_size() const { return Map(1).batch_size(); }
  int kernel_maps_built() const { return kernel_maps_built_; }

 private:
  std::map<int, CoordinateMap> maps_;
  std::map<std::tuple<int, int, int, int, bool>, std::shared_ptr<const KernelMap>> kernel_maps_;
  int kernel_maps_built_ = 0;
};

}  // namespace sparse
}  // namespace caoa
