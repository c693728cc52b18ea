#include "caoa/io/json.h"

#include <cmath>

#include "caoa/util/check.h"
#include "caoa/util/file.h"

namespace caoa {

Json ParseJsonText(const std::string& text, const std::string& path) {
  CAOA_CHECK_INPUT(!text.empty(), path, "empty file (expected JSON)");
  try {
    return Json::parse(text);
  } catch (const Json::parse_error& error) {
    throw InputError(path, StrCat("invalid JSON at byte ", error.byte, ": ", error.what()));
  } catch (const Json::exception& error) {
    // Not only parse_error: a number too large for a double ("1e400") is out_of_range.406.
    throw InputError(path, StrCat("invalid JSON: ", error.what()));
  }
}

Json ReadJsonFile(const std::string& path, uint64_t max_bytes) {
  return ParseJsonText(ReadFileToString(path, max_bytes), path);
}

void WriteJsonFile(const std::string& path, const Json& json, int indent) {
  std::string text = json.dump(indent);
  text += '\n';
  WriteFileAtomic(path, text);
}

const Json& RequireField(const Json& object, const char* key, const std::string& path,
                         const std::string& where) {
  CAOA_CHECK_INPUT(object.is_object(), path, where << ": expected an object");
  const auto it = object.find(key);
  CAOA_CHECK_INPUT(it != object.end(), path, where << ": missing field '" << key << "'");
  return *it;
}

std::string RequireString(const Json& value, const std::string& path, const std::string& where) {
  CAOA_CHECK_INPUT(value.is_string(), path, where << ": expected a string");
  return value.get<std::string>();
}

double RequireNumber(const Json& value, const std::string& path, const std::string& where) {
  CAOA_CHECK_INPUT(value.is_number(), path, where << ": expected a number");
  const double number = value.get<double>();
  CAOA_CHECK_INPUT(std::isfinite(number), path, where << ": non-finite number");
  return number;
}

long long RequireInteger(const Json& value, const std::string& path, const std::string& where) {
  CAOA_CHECK_INPUT(value.is_number_integer(), path, where << ": expected an integer");
  CAOA_CHECK_INPUT(!value.is_number_unsigned() ||
                       value.get<unsigned long long>() <=
                           static_cast<unsigned long long>(std::numeric_limits<long long>::max()),
                   path, where << ": integer " << value.dump() << " is out of range");
  return value.get<long long>();
}

int RequireInt(const Json& value, const std::string& path, const std::string& where,
               int min_value, int max_value) {
  const long long number = RequireInteger(value, path, where);
  CAOA_CHECK_INPUT(number >= min_value && number <= max_value, path,
                   where << ": " << number << " is out of the range [" << min_value << ", "
                         << max_value << "]");
  return static_cast<int>(number);
}

}  // namespace caoa
