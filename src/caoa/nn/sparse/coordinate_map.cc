#include "caoa/nn/sparse/coordinate_map.h"

#include <absl/container/flat_hash_map.h>

#include <algorithm>
#include <utility>

#include "caoa/util/check.h"

namespace caoa {
namespace sparse {

namespace {

constexpr int kFieldBits = 16;
constexpr uint64_t kFieldMask = (uint64_t{1} << kFieldBits) - 1;
constexpr int32_t kFieldOffset = 1 << (kFieldBits - 1);

std::string CoordinateText(const Coordinate& c) {
  return StrCat("(", c[0], ", ", c[1], ", ", c[2], ", ", c[3], ")");
}

// Fills KernelMap::identity and KernelMap::neighbours from the pairs.
void FillDerivedTables(KernelMap* map) {
  map->identity.assign(map->kernel_volume, 0);
  map->neighbours.assign(map->num_outputs * map->kernel_volume, map->num_inputs);
  for (int k = 0; k < map->kernel_volume; ++k) {
    const int64_t b = map->begin[k], e = map->begin[k + 1];
    bool identity = e - b == map->num_inputs && e - b == map->num_outputs;
    for (int64_t p = b; p < e; ++p) {
      identity = identity && map->in_rows[p] == p - b && map->out_rows[p] == p - b;
      map->neighbours[map->out_rows[p] * map->kernel_volume + k] = map->in_rows[p];
    }
    map->identity[k] = identity ? 1 : 0;
  }
}

}  // namespace

uint64_t PackKey(const Coordinate& c) {
  CAOA_CHECK(c[0] >= 0 && c[0] <= kMaxBatchIndex)
      << "sparse coordinate " << CoordinateText(c) << ": batch index outside [0, " << kMaxBatchIndex
      << "]";
  uint64_t key = static_cast<uint64_t>(c[0]);
  for (int d = 1; d < 4; ++d) {
    CAOA_CHECK(c[d] >= kMinSpatialCoordinate && c[d] <= kMaxSpatialCoordinate)
        << "sparse coordinate " << CoordinateText(c) << ": outside [" << kMinSpatialCoordinate
        << ", " << kMaxSpatialCoordinate << "]";
    key = (key << kFieldBits) | static_cast<uint64_t>(c[d] + kFieldOffset);
  }
  return key;
}

Coordinate UnpackKey(uint64_t key) {
  Coordinate c;
  for (int d = 3; d >= 1; --d) {
    c[d] = static_cast<int32_t>(key & kFieldMask) - kFieldOffset;
    key >>= kFieldBits;
  }
  c[0] = static_cast<int32_t>(key);
  return c;
}

int32_t FloorToMultiple(int32_t value, int32_t step) {
  int32_t q = value / step;
  if (value % step != 0 && value < 0) --q;
  return q * step;
}

namespace {

// The dense index's limits (coordinate_map.h): at most 512 cells per row plus 2^20, and never
// more than 2^28 cells (a 32 MB bitmap and 16 MB of ranks).
constexpr int64_t kDenseCellsPerRow = 512;
constexpr int64_t kDenseSlack = int64_t{1} << 20;
constexpr int64_t kMaxDenseCells = int64_t{1} << 28;

// Cells (b, (x - lo_x) / ts, (y - lo_y) / ts, (z - lo_z) / ts) of a set of coordinates, z fastest:
// cell order is key order.
struct Box {
  std::array<int32_t, 3> lo{0, 0, 0};
  std::array<int64_t, 3> extent{0, 0, 0};  // Cells per axis.
  int64_t batch = 0;
  int32_t stride = 1;
  int shift = 0;  // log2(stride) when the stride is a power of two (divisions are slow), else -1.

