#include "caoa/nn/checkpoint.h"

#include <torch/script.h>
#include <torch/torch.h>

#include <algorithm>
#include <sstream>

#include "caoa/nn/legacy_checkpoint.h"
#include "caoa/nn/tensor_util.h"
#include "caoa/util/check.h"
#include "caoa/util/file.h"
#include "caoa/util/string.h"

namespace caoa {
namespace {

constexpr char kOptionPrefix[] = "options/";

torch::serialize::InputArchive OpenArchive(const std::string& path) {
  CAOA_CHECK_INPUT(FileExists(path), path, "weights / checkpoint file not found");
  torch::serialize::InputArchive archive;
  try {
    archive.load_from(path);
  } catch (const c10::Error& error) {
    throw InputError(path,
                     std::string("not a LibTorch archive: ") + error.what_without_backtrace());
  } catch (const std::exception& error) {
    throw InputError(path, std::string("not a LibTorch archive: ") + error.what());
  }
  return archive;
}

bool HasKey(const std::vector<std::string>& keys, const std::string& key) {
  return std::find(keys.begin(), keys.end(), key) != keys.end();
}

std::string JoinWithCommas(const std::vector<std::string>& names) {
  std::string text;
  for (const std::string& name : names) text += (text.empty() ? "" : ",") + name;
  return text;
}

NetworkOptionValues ReadOptions(torch::serialize::InputArchive* archive,
                                const std::vector<std::string>& keys, const std::string& path) {
  NetworkOptionValues options;
  const std::string prefix = kOptionPrefix;
  for (const std::string& key : keys) {
    if (key.compare(0, prefix.size(), prefix) != 0) continue;
    const std::string name = key.substr(prefix.size());
    c10::IValue value;
    archive->try_read(key, value);
    if (value.isInt()) {
      options.ints[name] = value.toInt();
    } else if (value.isDouble()) {
      options.doubles[name] = value.toDouble();
    } else if (value.isString()) {
      options.strings[name] = value.toStringRef();
    } else {
      throw InputError(path, "option '" + name + "' is no int, double or string");
    }
  }
  return options;
}

CheckpointHistory ReadHistory(torch::serialize::InputArchive* archive, const std::string& path) {
  CheckpointHistory history;
  c10::IValue columns;
  torch::Tensor table;
  CAOA_CHECK_INPUT(archive->try_read("history_columns", columns) && columns.isString() &&
                       archive->try_read("history", table, /*is_buffer=*/true),
                   path, "bad training history");
  history.columns = Split(columns.toStringRef(), ',');
  const torch::Tensor rows = table.to(torch::kDouble).contiguous();
  const int64_t width = static_cast<int64_t>(history.columns.size());
  CAOA_CHECK_INPUT(rows.dim() == 2 && rows.size(1) == width, path, "bad training history");
  for (int64_t i = 0; i < rows.size(0); ++i) {
    const double* row = rows.data_ptr<double>() + width * i;
    history.rows.emplace_back(row, row + width);
  }
  return history;
}

// The header of a file in the current convention.
void ReadCurrentHeader(torch::serialize::InputArchive* archive,
                       const std::vector<std::string>& keys, const std::string& path,
                       CheckpointHeader* header) {
  c10::IValue format, kind, epoch, seed;
  CAOA_CHECK_INPUT(archive->try_read("caoa_network_format", format) && format.isInt() &&
                       format.toInt() == kNetworkFileFormat,
                   path,
                   "network file format " << (format.isInt() ? format.toInt() : -1)
                                          << ", this build reads " << kNetworkFileFormat);
  CAOA_CHECK_INPUT(archive->try_read("network_kind", kind) && kind.isString(), path,
                   "no network kind");
  CAOA_CHECK_INPUT(archive->try_read("epoch", epoch) && epoch.isInt(), path, "no epoch");
  header->kind = kind.toStringRef();
  header->epoch = static_cast<int>(epoch.toInt());
  header->options = ReadOptions(archive, keys, path);
  if (HasKey(keys, "seed")) {
    CAOA_CHECK_INPUT(archive->try_read("seed", seed) && seed.isInt(), path, "bad seed");
    header->seed = static_cast<uint64_t>(seed.toInt());
  }
  if (HasKey(keys, "history")) header->history = ReadHistory(archive, path);
  header->has_optimizer = HasKey(keys, "optimizer");
  header->layout = CheckpointLayout::kCurrent;
}

CheckpointHeader ReadHeader(torch::serialize::InputArchive* archive, const std::string& path,
                            const std::string& expected_kind) {
  CheckpointHeader header;
  std::vector<std::string> keys;
  try {
    keys = archive->keys();
  } catch (const c10::Error& error) {
    throw InputError(path, std::string("not a network file: ") + error.what_without_backtrace());
  }
  if (HasKey(keys, "caoa_network_format")) {
    ReadCurrentHeader(archive, keys, path, &header);
  } else if (!ReadLegacyHeader(archive, keys, path, &header)) {
    throw InputError(path, "not a caoa weights / checkpoint file (no network kind)");
  }
  CAOA_CHECK_INPUT(expected_kind.empty() || header.kind == expected_kind, path,
                   "checkpoint of a " << header.kind << " network, expected " << expected_kind);
  return header;
}

torch::Tensor HistoryTable(const CheckpointHistory& history) {
  const int64_t width = static_cast<int64_t>(history.columns.size());
  torch::Tensor table =
      torch::zeros({static_cast<int64_t>(history.rows.size()), width}, torch::kDouble);
  auto rows = table.accessor<double, 2>();
  for (size_t i = 0; i < history.rows.size(); ++i) {
    CAOA_CHECK_EQ(static_cast<int64_t>(history.rows[i].size()), width);
    for (int64_t c = 0; c < width; ++c) rows[i][c] = history.rows[i][c];
  }
  return table;
}

}  // namespace

bool NetworkOptionValues::operator==(const NetworkOptionValues& other) const {
  return ints == other.ints && doubles == other.doubles && strings == other.strings;
}

int64_t NetworkOptionValues::Int(const std::string& key, const std::string& path) const {
  const auto found = ints.find(key);
  CAOA_CHECK_INPUT(found != ints.end(), path, "no integer option '" << key << "'");
  return found->second;
}

double NetworkOptionValues::Double(const std::string& key, const std::string& path) const {
  const auto found = doubles.find(key);
  CAOA_CHECK_INPUT(found != doubles.end(), path, "no floating-point option '" << key << "'");
  return found->second;
}

std::string NetworkOptionValues::String(const std::string& key, const std::string& path) const {
  const auto found = strings.find(key);
  CAOA_CHECK_INPUT(found != strings.end(), path, "no string option '" << key << "'");
  return found->second;
}

std::string NetworkOptionValues::ToString() const {
  std::map<std::string, std::string> all;
  for (const auto& [name, value] : ints) all[name] = std::to_string(value);
  for (const auto& [name, value] : doubles) {
    std::ostringstream text;
    text.precision(17);
    text << value;
    all[name] = text.str();
  }
  for (const auto& [name, value] : strings) all[name] = value;
  std::string text;
  for (const auto& [name, value] : all) text += (text.empty() ? "" : " ") + name + "=" + value;
  return text;
}

const char* CheckpointLayoutName(CheckpointLayout layout) {
  switch (layout) {
    case CheckpointLayout::kCurrent:
      return "current";
    case CheckpointLayout::kLegacyAlign:
      return "legacy align";
    case CheckpointLayout::kLegacyCapcmWeights:
      return "legacy CAPCM weights";
    case CheckpointLayout::kLegacyCapcmCheckpoint:
      return "legacy CAPCM checkpoint";
  }
  return "?";
}

void SaveCheckpoint(const std::string& path, const CheckpointHeader& header,
                    const torch::nn::Module& module, torch::optim::Optimizer* optimizer) {
  torch::serialize::OutputArchive archive;
  archive.write("caoa_network_format", c10::IValue(kNetworkFileFormat));
  archive.write("network_kind", c10::IValue(header.kind));
  for (const auto& [name, value] : header.options.ints) {
    archive.write(kOptionPrefix + name, c10::IValue(value));
  }
  for (const auto& [name, value] : header.options.doubles) {
    archive.write(kOptionPrefix + name, c10::IValue(value));
  }
  for (const auto& [name, value] : header.options.strings) {
    archive.write(kOptionPrefix + name, c10::IValue(value));
  }
  archive.write("epoch", c10::IValue(static_cast<int64_t>(header.epoch)));
  if (header.seed) archive.write("seed", c10::IValue(static_cast<int64_t>(*header.seed)));
  if (!header.history.columns.empty()) {
    archive.write("history", HistoryTable(header.history), /*is_buffer=*/true);
    archive.write("history_columns", c10::IValue(JoinWithCommas(header.history.columns)));
  }
  torch::serialize::OutputArchive model_archive;
  module.save(model_archive);
  archive.write("model", model_archive);
  if (optimizer != nullptr) {
    torch::serialize::OutputArchive optimizer_archive;
    optimizer->save(optimizer_archive);
    archive.write("optimizer", optimizer_archive);
  }
  std::ostringstream bytes;
  archive.save_to(bytes);
  WriteFileAtomic(path, bytes.str());
}

CheckpointHeader ReadCheckpointHeader(const std::string& path, const std::string& expected_kind) {
  torch::serialize::InputArchive archive = OpenArchive(path);
  return ReadHeader(&archive, path, expected_kind);
}

CheckpointHeader LoadCheckpoint(const std::string& path, const std::string& expected_kind,
                                torch::nn::Module& module, torch::optim::Optimizer* optimizer) {
  torch::serialize::InputArchive archive = OpenArchive(path);
  const CheckpointHeader header = ReadHeader(&archive, path, expected_kind);
  CAOA_CHECK_INPUT(optimizer == nullptr || header.has_optimizer, path,
                   "no optimizer state (a weights file, not a training checkpoint)");
  try {
    torch::serialize::InputArchive model_archive;
    archive.read(ModelKeyOf(header.layout), model_archive);
    module.load(model_archive);
    if (optimizer != nullptr) {
      torch::serialize::InputArchive optimizer_archive;
      archive.read("optimizer", optimizer_archive);
      optimizer->load(optimizer_archive);
    }
  } catch (const c10::Error& error) {
    throw InputError(path, std::string("checkpoint does not match the network: ") +
                               error.what_without_backtrace());
  }
  return header;
}

void CheckSameOptions(const std::string& path, const CheckpointHeader& header,
                      const NetworkOptionValues& options, const std::string& advice) {
  CAOA_CHECK_INPUT(header.options == options, path,
                   "checkpoint of a " << header.kind << " network with other options ("
                                      << header.options.ToString() << "); " << advice);
}

WeightsInfo DescribeWeightsFile(const std::string& path) {
  WeightsInfo info;
  info.header = ReadCheckpointHeader(path);
  // The stored module as TorchScript sees it: the same names, and parameters and buffers in the
  // order Module::save wrote them, which is the order of ModuleFingerprint.
  std::vector<std::pair<std::string, torch::Tensor>> parameters, buffers;
  try {
    const torch::jit::Module file = torch::jit::load(path);
    const torch::jit::Module model = file.attr(ModelKeyOf(info.header.layout)).toModule();
    for (const auto& item : model.named_parameters())
      parameters.emplace_back(item.name, item.value);
    for (const auto& item : model.named_buffers()) buffers.emplace_back(item.name, item.value);
  } catch (const c10::Error& error) {
    throw InputError(path, std::string("unreadable weights: ") + error.what_without_backtrace());
  }
  for (const auto* list : {&parameters, &buffers}) {
    for (const auto& item : *list) {
      ++info.num_tensors;
      info.num_values += item.second.numel();
    }
  }
  info.fingerprint = TensorsFingerprint(parameters, buffers);
  return info;
}

std::string FormatWeightsInfo(const std::string& path, const WeightsInfo& info) {
  const CheckpointHeader& h = info.header;
  std::ostringstream text;
  text << path << "\n"
       << "  kind: " << h.kind << "\n"
       << "  layout: " << CheckpointLayoutName(h.layout) << "\n"
       << "  options: " << h.options.ToString() << "\n"
       << "  epoch: " << h.epoch << "\n";
  if (h.seed) text << "  seed: " << *h.seed << "\n";
  if (!h.history.columns.empty()) text << "  history: " << h.history.rows.size() << " epochs\n";
  text << "  optimizer state: " << (h.has_optimizer ? "yes" : "no") << "\n"
       << "  tensors: " << info.num_tensors << " (" << info.num_values << " values)\n"
       << "  fingerprint: " << info.fingerprint << "\n";
  return text.str();
}

}  // namespace caoa
