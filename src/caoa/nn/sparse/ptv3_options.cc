#include "caoa/nn/sparse/ptv3_options.h"

#include <cstdlib>
#include <sstream>

#include "caoa/util/check.h"

namespace caoa {
namespace sparse {

PointTransformerV3Options PointTransformerV3Options::Paper() { return PointTransformerV3Options(); }

PointTransformerV3Options PointTransformerV3Options::Compact() {
  PointTransformerV3Options o;
  o.grid_size = 0.04;
  o.stem_kernel = 3;
  o.channels = {32, 64, 128};
  o.depths = {1, 1, 1};
  o.num_heads = {2, 4, 8};
  o.patch_sizes = {128, 128, 128};
  o.drop_path = 0.0;
  return o;
}

void PointTransformerV3Options::Check() const {
  CAOA_CHECK(in_channels >= 1) << "PTv3: in_channels " << in_channels;
  CAOA_CHECK(grid_size > 0.0) << "PTv3: grid size " << grid_size;
  CAOA_CHECK(stem_kernel >= 1 && stem_kernel % 2 == 1) << "PTv3: stem kernel " << stem_kernel;
  CAOA_CHECK(cpe_kernel >= 1 && cpe_kernel % 2 == 1) << "PTv3: xCPE kernel " << cpe_kernel;
  const size_t stages = channels.size();
  CAOA_CHECK(stages >= 1 && depths.size() == stages && num_heads.size() == stages &&
             patch_sizes.size() == stages)
      << "PTv3: " << stages << " stage widths, " << depths.size() << " depths, " << num_heads.size()
      << " head counts, " << patch_sizes.size() << " patch sizes";
  for (size_t s = 0; s < stages; ++s) {
    CAOA_CHECK(channels[s] >= 1 && depths[s] >= 1 && num_heads[s] >= 1 && patch_sizes[s] >= 1)
        << "PTv3: stage " << s << " width " << channels[s] << ", depth " << depths[s] << ", heads "
        << num_heads[s] << ", patch " << patch_sizes[s];
    CAOA_CHECK(channels[s] % num_heads[s] == 0) << "PTv3: stage " << s << " width " << channels[s]
                                                << " not divisible by " << num_heads[s] << " heads";
  }
  CAOA_CHECK(mlp_ratio > 0.0) << "PTv3: MLP ratio " << mlp_ratio;
  CAOA_CHECK(drop_path >= 0.0 && drop_path < 1.0) << "PTv3: drop path " << drop_path;
  CAOA_CHECK(pool_reduce == "max" || pool_reduce == "mean")
      << "PTv3: grid pooling '" << pool_reduce << "' (max or mean)";
  CAOA_CHECK(!orders.empty()) << "PTv3: no serialisation order";
}

std::string JoinInts(const std::vector<int>& values) {
  std::ostringstream out;
  for (size_t i = 0; i < values.size(); ++i) out << (i ? "," : "") << values[i];
  return out.str();
}

std::vector<int> ParseInts(const std::string& text) {
  std::vector<int> values;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    char* end = nullptr;
    const long v = std::strtol(item.c_str(), &end, 10);
    CAOA_CHECK(!item.empty() && end != nullptr && *end == '\0')
        << "not a comma-separated list of integers: '" << text << "'";
    values.push_back(static_cast<int>(v));
  }
  return values;
}

std::string JoinOrders(const std::vector<SerializationOrder>& orders) {
  std::string out;
  for (size_t i = 0; i < orders.size(); ++i) {
    out += (i ? "," : "") + SerializationOrderName(orders[i]);
  }
  return out;
}

std::vector<SerializationOrder> ParseOrders(const std::string& text) {
  std::vector<SerializationOrder> orders;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) orders.push_back(SerializationOrderFromName(item));
  return orders;
}

}  // namespace sparse
}  // namespace caoa
