#include "caoa/io/instance_masks.h"

#include <cmath>
#include <cstdio>
#include <limits>

#include "caoa/util/check.h"
#include "caoa/util/file.h"
#include "caoa/util/string.h"

namespace caoa {

std::vector<int> ReadInstanceMask(const std::string& mask_path, size_t num_vertices) {
  CAOA_CHECK_INPUT(num_vertices <= (uint64_t{1} << 32), mask_path,
                   "a scan of " << num_vertices << " vertices is over the limit of 2^32");
  // Each line is at least "0\n"; refuse files far larger than that could explain.
  const std::string text = ReadFileToString(mask_path, 16 * num_vertices + 1024);
  std::vector<int> vertices;
  size_t line = 0;
  size_t pos = 0;
  while (pos < text.size()) {
    size_t newline = text.find('\n', pos);
    if (newline == std::string::npos) newline = text.size();
    const std::string value = Trim(text.substr(pos, newline - pos));
    pos = newline + 1;
    if (value.empty() && pos >= text.size()) break;  // Trailing newline.
    CAOA_CHECK_INPUT(line < num_vertices, mask_path,
                     "has more than the scan's " << num_vertices << " vertex lines");
    CAOA_CHECK_INPUT(value == "0" || value == "1", mask_path,
                     "line " << line + 1 << ": expected 0 or 1, got '" << value << "'");
    if (value == "1") vertices.push_back(static_cast<int>(line));
    ++line;
  }
  CAOA_CHECK_INPUT(line == num_vertices, mask_path,
                   "has " << line << " lines but the scan has " << num_vertices << " vertices");
  return vertices;
}

std::vector<PredictedInstance> ReadInstancePredictions(const std::string& list_path,
                                                       size_t num_vertices) {
  const std::string text = ReadFileToString(list_path, 64 << 20);
  const std::string dir = Dirname(list_path);
  std::vector<PredictedInstance> instances;
  size_t total_vertices = 0;
  const std::vector<std::string> lines = Split(text, '\n');
  for (size_t i = 0; i < lines.size(); ++i) {
    const std::vector<std::string> fields = SplitWhitespace(lines[i]);
    if (fields.empty()) continue;
    CAOA_CHECK_INPUT(fields.size() == 3, list_path,
                     "line " << i + 1 << ": expected 'mask_file label_id confidence'");
    PredictedInstance instance;
    instance.mask_file = fields[0];
    const auto label = ParseInt(fields[1]);
    const auto confidence = ParseDouble(fields[2]);
    CAOA_CHECK_INPUT(label.has_value() && *label >= std::numeric_limits<int>::min() &&
                         *label <= std::numeric_limits<int>::max(),
                     list_path, "line " << i + 1 << ": bad label id");
    CAOA_CHECK_INPUT(instances.size() < kMaxPredictedInstances, list_path,
                     "line " << i + 1 << ": more than " << kMaxPredictedInstances << " masks");
    CAOA_CHECK_INPUT(confidence && std::isfinite(*confidence), list_path,
                     "line " << i + 1 << ": bad confidence");
    instance.label_id = static_cast<int>(*label);
    instance.confidence = *confidence;
    const std::string mask_path = JoinPaths(dir, instance.mask_file);
    CAOA_CHECK_INPUT(FileExists(mask_path), list_path,
                     "line " << i + 1 << ": mask file " << mask_path << " does not exist");
    instance.vertices = ReadInstanceMask(mask_path, num_vertices);
    total_vertices += instance.vertices.size();
    CAOA_CHECK_INPUT(total_vertices <= kMaxPredictedMaskVertices, list_path,
                     "line " << i + 1 << ": the masks set more than " << kMaxPredictedMaskVertices
                             << " vertices in total");
    instances.push_back(std::move(instance));
  }
  return instances;
}

void WriteInstancePredictions(const std::string& list_path,
                              const std::vector<PredictedInstance>& instances,
                              size_t num_vertices) {
  const std::string dir = Dirname(list_path);
  // The list goes last and an earlier one first: while the masks are replaced no list names them,
  // so a kill part-way leaves no list (`caoa segment --resume` redoes the scan).
  std::remove(list_path.c_str());
  std::string list;
  for (const PredictedInstance& instance : instances) {
    const std::string mask_path = JoinPaths(dir, instance.mask_file);
    CreateDirectories(Dirname(mask_path));
    std::string mask(2 * num_vertices, '\n');
    for (size_t v = 0; v < num_vertices; ++v) mask[2 * v] = '0';
    for (int v : instance.vertices) {
      CAOA_CHECK(v >= 0 && static_cast<size_t>(v) < num_vertices) << "mask vertex out of range";
      mask[2 * v] = '1';
    }
    WriteFileAtomic(mask_path, mask);
    char confidence[32];
    std::snprintf(confidence, sizeof(confidence), "%.6f", instance.confidence);
    list += instance.mask_file + " " + std::to_string(instance.label_id) + " " + confidence + "\n";
  }
  WriteFileAtomic(list_path, list);
}

}  // namespace caoa
