#include "vibiso/files/field_toml.h"

namespace vibiso {

scenario_internal::Range TomlFieldReader::RangeOf(const FieldInfo& info) const {
  return scenario_internal::Range{info.range.lo, info.range.hi, info.range.lo_open,
                                  info.range.hi_open, std::string(info.unit)};
}

void TomlFieldReader::Visit(std::string_view name, NumberOrAuto value, const FieldInfo& info) {
  auto& r = *table_;
  if (const toml::node* t = r.Node(name); t != nullptr && t->is_string()) {
    if (r.String(name, "") != "auto") {
      r.Fail(name, "expected a number in " + RangeOf(info).Text() + " or \"auto\"");
    }
    *value.automatic = true;
  } else if (t != nullptr) {
    *value.value = r.Number(name, *value.value, RangeOf(info));
    *value.automatic = false;
  } else {
    r.Allow(name);
  }
}

void TomlFieldReader::Visit(std::string_view name, IntegerOrAuto value, const FieldInfo& info) {
  auto& r = *table_;
  if (const toml::node* t = r.Node(name); t != nullptr && t->is_string()) {
    if (r.String(name, "") != "auto") {
      r.Fail(name, "expected a whole number in " + RangeOf(info).Text() + " or \"auto\"");
    }
    *value.automatic = true;
  } else if (t != nullptr) {
    int v = *value.value;
    Visit(name, &v, info);  // the integer reader, with the field's range
    *value.value = v;
    *value.automatic = false;
  } else {
    r.Allow(name);
  }
}

void TomlFieldWriter::Visit(std::string_view name, IntegerOrAuto value, const FieldInfo&) {
  if (*value.automatic) {
    out_->insert(name, "auto");
  } else {
    out_->insert(name, static_cast<std::int64_t>(*value.value));
  }
}

void TomlFieldWriter::Visit(std::string_view name, NumberOrAuto value, const FieldInfo&) {
  if (*value.automatic) {
    out_->insert(name, "auto");
  } else {
    out_->insert(name, *value.value);
  }
}

}  // namespace vibiso
