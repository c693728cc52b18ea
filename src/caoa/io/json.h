// JSON helpers on nlohmann::json that turn every parse or schema problem into an InputError
// naming the file and the JSON location ("aligned_models[3].trs.rotation: expected 4 numbers").
// Include only from .cc files: nlohmann/json.hpp is a large header.
#pragma once

#include <array>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>

#include <Eigen/Core>

#include "caoa/util/check.h"

namespace caoa {

using Json = nlohmann::json;

// Largest JSON file read unless told otherwise: 256 MiB. A parsed document takes up to about 20
// times its size in memory (a file of "[[],[],...]"), typical files 3-6 times; the largest real
// inputs (Scan2CAD full_annotations.json, a ScanNet segs.json) are tens of MB.
constexpr uint64_t kDefaultMaxJsonBytes = 256ull << 20;

// Parses a whole file (or text); throws InputError with the parser's position on malformed JSON.
Json ReadJsonFile(const std::string& path, uint64_t max_bytes = kDefaultMaxJsonBytes);
Json ParseJsonText(const std::string& text, const std::string& path_for_errors);
// Atomic write, pretty-printed with `indent` spaces (-1 = compact).
void WriteJsonFile(const std::string& path, const Json& json, int indent = 1);

// Typed field access: `where` is the JSON location used in messages.
const Json& RequireField(const Json& object, const char* key, const std::string& path,
                         const std::string& where);
std::string RequireString(const Json& value, const std::string& path, const std::string& where);
double RequireNumber(const Json& value, const std::string& path, const std::string& where);
long long RequireInteger(const Json& value, const std::string& path, const std::string& where);
// An integer in [min_value, max_value] (ids, counts, indices stored as int).
int RequireInt(const Json& value, const std::string& path, const std::string& where,
               int min_value = std::numeric_limits<int>::min(),
               int max_value = std::numeric_limits<int>::max());
// An array of exactly N finite numbers.
template <int N>
Eigen::Matrix<double, N, 1> RequireVector(const Json& value, const std::string& path,
                                          const std::string& where) {
  Eigen::Matrix<double, N, 1> out;
  if (!value.is_array() || value.size() != N) {
    throw InputError(path, where + ": expected an array of " + std::to_string(N) + " numbers");
  }
  for (int i = 0; i < N; ++i) out[i] = RequireNumber(value[i], path, where);
  return out;
}

}  // namespace caoa