  int64_t volume() const { return batch * extent[0] * extent[1] * extent[2]; }
  // v / stride, exact (v is a multiple of the stride).
  int64_t Divide(int64_t v) const { return shift >= 0 ? v >> shift : v / stride; }
  bool OnLattice(int64_t v) const { return shift >= 0 ? (v & (stride - 1)) == 0 : v % stride == 0; }
  // -1 when outside the box or not on the stride's lattice.
  int64_t Cell(const Coordinate& c) const {
    if (c[0] < 0 || c[0] >= batch) return -1;
    int64_t cell = c[0];
    for (int d = 0; d < 3; ++d) {
      const int64_t v = static_cast<int64_t>(c[d + 1]) - lo[d];
      if (v < 0 || !OnLattice(v) || Divide(v) >= extent[d]) return -1;
      cell = cell * extent[d] + Divide(v);
    }
    return cell;
  }
  Coordinate CoordinateOf(int64_t cell) const {
    // 32-bit divisions: the volume is below 2^28 (kMaxDenseCells).
    uint32_t rest = static_cast<uint32_t>(cell);
    Coordinate c;
    for (int d = 2; d >= 0; --d) {
      const uint32_t e = static_cast<uint32_t>(extent[d]);
      c[d + 1] = lo[d] + static_cast<int32_t>(rest % e) * stride;
      rest /= e;
    }
    c[0] = static_cast<int32_t>(rest);
    return c;
  }
};

Box BoxOf(const std::vector<Coordinate>& coordinates, int tensor_stride) {
  Box box;
  box.stride = tensor_stride;
  box.shift = -1;
  for (int s = 0; s < 31; ++s) {
    if ((int32_t{1} << s) == tensor_stride) box.shift = s;
  }
  if (coordinates.empty()) return box;
  std::array<int32_t, 3> hi = {kMinSpatialCoordinate, kMinSpatialCoordinate, kMinSpatialCoordinate};
  box.lo = {kMaxSpatialCoordinate, kMaxSpatialCoordinate, kMaxSpatialCoordinate};
  for (const Coordinate& c : coordinates) {
    box.batch = std::max<int64_t>(box.batch, c[0] + 1);
    for (int d = 0; d < 3; ++d) {
      box.lo[d] = std::min(box.lo[d], c[d + 1]);
      hi[d] = std::max(hi[d], c[d + 1]);
    }
  }
  for (int d = 0; d < 3; ++d) box.extent[d] = (hi[d] - box.lo[d]) / tensor_stride + 1;
  return box;
}

bool UseDenseIndex(const Box& box, int64_t rows, CoordinateIndex index) {
  if (index == CoordinateIndex::kHash) return false;
  const bool fits = box.volume() <= kMaxDenseCells;
  if (index == CoordinateIndex::kDense) {
    CAOA_CHECK(fits) << "a dense coordinate index of " << box.volume() << " cells is too large";
    return true;
  }
  return fits && box.volume() <= kDenseCellsPerRow * rows + kDenseSlack;
}

[[noreturn]] void ThrowBadCoordinate(const Coordinate& c, size_t row, int tensor_stride) {
  PackKey(c);  // Throws with the range that is broken, if any.
  CAOA_CHECK(false) << "sparse coordinate " << CoordinateText(c) << " (row " << row
                    << ") is not a multiple of its tensor stride " << tensor_stride;
  throw Error("unreachable");
}

void CheckCoordinates(const std::vector<Coordinate>& coordinates, int tensor_stride) {
  CAOA_CHECK(tensor_stride >= 1) << "tensor stride " << tensor_stride << " must be >= 1";
  const bool power_of_two = (tensor_stride & (tensor_stride - 1)) == 0;
  for (size_t i = 0; i < coordinates.size(); ++i) {
    const Coordinate& c = coordinates[i];
    bool ok = c[0] >= 0 && c[0] <= kMaxBatchIndex;
    for (int d = 1; d < 4; ++d) {
      ok = ok && c[d] >= kMinSpatialCoordinate && c[d] <= kMaxSpatialCoordinate &&
           (power_of_two ? (c[d] & (tensor_stride - 1)) == 0 : c[d] % tensor_stride == 0);
    }
    if (!ok) ThrowBadCoordinate(c, i, tensor_stride);
  }
}

}  // namespace

// The dense index is a bitmap of the box's cells with a rank per 64-bit word (the number of set
// bits before it): the rank of an occupied cell is its position in key order; 3 bytes per 16 cells
// instead of a 4-byte row per cell, so an object's table (6 KB for 32^3) stays in the L1 cache. Rows in another order than the keys' go through `row_of_rank`.
struct CoordinateMap::Index {
  bool dense = false;
  Box box;
  std::vector<uint64_t> bits;
  std::vector<int32_t> rank;                    // Set bits before each word.
  std::vector<int32_t> row_of_rank;             // Empty when the rows are in key order.
  absl::flat_hash_map<uint64_t, int64_t> rows;  // The hash index: key -> row.

