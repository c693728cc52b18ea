#include "caoa/nn/legacy_checkpoint.h"

#include <algorithm>

#include "caoa/util/check.h"

namespace caoa {
namespace {

constexpr int64_t kLegacyCapcmVersion = 1;
constexpr char kLegacyCapcmOptionPrefix[] = "capcm_options/";

bool HasKey(const std::vector<std::string>& keys, const std::string& key) {
  return std::find(keys.begin(), keys.end(), key) != keys.end();
}

// The legacy align "config" vector by position, named as nn/checkpoint.h's options of each
// network (align/*_net.cc). The positions are a frozen file format.
NetworkOptionValues LegacyAlignOptions(const std::string& kind, const std::vector<double>& c,
                                       const std::string& path) {
  NetworkOptionValues o;
  const auto ints = [&](const std::vector<std::pair<size_t, const char*>>& fields) {
    for (const auto& [index, name] : fields) o.ints[name] = static_cast<int64_t>(c[index]);
  };
  if (kind == "sem") {
    CAOA_CHECK_INPUT(c.size() == 8, path, "bad SEM configuration");
    ints({{0, "task"},
          {1, "num_points"},
          {2, "num_patches"},
          {3, "patch_size"},
          {4, "embedding_dim"},
          {5, "num_layers"},
          {6, "num_heads"},
          {7, "feedforward_dim"}});
  } else if (kind == "ocam") {
    CAOA_CHECK_INPUT(c.size() == 8, path, "bad OCAM configuration");
    ints({{0, "grid_resolution"},
          {2, "base_channels"},
          {3, "feature_dim"},
          {4, "sem_dim"},
          {6, "head_hidden"},
          {7, "chamfer_points"}});
    o.doubles["grid_half_extent"] = c[1];
    o.ints["use_sem"] = c[5] != 0.0 ? 1 : 0;
  } else if (kind == "retrieval") {
    CAOA_CHECK_INPUT(c.size() >= 4 && c.size() == 4 + static_cast<size_t>(c[3]), path,
                     "bad retrieval configuration");
    ints({{0, "num_points"}, {1, "embedding_dim"}});
    o.doubles["temperature"] = c[2];
    std::string widths;
    for (size_t i = 4; i < c.size(); ++i) {
      widths += (i > 4 ? "," : "") + std::to_string(static_cast<int64_t>(c[i]));
    }
    o.strings["widths"] = widths;
  } else {
    throw InputError(path, "legacy checkpoint of an unknown network kind '" + kind + "'");
  }
  return o;
}

void ReadLegacyAlign(torch::serialize::InputArchive* archive, const std::string& path,
                     CheckpointHeader* header) {
  torch::Tensor kind, config, epoch;
  try {
    archive->read("kind", kind);
    archive->read("config", config);
    archive->read("epoch", epoch);
  } catch (const c10::Error& error) {
    throw InputError(path, std::string("not a caoa checkpoint: ") + error.what_without_backtrace());
  }
  CAOA_CHECK_INPUT(kind.scalar_type() == torch::kInt64 && config.scalar_type() == torch::kFloat64 &&
                       epoch.numel() == 1,
                   path, "not a caoa checkpoint: bad kind / config / epoch tensors");
  kind = kind.contiguous();
  config = config.contiguous();
  header->kind.clear();
  for (int64_t i = 0; i < kind.numel(); ++i) {
    header->kind += static_cast<char>(kind.data_ptr<int64_t>()[i]);
  }
  const std::vector<double> values(config.data_ptr<double>(),
                                   config.data_ptr<double>() + config.numel());
  header->options = LegacyAlignOptions(header->kind, values, path);
  header->epoch = static_cast<int>(epoch.item<int64_t>());
  header->layout = CheckpointLayout::kLegacyAlign;
}

NetworkOptionValues LegacyCapcmOptions(torch::serialize::InputArchive* archive,
                                       const std::vector<std::string>& keys,
                                       const std::string& path) {
  NetworkOptionValues options;
  const std::string prefix = kLegacyCapcmOptionPrefix;
  for (const std::string& key : keys) {
    if (key.compare(0, prefix.size(), prefix) != 0) continue;
    c10::IValue value;
    CAOA_CHECK_INPUT(archive->try_read(key, value) && value.isInt(), path,
                     "not a CAPCM file: option '" << key << "' is not an integer");
    options.ints[key.substr(prefix.size())] = value.toInt();
  }
  return options;
}

// The 6 columns of the legacy CAPCM history, in order.
const std::vector<std::string>& LegacyCapcmHistoryColumns() {
  static const std::vector<std::string> kColumns = {
      "epoch", "learning_rate", "train_loss", "val_cd_l1_x1000", "val_cd_l2_x1000", "seconds"};
  return kColumns;
}

void ReadLegacyCapcmCheckpoint(torch::serialize::InputArchive* archive, const std::string& path,
                               CheckpointHeader* header) {
  c10::IValue epoch, seed;
  CAOA_CHECK_INPUT(archive->try_read("epoch", epoch) && epoch.isInt(), path, "no epoch");
  CAOA_CHECK_INPUT(archive->try_read("seed", seed) && seed.isInt(), path, "no seed");
  header->epoch = static_cast<int>(epoch.toInt());
  header->seed = static_cast<uint64_t>(seed.toInt());
  torch::Tensor table;
  try {
    archive->read("history", table, /*is_buffer=*/true);
  } catch (const c10::Error& error) {
    throw InputError(path, std::string("bad CAPCM checkpoint: ") + error.what_without_backtrace());
  }
  header->history.columns = LegacyCapcmHistoryColumns();
  if (table.numel() == 0) return;
  const torch::Tensor rows = table.to(torch::kDouble).contiguous();
  CAOA_CHECK_INPUT(rows.dim() == 2 && rows.size(1) == 6, path, "bad CAPCM training history");
  for (int64_t i = 0; i < rows.size(0); ++i) {
    const double* row = rows.data_ptr<double>() + 6 * i;
    header->history.rows.emplace_back(row, row + 6);
  }
}

}  // namespace

bool ReadLegacyHeader(torch::serialize::InputArchive* archive, const std::vector<std::string>& keys,
                      const std::string& path, CheckpointHeader* header) {
  if (HasKey(keys, "kind") && HasKey(keys, "config")) {
    ReadLegacyAlign(archive, path, header);
  } else if (HasKey(keys, "capcm_weights_version") || HasKey(keys, "capcm_checkpoint_version")) {
    const bool weights = HasKey(keys, "capcm_weights_version");
    c10::IValue version;
    CAOA_CHECK_INPUT(archive->try_read(
                         weights ? "capcm_weights_version" : "capcm_checkpoint_version", version) &&
                         version.isInt() && version.toInt() == kLegacyCapcmVersion,
                     path,
                     "not a CAPCM " << (weights ? "weights file" : "checkpoint") << " (version "
                                    << kLegacyCapcmVersion << ")");
    header->kind = "capcm";
    header->options = LegacyCapcmOptions(archive, keys, path);
    if (weights) {
      header->layout = CheckpointLayout::kLegacyCapcmWeights;
    } else {
      header->layout = CheckpointLayout::kLegacyCapcmCheckpoint;
      ReadLegacyCapcmCheckpoint(archive, path, header);
    }
  } else {
    return false;
  }
  header->has_optimizer = HasKey(keys, "optimizer");
  return true;
}

const char* ModelKeyOf(CheckpointLayout layout) {
  return layout == CheckpointLayout::kLegacyCapcmWeights ||
                 layout == CheckpointLayout::kLegacyCapcmCheckpoint
             ? "net"
             : "model";
}

}  // namespace caoa
