// The one file convention of every network (SEM, OCAM, retrieval, CAPCM), for weights and for
// training checkpoints alike. A file is a LibTorch archive holding
//   caoa_network_format  int, kNetworkFileFormat
//   network_kind         string ("sem", "ocam", "retrieval", "capcm")
//   options/<name>       int, double or string: what the network is rebuilt from
//   epoch                int, finished epochs (0 for exported weights)
//   seed                 int (optional): the run's seed, checked on resume
//   history, history_columns  double table + comma-joined names (optional): the epoch records
//   model                the module's parameters and buffers
//   optimizer            the optimizer state (optional: training checkpoints only)
// Files written before this convention (models/caoa/*.pt among them) are read by the legacy
// readers of nn/legacy_checkpoint.h; new files are written in this convention only.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace torch {
namespace nn {
class Module;
}
namespace optim {
class Optimizer;
}
}  // namespace torch

namespace caoa {

constexpr int64_t kNetworkFileFormat = 1;

// A network's options by name.
struct NetworkOptionValues {
  std::map<std::string, int64_t> ints;
  std::map<std::string, double> doubles;
  std::map<std::string, std::string> strings;

  bool operator==(const NetworkOptionValues& other) const;
  bool operator!=(const NetworkOptionValues& other) const { return !(*this == other); }
  // The value of `key`; InputError naming `path` when it is missing.
  int64_t Int(const std::string& key, const std::string& path) const;
  double Double(const std::string& key, const std::string& path) const;
  std::string String(const std::string& key, const std::string& path) const;
  // "name=value" pairs in name order, separated by spaces.
  std::string ToString() const;
};

// Epoch records kept in a checkpoint, one row per epoch.
struct CheckpointHistory {
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;
};

enum class CheckpointLayout {
  kCurrent,                // The convention above.
  kLegacyAlign,            // SEM / OCAM / retrieval before: "kind" + positional "config".
  kLegacyCapcmWeights,     // CAPCM weights.pt before: "capcm_weights_version", "capcm_options/".
  kLegacyCapcmCheckpoint,  // CAPCM checkpoint.pt before: "capcm_checkpoint_version", "history".
};
const char* CheckpointLayoutName(CheckpointLayout layout);

// Everything in a file but the tensors.
struct CheckpointHeader {
  std::string kind;
  NetworkOptionValues options;
  int epoch = 0;
  std::optional<uint64_t> seed;
  CheckpointHistory history;
  bool has_optimizer = false;  // Read only (Save writes the optimizer when one is given).
  CheckpointLayout layout = CheckpointLayout::kCurrent;  // Read only: Save writes kCurrent.
};

// Writes `header`, the module and (when given) the optimizer state in the convention above, to a
// temporary name renamed over `path` (util/file.h): a killed job leaves the previous file.
void SaveCheckpoint(const std::string& path, const CheckpointHeader& header,
                    const torch::nn::Module& module, torch::optim::Optimizer* optimizer);

// The header of a file of any layout. Throws InputError naming the file when it is missing,
// unreadable or no network file, or when `expected_kind` is not empty and the file holds another
// network kind.
CheckpointHeader ReadCheckpointHeader(const std::string& path,
                                      const std::string& expected_kind = "");

// Loads the weights into `module` (built from the header's options) and, when `optimizer` is
// given, the optimizer state; returns the header. Throws InputError naming the file as
// ReadCheckpointHeader does, and when the tensors do not fit the module or the file has no
// optimizer state.
CheckpointHeader LoadCheckpoint(const std::string& path, const std::string& expected_kind,
                                torch::nn::Module& module, torch::optim::Optimizer* optimizer);

// Throws InputError naming the file unless `header` was written with `options` (resume).
void CheckSameOptions(const std::string& path, const CheckpointHeader& header,
                      const NetworkOptionValues& options, const std::string& advice);

// What `caoa weights-info` prints of a file: kind, options, epoch and ModuleFingerprint() of the
// stored parameters and buffers (equal for equal networks, whatever the layout).
struct WeightsInfo {
  CheckpointHeader header;
  std::string fingerprint;
  int64_t num_tensors = 0;
  int64_t num_values = 0;
};
WeightsInfo DescribeWeightsFile(const std::string& path);
// Several lines: the path, then one "key: value" line per field.
std::string FormatWeightsInfo(const std::string& path, const WeightsInfo& info);

}  // namespace caoa