  // Rank of an occupied cell, -1 for an empty one.
  int64_t RankOf(int64_t cell) const {
    const uint64_t word = bits[cell >> 6];
    const uint64_t bit = uint64_t{1} << (cell & 63);
    if (!(word & bit)) return -1;
    return rank[cell >> 6] + __builtin_popcountll(word & (bit - 1));
  }
  int64_t RowOfCell(int64_t cell) const {
    const int64_t r = RankOf(cell);
    return r < 0 || row_of_rank.empty() ? r : row_of_rank[r];
  }
  void InitBits() { bits.assign((box.volume() + 63) / 64, 0); }
  // Sets the bit of `cell`; false if it was set already.
  bool Set(int64_t cell) {
    uint64_t& word = bits[cell >> 6];
    const uint64_t bit = uint64_t{1} << (cell & 63);
    const bool was = word & bit;
    word |= bit;
    return !was;
  }
  void BuildRanks() {
    rank.resize(bits.size());
    int32_t total = 0;
    for (size_t w = 0; w < bits.size(); ++w) {
      rank[w] = total;
      total += __builtin_popcountll(bits[w]);
    }
  }
};

CoordinateMap::CoordinateMap() : index_(std::make_unique<Index>()) {}
CoordinateMap::~CoordinateMap() = default;
CoordinateMap::CoordinateMap(CoordinateMap&&) noexcept = default;
CoordinateMap& CoordinateMap::operator=(CoordinateMap&&) noexcept = default;

bool CoordinateMap::has_dense_index() const { return index_->dense; }

CoordinateMap CoordinateMap::FromCoordinates(std::vector<Coordinate> coordinates, int tensor_stride,
                                             CoordinateIndex index) {
  CheckCoordinates(coordinates, tensor_stride);
  CoordinateMap map;
  map.tensor_stride_ = tensor_stride;
  Index& x = *map.index_;
  x.box = BoxOf(coordinates, tensor_stride);
  const size_t n = coordinates.size();
  x.dense = UseDenseIndex(x.box, static_cast<int64_t>(n), index);
  const auto duplicate = [&](size_t i) {
    CAOA_CHECK(false) << "sparse coordinate " << CoordinateText(coordinates[i]) << " (row " << i
                      << ") appears twice";
  };
  if (x.dense) {
    x.InitBits();
    std::vector<int64_t> cells(n);
    for (size_t i = 0; i < n; ++i) {
      cells[i] = x.box.Cell(coordinates[i]);
      if (!x.Set(cells[i])) duplicate(i);
    }
    x.BuildRanks();
    bool in_key_order = true;
    for (size_t i = 1; i < n && in_key_order; ++i) in_key_order = cells[i - 1] < cells[i];
    if (!in_key_order) {
      x.row_of_rank.resize(n);
      for (size_t i = 0; i < n; ++i) x.row_of_rank[x.RankOf(cells[i])] = static_cast<int32_t>(i);
    }
  } else {
    x.rows.reserve(n);
    for (size_t i = 0; i < n; ++i) {
      if (!x.rows.emplace(PackKey(coordinates[i]), static_cast<int64_t>(i)).second) duplicate(i);
    }
  }
  map.batch_size_ = static_cast<int>(x.box.batch);
  map.coordinates_ = std::move(coordinates);
  return map;
}

CoordinateMap CoordinateMap::Unique(const std::vector<Coordinate>& coordinates, int tensor_stride,
                                    std::vector<int64_t>* inverse, CoordinateIndex index) {
  CheckCoordinates(coordinates, tensor_stride);
  CoordinateMap map;
  map.tensor_stride_ = tensor_stride;
  Index& x = *map.index_;
  x.box = BoxOf(coordinates, tensor_stride);
  const size_t n = coordinates.size();
  // The rows are not known before deduplication: judge the index by the inputs.
  x.dense = UseDenseIndex(x.box, static_cast<int64_t>(n), index);
  std::vector<int64_t> slot(n);  // Cell or key of each input.
  if (x.dense) {
    x.InitBits();
    for (size_t i = 0; i < n; ++i) {
      slot[i] = x.box.Cell(coordinates[i]);
      x.Set(slot[i]);
    }
    x.BuildRanks();
    // The set bits in order are the unique cells in key order.
    map.coordinates_.reserve(x.rank.empty() ? 0
                                            : x.rank.back() + __builtin_popcountll(x.bits.back()));
    for (size_t w = 0; w < x.bits.size(); ++w) {
      for (uint64_t word = x.bits[w]; word != 0; word &= word - 1) {
        map.coordinates_.push_back(
            x.box.CoordinateOf(64 * static_cast<int64_t>(w) + __builtin_ctzll(word)));
      }
    }
    if (inverse != nullptr) {
      inverse->resize(n);
      for (size_t i = 0; i < n; ++i) (*inverse)[i] = x.RankOf(slot[i]);
    }
  } else {
    std::vector<uint64_t> keys;
    for (size_t i = 0; i < n; ++i) {
      const uint64_t key = PackKey(coordinates[i]);
      slot[i] = static_cast<int64_t>(key);
      if (x.rows.emplace(key, -1).second) keys.push_back(key);
    }
    std::sort(keys.begin(), keys.end());
    map.coordinates_.reserve(keys.size());
    for (size_t r = 0; r < keys.size(); ++r) {
      x.rows[keys[r]] = static_cast<int64_t>(r);
      map.coordinates_.push_back(UnpackKey(keys[r]));
    }
    if (inverse != nullptr) {
      inverse->resize(n);
      for (size_t i = 0; i < n; ++i) (*inverse)[i] = x.rows.at(static_cast<uint64_t>(slot[i]));
    }
  }
  map.batch_size_ = static_cast<int>(x.box.batch);
  return map;
}

CoordinateMap CoordinateMap::Strided(int stride) const {
  CAOA_CHECK(stride >= 1) << "stride " << stride << " must be >= 1";
  const int32_t step = tensor_stride_ * stride;
  std::vector<Coordinate> floored;
  floored.reserve(coordinates_.size());
  for (const Coordinate& c : coordinates_) {
    floored.push_back({c[0], FloorToMultiple(c[1], step), FloorToMultiple(c[2], step),
                       FloorToMultiple(c[3], step)});
  }
  return Unique(floored, step, nullptr);
}

int64_t CoordinateMap::Find(const Coordinate& c) const {
  if (index_->dense) {
    const int64_t cell = index_->box.Cell(c);
    return cell < 0 ? -1 : index_->RowOfCell(cell);
  }
  if (c[0] < 0 || c[0] > kMaxBatchIndex) return -1;
  for (int d = 1; d < 4; ++d) {
    if (c[d] < kMinSpatialCoordinate || c[d] > kMaxSpatialCoordinate) return -1;
  }
  const auto it = index_->rows.find(PackKey(c));
  return it == index_->rows.end() ? -1 : it->second;
}

void CoordinateMap::AppendPairs(const CoordinateMap& out,
                                const std::vector<std::array<int32_t, 3>>& offsets,
                                std::vector<int64_t>* begin, std::vector<int64_t>* in_rows,
                                std::vector<int64_t>* out_rows) const {
  const std::vector<Coordinate>& outputs = out.coordinates();
  const int64_t count = out.size();
  begin->push_back(static_cast<int64_t>(in_rows->size()));
  if (!index_->dense) {
    for (const auto& offset : offsets) {
      for (int64_t o = 0; o < count; ++o) {
        const Coordinate& c = outputs[o];
        const int64_t i = Find({c[0], c[1] + offset[0], c[2] + offset[1], c[3] + offset[2]});
        if (i >= 0) {
          in_rows->push_back(i);
          out_rows->push_back(o);
        }
      }
      begin->push_back(static_cast<int64_t>(in_rows->size()));
    }
    return;
  }
  // Dense: each output in this box's cell units once (exact: its coordinates are multiples of this
  // map's stride, possibly outside the box), then per offset the bounds and one bit test.
  const Box& box = index_->box;
  std::vector<std::array<int64_t, 4>> units(count);
  for (int64_t o = 0; o < count; ++o) {
    const Coordinate& c = outputs[o];
    units[o] = {c[0], box.Divide(static_cast<int64_t>(c[1]) - box.lo[0]),
                box.Divide(static_cast<int64_t>(c[2]) - box.lo[1]),
                box.Divide(static_cast<int64_t>(c[3]) - box.lo[2])};
  }
  for (const auto& offset : offsets) {
    const int64_t dx = box.Divide(offset[0]), dy = box.Divide(offset[1]),
                  dz = box.Divide(offset[2]);
    for (int64_t o = 0; o < count; ++o) {
      const auto& u = units[o];
      const int64_t x = u[1] + dx, y = u[2] + dy, z = u[3] + dz;
      if (u[0] >= box.batch || x < 0 || x >= box.extent[0] || y < 0 || y >= box.extent[1] ||
          z < 0 || z >= box.extent[2]) {
        continue;
      }
      const int64_t i =
          index_->RowOfCell(((u[0] * box.extent[0] + x) * box.extent[1] + y) * box.extent[2] + z);
      if (i >= 0) {
        in_rows->push_back(i);
        out_rows->push_back(o);
      }
    }
    begin->push_back(static_cast<int64_t>(in_rows->size()));
  }
}

std::vector<std::array<int32_t, 3>> KernelOffsets(int kernel_size, int dilation,
                                                  int tensor_stride) {
  CAOA_CHECK(kernel_size >= 1) << "kernel size " << kernel_size << " must be >= 1";
  CAOA_CHECK(dilation >= 1) << "dilation " << dilation << " must be >= 1";
  const int first = kernel_size % 2 == 1 ? -(kernel_size - 1) / 2 : 0;
  const int32_t step = dilation * tensor_stride;
  std::vector<std::array<int32_t, 3>> offsets;
  offsets.reserve(kernel_size * kernel_size * kernel_size);
  for (int i = 0; i < kernel_size; ++i) {
    for (int j = 0; j < kernel_size; ++j) {
      for (int k = 0; k < kernel_size; ++k) {
        offsets.push_back({(first + i) * step, (first + j) * step, (first + k) * step});
      }
    }
  }
  return offsets;
}

KernelMap KernelMap::Transposed() const {
  KernelMap t = *this;
  std::swap(t.num_inputs, t.num_outputs);
  std::swap(t.in_rows, t.out_rows);
  // Keep the pairs of each offset in increasing output row (they are in increasing input row
  // after the swap; both are injective within an offset, so sorting is a permutation).
  for (int k = 0; k < kernel_volume; ++k) {
    const int64_t b = t.begin[k], e = t.begin[k + 1];
    std::vector<std::pair<int64_t, int64_t>> pairs;
    pairs.reserve(e - b);
    for (int64_t p = b; p < e; ++p) pairs.emplace_back(t.out_rows[p], t.in_rows[p]);
    std::sort(pairs.begin(), pairs.end());
    for (int64_t p = b; p < e; ++p) {
      t.out_rows[p] = pairs[p - b].first;
      t.in_rows[p] = pairs[p - b].second;
    }
  }
  FillDerivedTables(&t);
  return t;
}

KernelMap BuildKernelMap(const CoordinateMap& in, const CoordinateMap& out, int kernel_size,
                         int dilation) {
  const auto offsets = KernelOffsets(kernel_size, dilation, in.tensor_stride());
  KernelMap map;
  map.kernel_volume = static_cast<int>(offsets.size());
  map.num_inputs = in.size();
  map.num_outputs = out.size();
  map.begin.reserve(offsets.size() + 1);
  CAOA_CHECK(out.tensor_stride() % in.tensor_stride() == 0)
      << "output tensor stride " << out.tensor_stride() << " is not a multiple of "
      << in.tensor_stride();
  map.in_rows.reserve(out.size() * 8);
  map.out_rows.reserve(out.size() * 8);
  in.AppendPairs(out, offsets, &map.begin, &map.in_rows, &map.out_rows);
  FillDerivedTables(&map);
  return map;
}

CoordinateManager::CoordinateManager(CoordinateMap input) {
  CAOA_CHECK_EQ(input.tensor_stride(), 1);
  maps_.emplace(1, std::move(input));
}

const CoordinateMap& CoordinateManager::Map(int tensor_stride) const {
  const auto it = maps_.find(tensor_stride);
  CAOA_CHECK(it != maps_.end()) << "no coordinate map at tensor stride " << tensor_stride
                                << " (a transposed convolution needs the strided one first)";
  return it->second;
}

const CoordinateMap& CoordinateManager::StridedMap(int tensor_stride, int stride) {
  const int out_stride = tensor_stride * stride;
  auto it = maps_.find(out_stride);
  if (it == maps_.end()) {
    it = maps_.emplace(out_stride, Map(tensor_stride).Strided(stride)).first;
  }
  return it->second;
}

std::shared_ptr<const KernelMap> CoordinateManager::GetKernelMap(int in_stride, int out_stride,
                                                                 int kernel_size, int dilation) {
  const auto key = std::make_tuple(in_stride, out_stride, kernel_size, dilation, false);
  auto it = kernel_maps_.find(key);
  if (it == kernel_maps_.end()) {
    CAOA_CHECK(out_stride % in_stride == 0)
        << "output tensor stride " << out_stride << " is not a multiple of " << in_stride;
    const CoordinateMap& out = StridedMap(in_stride, out_stride / in_stride);
    auto map = std::make_shared<const KernelMap>(
        BuildKernelMap(Map(in_stride), out, kernel_size, dilation));
    ++kernel_maps_built_;
    it = kernel_maps_.emplace(key, std::move(map)).first;
  }
  return it->second;
}

std::shared_ptr<const KernelMap> CoordinateManager::GetTransposedKernelMap(int coarse_stride,
                                                                           int fine_stride,
                                                                           int kernel_size,
                                                                           int dilation) {
  const auto key = std::make_tuple(coarse_stride, fine_stride, kernel_size, dilation, true);
  auto it = kernel_maps_.find(key);
  if (it == kernel_maps_.end()) {
    CAOA_CHECK(HasMap(fine_stride))
        << "transposed convolution to tensor stride " << fine_stride
        << ": no such coordinate map (only strides made by a strided convolution can be "
           "returned to)";
    const auto strided = GetKernelMap(fine_stride, coarse_stride, kernel_size, dilation);
    auto map = std::make_shared<const KernelMap>(strided->Transposed());
    ++kernel_maps_built_;
    it = kernel_maps_.emplace(key, std::move(map)).first;
  }
  return it->second;
}

}  // namespace sparse
}  // namespace caoa
