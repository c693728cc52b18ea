// Names of enum values from one table per enum, so that a Name() and its Parse() cannot drift
// apart:
//
//   constexpr EnumName<AlignMethod> kAlignMethodNames[] = {
//       {AlignMethod::kCaoa, "caoa"}, {AlignMethod::kFpfh, "fpfh"}, {AlignMethod::kShot, "shot"}};
//   const char* AlignMethodName(AlignMethod m) { return EnumNameOr(kAlignMethodNames, m, "caoa"); }
//   AlignMethod ParseAlignMethod(const std::string& name) {
//     return ParseEnum(kAlignMethodNames, name, "--method", "method");
//   }
#pragma once

#include <cctype>
#include <cstddef>
#include <optional>
#include <string>

#include "caoa/util/check.h"

namespace caoa {

template <typename E>
struct EnumName {
  E value;
  const char* name;
};

// The name of `value`, or `fallback` when the table lacks it (a value cast from a bad integer).
template <typename E, size_t N>
const char* EnumNameOr(const EnumName<E> (&table)[N], E value, const char* fallback) {
  for (const EnumName<E>& entry : table) {
    if (entry.value == value) return entry.name;
  }
  return fallback;
}

// The name of `value`; CHECK-fails with "unknown <type_name> <integer>" when the table lacks it.
template <typename E, size_t N>
const char* EnumNameOrDie(const EnumName<E> (&table)[N], E value, const char* type_name) {
  const char* name = EnumNameOr(table, value, nullptr);
  CAOA_CHECK(name != nullptr) << "unknown " << type_name << " " << static_cast<long long>(value);
  return name;
}

// The value called `name` (compared ASCII case-insensitively when `ignore_case`), if any.
template <typename E, size_t N>
std::optional<E> FindEnum(const EnumName<E> (&table)[N], const std::string& name,
                          bool ignore_case = false) {
  const auto same = [ignore_case](const std::string& a, const char* b) {
    if (!ignore_case) return a == b;
    size_t i = 0;
    for (; i < a.size() && b[i] != '\0'; ++i) {
      if (std::tolower(static_cast<unsigned char>(a[i])) !=
          std::tolower(static_cast<unsigned char>(b[i]))) {
        return false;
      }
    }
    return i == a.size() && b[i] == '\0';
  };
  for (const EnumName<E>& entry : table) {
    if (same(name, entry.name)) return entry.value;
  }
  return std::nullopt;
}

// The names in table order as an English list: "a", "a or b", "a, b or c".
template <typename E, size_t N>
std::string EnumNameList(const EnumName<E> (&table)[N]) {
  std::string list;
  for (size_t i = 0; i < N; ++i) {
    if (i > 0) list += i + 1 == N ? " or " : ", ";
    list += table[i].name;
  }
  return list;
}

// The value called `name`; otherwise throws
// InputError(path, "unknown <what> '<name>' (<list_prefix><the names, as EnumNameList>)").
template <typename E, size_t N>
E ParseEnum(const EnumName<E> (&table)[N], const std::string& name, const std::string& path,
            const std::string& what, const std::string& list_prefix = "") {
  const std::optional<E> value = FindEnum(table, name);
  if (!value) {
    throw InputError(
        path, "unknown " + what + " '" + name + "' (" + list_prefix + EnumNameList(table) + ")");
  }
  return *value;
}

}  // namespace caoa
