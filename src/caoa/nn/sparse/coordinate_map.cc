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

struct CoordinateMap::Index {
  absl::flat_hash_map<uint64_t, int64_t> rows;
};

CoordinateMap::CoordinateMap() : index_(std::make_unique<Index>()) {}
CoordinateMap::~CoordinateMap() = default;
CoordinateMap::CoordinateMap(CoordinateMap&&) noexcept = default;
CoordinateMap& CoordinateMap::operator=(CoordinateMap&&) noexcept = default;

CoordinateMap CoordinateMap::FromCoordinates(std::vector<Coordinate> coordinates,
                                             int tensor_stride) {
  CAOA_CHECK(tensor_stride >= 1) << "tensor stride " << tensor_stride << " must be >= 1";
  CoordinateMap map;
  map.tensor_stride_ = tensor_stride;
  map.index_->rows.reserve(coordinates.size());
  for (size_t i = 0; i < coordinates.size(); ++i) {
    const Coordinate& c = coordinates[i];
    for (int d = 1; d < 4; ++d) {
      CAOA_CHECK(c[d] % tensor_stride == 0)
          << "sparse coordinate " << CoordinateText(c) << " (row " << i
          << ") is not a multiple of its tensor stride " << tensor_stride;
    }
    const bool inserted = map.index_->rows.emplace(PackKey(c), static_cast<int64_t>(i)).second;
    CAOA_CHECK(inserted) << "sparse coordinate " << CoordinateText(c) << " (row " << i
                         << ") appears twice";
    map.batch_size_ = std::max(map.batch_size_, c[0] + 1);
  }
  map.coordinates_ = std::move(coordinates);
  return map;
}

CoordinateMap CoordinateMap::Strided(int stride) const {
  CAOA_CHECK(stride >= 1) << "stride " << stride << " must be >= 1";
  const int32_t step = tensor_stride_ * stride;
  std::vector<uint64_t> keys;
  keys.reserve(coordinates_.size());
  for (const Coordinate& c : coordinates_) {
    keys.push_back(PackKey({c[0], FloorToMultiple(c[1], step), FloorToMultiple(c[2], step),
                            FloorToMultiple(c[3], step)}));
  }
  std::sort(keys.begin(), keys.end());
  keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
  std::vector<Coordinate> out;
  out.reserve(keys.size());
  for (uint64_t key : keys) out.push_back(UnpackKey(key));
  return FromCoordinates(std::move(out), step);
}

int64_t CoordinateMap::Find(const Coordinate& c) const {
  for (int d = 1; d < 4; ++d) {
    if (c[d] < kMinSpatialCoordinate || c[d] > kMaxSpatialCoordinate) return -1;
  }
  const auto it = index_->rows.find(PackKey(c));
  return it == index_->rows.end() ? -1 : it->second;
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
  map.begin.push_back(0);
  const std::vector<Coordinate>& outputs = out.coordinates();
  for (const auto& offset : offsets) {
    for (int64_t o = 0; o < out.size(); ++o) {
      const Coordinate& c = outputs[o];
      const int64_t i = in.Find({c[0], c[1] + offset[0], c[2] + offset[1], c[3] + offset[2]});
      if (i >= 0) {
        map.in_rows.push_back(i);
        map.out_rows.push_back(o);
      }
    }
    map.begin.push_back(static_cast<int64_t>(map.in_rows.size()));
  }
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
