// Options structs (core/fields.h) in study-file TOML: ReadFields fills an options struct from a
// table of a study file, checking each key's type and range (errors name the file and line, or
// the --set override, and the key path) and rejecting keys the struct does not declare;
// FieldsToToml writes every field, losslessly (toml++ writes doubles so they read back to the
// same value), for provenance.
//
// Only .cc files include this header (it includes toml++ through files/toml_tree.h).
#pragma once

#include <algorithm>
#include <limits>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

#include "vibiso/core/fields.h"
#include "vibiso/files/toml_tree.h"

namespace vibiso {

// Reads the fields present in the table; absent ones keep their values.
class TomlFieldReader {
 public:
  explicit TomlFieldReader(scenario_internal::TomlTableReader* table) : table_(table) {}
  template <typename T>
  void Visit(std::string_view name, T* value, const FieldInfo& info);
  void Visit(std::string_view name, NumberOrAuto value, const FieldInfo& info);
  void Visit(std::string_view name, IntegerOrAuto value, const FieldInfo& info);

 private:
  scenario_internal::Range RangeOf(const FieldInfo& info) const;
  scenario_internal::TomlTableReader* table_;
};

// Writes every field into a toml::table.
class TomlFieldWriter {
 public:
  explicit TomlFieldWriter(toml::table* out) : out_(out) {}
  template <typename T>
  void Visit(std::string_view name, T* value, const FieldInfo&);
  void Visit(std::string_view name, NumberOrAuto value, const FieldInfo&);
  void Visit(std::string_view name, IntegerOrAuto value, const FieldInfo&);

 private:
  toml::table* out_;
};

// Reads `options` from `table` and rejects unknown keys (TomlTableReader::Finish).
template <typename Options>
void ReadFields(scenario_internal::TomlTableReader* table, Options* options) {
  TomlFieldReader r(table);
  options->Serialize(&r);
  table->Finish();
}

// "[<table>]\n" and every field as "key = value" lines, in declaration order.
template <typename Options>
std::string FieldsToToml(const Options& options, const std::string& table) {
  toml::table fields;
  TomlFieldWriter w(&fields);
  const_cast<Options&>(options).Serialize(&w);  // the writer only reads
  toml::table root;
  root.insert(table, std::move(fields));
  std::ostringstream s;
  s << toml::toml_formatter(root,
                            toml::toml_formatter::default_flags & ~toml::format_flags::indentation);
  return s.str() + "\n";
}

// --- implementation -------------------------------------------------------------------------

template <typename T>
void TomlFieldReader::Visit(std::string_view name, T* value, const FieldInfo& info) {
  auto& r = *table_;
  if constexpr (std::is_same_v<T, bool>) {
    r.Allow(name);
    if (const toml::node* b = r.Node(name); b != nullptr) {
      if (!b->is_boolean()) r.Fail(name, "expected true or false");
      *value = b->as_boolean()->get();
    }
  } else if constexpr (std::is_enum_v<T>) {
    const std::string v = r.Choice(name, ToString(*value), EnumNames<T>());
    EnumFromName(v, value);
  } else if constexpr (std::is_integral_v<T>) {
    // The integer range of the field, inside what T holds (and what a double converts back
    // from without overflow: |x| <= 2^62).
    constexpr double kLimit = 4611686018427387904.0;
    const double lo = std::max({info.range.lo + (info.range.lo_open ? 1 : 0),
                                static_cast<double>(std::numeric_limits<T>::min()), -kLimit});
    const double hi = std::min({info.range.hi - (info.range.hi_open ? 1 : 0),
                                static_cast<double>(std::numeric_limits<T>::max()), kLimit});
    *value = static_cast<T>(
        r.Integer(name, *value, static_cast<std::int64_t>(lo), static_cast<std::int64_t>(hi)));
  } else if constexpr (std::is_floating_point_v<T>) {
    *value = r.Number(name, *value, RangeOf(info));
  } else if constexpr (std::is_same_v<T, std::string>) {
    *value = r.String(name, *value);
  } else if constexpr (std::is_same_v<T, std::vector<double>>) {
    *value = r.Numbers(name, 0, *value, RangeOf(info));
  } else if constexpr (std::is_same_v<T, std::vector<int>>) {
    std::vector<std::int64_t> fallback(value->begin(), value->end());
    const auto v = r.Integers(name, fallback,
                              static_cast<std::int64_t>(std::max(info.range.lo, -2147483648.0)),
                              static_cast<std::int64_t>(std::min(info.range.hi, 2147483647.0)));
    value->assign(v.begin(), v.end());
  } else {
    static_assert(sizeof(T) == 0, "unsupported field type");
  }
}

template <typename T>
void TomlFieldWriter::Visit(std::string_view name, T* value, const FieldInfo&) {
  if constexpr (std::is_enum_v<T>) {
    out_->insert(name, ToString(*value));
  } else if constexpr (std::is_same_v<T, bool> || std::is_same_v<T, std::string>) {
    out_->insert(name, *value);
  } else if constexpr (std::is_integral_v<T>) {
    out_->insert(name, static_cast<std::int64_t>(*value));
  } else if constexpr (std::is_floating_point_v<T>) {
    out_->insert(name, static_cast<double>(*value));
  } else {
    toml::array a;
    for (const auto& v : *value) {
      if constexpr (std::is_integral_v<std::decay_t<decltype(v)>>) {
        a.push_back(static_cast<std::int64_t>(v));
      } else {
        a.push_back(static_cast<double>(v));
      }
    }
    out_->insert(name, std::move(a));
  }
}

}  // namespace vibiso
