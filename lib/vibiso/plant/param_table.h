// Internal to plant/: a table of a Params struct's fields (name, member, valid range, unit), so
// the built-in registry can apply overrides by name, validate values and report every parameter.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <string>
#include <type_traits>
#include <variant>
#include <vector>

#include "vibiso/core/error.h"
#include "vibiso/core/format.h"
#include "vibiso/plant/plant_model.h"

namespace vibiso::plant_internal {

template <typename P>
struct ParamField {
  const char* name;
  std::variant<double P::*, int P::*, std::uint64_t P::*> member;
  double lo;  // valid range [lo, hi] (or (lo, hi] if lo_open)
  double hi;
  bool lo_open;      // true: value must be > lo (masses, stiffnesses, frequencies)
  const char* unit;  // SI unit of the value, "1" for dimensionless
};

constexpr double kInf = std::numeric_limits<double>::infinity();

template <typename P>
double GetField(const P& p, const ParamField<P>& f) {
  return std::visit([&](auto m) { return static_cast<double>(p.*m); }, f.member);
}

template <typename P>
std::string RangeText(const ParamField<P>& f) {
  std::string lo = f.lo == -kInf ? "-inf" : ShortNumber(f.lo);
  std::string hi = f.hi == kInf ? "inf" : ShortNumber(f.hi);
  return std::string(f.lo_open ? "(" : "[") + lo + ", " + hi + "]";
}

// Throws UsageError naming the parameter if a value is non-finite, out of range or (for integer
// fields) not an integer.
template <typename P>
void ValidateParams(const std::string& plant, const std::vector<ParamField<P>>& fields,
                    const P& p) {
  for (const auto& f : fields) {
    const double v = GetField(p, f);
    const bool ok = std::isfinite(v) && (f.lo_open ? v > f.lo : v >= f.lo) && v <= f.hi;
    if (!ok) {
      throw UsageError("plant '" + plant + "': parameter " + f.name + " = " + ShortNumber(v) +
                       " is not physical; expected a value in " + RangeText(f) + " " + f.unit);
    }
  }
}

template <typename P>
std::map<std::string, double> ParamsToMap(const std::vector<ParamField<P>>& fields, const P& p) {
  std::map<std::string, double> out;
  for (const auto& f : fields) out[f.name] = GetField(p, f);
  return out;
}

// Returns `defaults` with `overrides` applied by name. Unknown names and non-integer values for
// integer fields throw UsageError; range checks are left to ValidateParams.
template <typename P>
P ApplyOverrides(const std::string& plant, const std::vector<ParamField<P>>& fields, P p,
                 const ParamMap& overrides) {
  for (const auto& entry : overrides) {
    // Named copies, not a structured binding: the lambda below captures them, which C++17 (and
    // clang before 16) does not allow for structured bindings.
    const std::string& name = entry.first;
    const double value = entry.second;
    const ParamField<P>* field = nullptr;
    for (const auto& f : fields) {
      if (name == f.name) field = &f;
    }
    if (field == nullptr) {
      std::string valid;
      for (const auto& f : fields) valid += (valid.empty() ? "" : ", ") + std::string(f.name);
      throw UsageError("plant '" + plant + "': unknown parameter '" + name +
                       "'; valid parameters: " + valid);
    }
    std::visit(
        [&](auto m) {
          using T = std::remove_reference_t<decltype(p.*m)>;
          if constexpr (std::is_same_v<T, double>) {
            p.*m = value;
          } else {
            const bool integral = std::isfinite(value) && value == std::floor(value) &&
                                  value >= field->lo && value <= field->hi;
            if (!integral) {
              throw UsageError("plant '" + plant + "': parameter " + name + " = " +
                               ShortNumber(value) + " must be an integer in " + RangeText(*field));
            }
            p.*m = static_cast<T>(value);
          }
        },
        field->member);
  }
  return p;
}

}  // namespace vibiso::plant_internal
