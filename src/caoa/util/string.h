// Small string helpers with strict number parsing (no silent zeros from garbage).
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace caoa {

std::string Trim(const std::string& text);
std::vector<std::string> Split(const std::string& text, char delimiter);
// Splits on runs of spaces and tabs, dropping empty fields.
std::vector<std::string> SplitWhitespace(const std::string& text);
bool StartsWith(const std::string& text, const std::string& prefix);
bool EndsWith(const std::string& text, const std::string& suffix);
std::string ToLower(std::string text);
// The first `limit` names joined by ", ", then "and N more" when there are more (log lines).
std::string JoinNamesForLog(const std::vector<std::string>& names, size_t limit = 10);

// Whole-string parses; std::nullopt on any trailing garbage, overflow or empty input.
std::optional<double> ParseDouble(const std::string& text);
std::optional<long long> ParseInt(const std::string& text);

}  // namespace caoa
