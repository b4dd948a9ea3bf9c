// Options structs (core/fields.h) as HDF5 attributes of a group, for the vibiso file schemas
// (docs/hdf5-schema.md): numbers as float64 or int64 attributes, booleans as int 0/1, enums and
// strings as strings, lists as float64 datasets, a NumberOrAuto as the number plus the int
// attribute <name>_auto. WriteFields writes every field; ReadFields reads every field, failing
// with the file, group and attribute when one is missing, of the wrong type, or outside the
// field's range. A field may be stored under another attribute name where the schema gave the
// name to something else first (vibiso.ff /melms: the option `mu` is `mu_option`, `mu` is the
// resolved step).
#pragma once

#include <cmath>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "vibiso/core/error.h"
#include "vibiso/core/fields.h"
#include "vibiso/core/format.h"
#include "vibiso/files/hdf5_util.h"

namespace vibiso::h5 {

// A field stored under another attribute name.
struct AttributeName {
  std::string_view field;
  std::string_view attribute;
};
using AttributeNames = std::vector<AttributeName>;

inline std::string AttributeFor(std::string_view field, const AttributeNames& names) {
  for (const AttributeName& n : names) {
    if (n.field == field) return std::string(n.attribute);
  }
  return std::string(field);
}

class AttributeFieldWriter {
 public:
  AttributeFieldWriter(const Group* group, AttributeNames names)
      : g_(group), names_(std::move(names)) {}
  template <typename T>
  void Visit(std::string_view name, T* value, const FieldInfo& info) {
    const std::string n = AttributeFor(name, names_);
    if constexpr (std::is_enum_v<T>) {
      g_->SetString(n, ToString(*value));
    } else if constexpr (std::is_same_v<T, bool>) {
      g_->SetInt(n, *value ? 1 : 0);
    } else if constexpr (std::is_integral_v<T>) {
      g_->SetInt(n, static_cast<int64_t>(*value));
    } else if constexpr (std::is_floating_point_v<T>) {
      g_->SetDouble(n, *value);
    } else if constexpr (std::is_same_v<T, std::string>) {
      g_->SetString(n, *value);
    } else {
      Eigen::VectorXd v(static_cast<Eigen::Index>(value->size()));
      for (size_t i = 0; i < value->size(); ++i) v(static_cast<Eigen::Index>(i)) = (*value)[i];
      Dataset d = g_->WriteVector(n, v);
      if (!info.unit.empty()) d.SetString("units", std::string(info.unit));
    }
  }
  template <typename T>
  void Visit(std::string_view name, OrAuto<T> value, const FieldInfo&) {
    const std::string n = AttributeFor(name, names_);
    if constexpr (std::is_integral_v<T>) {
      g_->SetInt(n, *value.value);
    } else {
      g_->SetDouble(n, *value.value);
    }
    g_->SetInt(n + "_auto", *value.automatic ? 1 : 0);
  }

 private:
  const Group* g_;
  AttributeNames names_;
};

class AttributeFieldReader {
 public:
  AttributeFieldReader(const Group* group, AttributeNames names)
      : g_(group), names_(std::move(names)) {}
  template <typename T>
  void Visit(std::string_view name, T* value, const FieldInfo& info) {
    const std::string n = AttributeFor(name, names_);
    if constexpr (std::is_enum_v<T>) {
      const std::string s = g_->GetString(n);
      if (!EnumFromName(s, value)) {
        throw InputError(g_->WhereAttr(n) + ": expected " + JoinChoices(EnumNames<T>()) +
                         ", got '" + s + "'");
      }
    } else if constexpr (std::is_same_v<T, bool>) {
      const int64_t v = g_->GetInt(n);
      if (v != 0 && v != 1) throw InputError(g_->WhereAttr(n) + ": expected 0 or 1");
      *value = v != 0;
    } else if constexpr (std::is_integral_v<T>) {
      const int64_t v = g_->GetInt(n);
      Check(n, static_cast<double>(v), info);
      *value = static_cast<T>(v);
    } else if constexpr (std::is_floating_point_v<T>) {
      *value = g_->GetDouble(n);
      Check(n, *value, info);
    } else if constexpr (std::is_same_v<T, std::string>) {
      *value = g_->GetString(n);
    } else {
      const Eigen::VectorXd v = g_->ReadVector(n);
      value->clear();
      for (Eigen::Index i = 0; i < v.size(); ++i) {
        Check(n, v(i), info);
        if constexpr (std::is_integral_v<typename T::value_type>) {
          if (v(i) != std::round(v(i))) {
            throw InputError(g_->Where() + "/" + n + ": expected whole numbers");
          }
        }
        value->push_back(static_cast<typename T::value_type>(v(i)));
      }
    }
  }
  template <typename T>
  void Visit(std::string_view name, OrAuto<T> value, const FieldInfo& info) {
    const std::string n = AttributeFor(name, names_);
    *value.automatic = g_->GetInt(n + "_auto") != 0;
    if constexpr (std::is_integral_v<T>) {
      Visit(name, value.value, info);  // the integer reader, with its checks
    } else {
      *value.value = g_->GetDouble(n);
      if (!*value.automatic) Check(n, *value.value, info);
    }
  }

 private:
  void Check(const std::string& name, double v, const FieldInfo& info) const {
    if (!info.range.Contains(v)) {
      throw InputError(g_->WhereAttr(name) + ": expected " + info.range.Text() +
                       (info.unit.empty() ? "" : " " + std::string(info.unit)) + ", got " +
                       ShortNumber(v, 15));
    }
  }
  const Group* g_;
  AttributeNames names_;
};

template <typename Options>
void WriteFields(const Group& group, const Options& options, AttributeNames names = {}) {
  AttributeFieldWriter w(&group, std::move(names));
  const_cast<Options&>(options).Serialize(&w);  // the writer only reads
}

template <typename Options>
void ReadFields(const Group& group, Options* options, AttributeNames names = {}) {
  AttributeFieldReader r(&group, std::move(names));
  options->Serialize(&r);
}

}  // namespace vibiso::h5
