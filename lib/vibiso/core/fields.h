// One field list per options struct: each options struct declares its fields once, beside the
// members, in a member template
//
//   template <typename Archive>
//   void Serialize(Archive* a) {
//     a->Visit("taps", &taps, {"samples", "coefficients per FIR", AtLeast(1)});
//     a->Visit("mu", &mu, {"1/unit^2", "adaptation rate; 0 = from the bound", AtLeast(0)});
//     rls.Serialize(a);  // a nested struct's fields join this level (flat keys)
//   }
//
// (after Drake's Serialize(Archive*)), and every place that reads or writes options walks that
// one list with an archive: the study-file TOML reader and the provenance writer
// (files/field_toml.h), the HDF5 attributes (files/field_hdf5.h), the JSON summaries
// (FieldsToJson below) and the range checks (FieldsInRange). Adding an option to a method
// touches its struct, its algorithm and, for a dedicated flag, one CLI line.
//
// A field's type is one of: bool, int, std::int64_t (Eigen::Index), double, std::string,
// std::vector<double>, std::vector<int>, an enum class E with EnumCount<E> and ToString(E)
// (the names of its values 0 .. count - 1), or a NumberOrAuto (a number, or the word "auto").
#pragma once

#include <cstdint>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace vibiso {

// A field's valid range, [lo, hi] with either end open or infinite. Lists check each element.
struct FieldRange {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false;
  bool hi_open = false;
  bool infinite = false;  // +inf is in the range (a bound that does not exist, e.g. 1 / 0)
  bool Contains(double v) const;
  std::string Text() const;  // "[1, inf)", "(0, 1]", "any"
};
FieldRange AtLeast(double lo);             // [lo, inf)
FieldRange Above(double lo);               // (lo, inf)
FieldRange Between(double lo, double hi);  // [lo, hi]
FieldRange Fraction();                     // (0, 1)
FieldRange AnyValue();                     // (-inf, inf), finite
FieldRange AtLeastOrInfinite(double lo);   // [lo, inf], +inf included (results, not options)

// What a field says of itself: unit ("" for counts and ratios), one line of help, its range.
struct FieldInfo {
  std::string_view unit;
  std::string_view help;
  FieldRange range = AnyValue();
};

// The number of values of an enum class used as a field (values 0 .. count - 1, named by
// ToString). Specialised beside the enum.
template <typename E>
struct EnumCount;

// A field that is a number or the word "auto": *automatic says which; *value keeps the number.
// T is double (NumberOrAuto) or int (IntegerOrAuto).
template <typename T>
struct OrAuto {
  T* value;
  bool* automatic;
};
using NumberOrAuto = OrAuto<double>;
using IntegerOrAuto = OrAuto<int>;

// The names of an enum field's values, in order.
template <typename E>
std::vector<std::string> EnumNames() {
  std::vector<std::string> names;
  for (int i = 0; i < EnumCount<E>::value; ++i) names.push_back(ToString(static_cast<E>(i)));
  return names;
}
// The value named `name`; false when there is none.
template <typename E>
bool EnumFromName(const std::string& name, E* value) {
  for (int i = 0; i < EnumCount<E>::value; ++i) {
    if (ToString(static_cast<E>(i)) == name) {
      *value = static_cast<E>(i);
      return true;
    }
  }
  return false;
}
// "a, b or c".
std::string JoinChoices(const std::vector<std::string>& names);

// Checks every field of `options` against its range (and lists element by element). On failure
// sets *why to "<prefix><name>: expected <range>, got <value>" and returns false.
class FieldRangeChecker {
 public:
  explicit FieldRangeChecker(std::string prefix) : prefix_(std::move(prefix)) {}
  template <typename T>
  void Visit(std::string_view name, T* value, const FieldInfo& info) {
    if constexpr (std::is_arithmetic_v<T> && !std::is_same_v<T, bool>) {
      Check(name, static_cast<double>(*value), info);
    } else if constexpr (std::is_same_v<T, std::vector<double>> ||
                         std::is_same_v<T, std::vector<int>>) {
      for (const auto& v : *value) Check(name, static_cast<double>(v), info);
    }
  }
  template <typename T>
  void Visit(std::string_view name, OrAuto<T> value, const FieldInfo& info) {
    if (!*value.automatic) Check(name, static_cast<double>(*value.value), info);
  }
  bool ok() const { return why_.empty(); }
  const std::string& why() const { return why_; }

 private:
  void Check(std::string_view name, double v, const FieldInfo& info);
  std::string prefix_;
  std::string why_;  // the first failure
};

template <typename Options>
bool FieldsInRange(const Options& options, const std::string& prefix, std::string* why) {
  FieldRangeChecker c(prefix);
  const_cast<Options&>(options).Serialize(&c);  // the checker only reads
  if (!c.ok() && why != nullptr) *why = c.why();
  return c.ok();
}

// Writes every field as a JSON member (enums by name, NumberOrAuto as the number or "auto",
// non-finite numbers as null).
class JsonFieldWriter {
 public:
  explicit JsonFieldWriter(nlohmann::json* out) : out_(out) {}
  template <typename T>
  void Visit(std::string_view name, T* value, const FieldInfo&) {
    if constexpr (std::is_enum_v<T>) {
      (*out_)[std::string(name)] = ToString(*value);
    } else if constexpr (std::is_floating_point_v<T>) {
      (*out_)[std::string(name)] = Number(*value);
    } else {
      (*out_)[std::string(name)] = *value;
    }
  }
  template <typename T>
  void Visit(std::string_view name, OrAuto<T> value, const FieldInfo&) {
    (*out_)[std::string(name)] =
        *value.automatic ? nlohmann::json("auto")
                         : (std::is_integral_v<T> ? nlohmann::json(*value.value)
                                                  : Number(static_cast<double>(*value.value)));
  }

 private:
  static nlohmann::json Number(double v);
  nlohmann::json* out_;
};

template <typename Options>
nlohmann::json FieldsToJson(const Options& options) {
  nlohmann::json j = nlohmann::json::object();
  JsonFieldWriter w(&j);
  const_cast<Options&>(options).Serialize(&w);  // the writer only reads
  return j;
}

// The names of the fields, in declaration order (for messages listing valid keys).
class FieldNameLister {
 public:
  template <typename T>
  void Visit(std::string_view name, T*, const FieldInfo&) {
    names.emplace_back(name);
  }
  template <typename T>
  void Visit(std::string_view name, OrAuto<T>, const FieldInfo&) {
    names.emplace_back(name);
  }
  std::vector<std::string> names;
};

template <typename Options>
std::vector<std::string> FieldNames(const Options& options) {
  FieldNameLister l;
  const_cast<Options&>(options).Serialize(&l);
  return l.names;
}

}  // namespace vibiso
