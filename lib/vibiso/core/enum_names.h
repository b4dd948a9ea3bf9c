// An enum's spellings (on the command line, in files and messages) as one array of names in the
// order of its values 0 .. N-1, so that ToString and the parser of each enum read the same list.
// The callers still word their own "unknown ..." messages (users and tests match on them).
#pragma once

#include <cassert>
#include <cstddef>
#include <optional>
#include <string>

namespace vibiso {

// The name of `value` in `names`, or `fallback` for a value past the end of the array.
template <typename Enum, std::size_t N>
const char* NameAt(const char* const (&names)[N], Enum value, const char* fallback) {
  const auto i = static_cast<std::size_t>(value);
  return i < N ? names[i] : fallback;
}

// The name of `value`, which every caller's table lists (asserted); "?" should a value past the
// end reach a build without assertions.
template <typename Enum, std::size_t N>
const char* CheckedNameAt(const char* const (&names)[N], Enum value) {
  const char* name = NameAt(names, value, nullptr);
  assert(name != nullptr);
  return name != nullptr ? name : "?";
}

// The value whose name is `name` (exact, case-sensitive match), or nullopt.
template <typename Enum, std::size_t N>
std::optional<Enum> ValueNamed(const char* const (&names)[N], const std::string& name) {
  for (std::size_t i = 0; i < N; ++i) {
    if (name == names[i]) return static_cast<Enum>(i);
  }
  return std::nullopt;
}

// ValueNamed for the parsers that report by return value: true and *out set when `name` is
// listed, false and *out untouched otherwise.
template <typename Enum, std::size_t N>
bool AssignValueNamed(const char* const (&names)[N], const std::string& name, Enum* out) {
  const std::optional<Enum> v = ValueNamed<Enum>(names, name);
  if (v) *out = *v;
  return v.has_value();
}

}  // namespace vibiso
