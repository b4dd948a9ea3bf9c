#include "vibiso/files/toml_tree.h"

#include <cmath>
#include <limits>

#include "vibiso/core/error.h"
#include "vibiso/core/toml_text.h"

namespace vibiso::scenario_internal {
namespace {

// Source paths of nodes made by an override start with this byte, so an error can tell a
// command-line value from one in the document even if a file is named like a flag.
constexpr char kOverrideMark = '\x01';

const toml::source_region* FindSource(const toml::node* node) {
  if (node == nullptr) return nullptr;
  if (node->source().path) return &node->source();
  // Tables and arrays created to hold an override have no source: use the first descendant's.
  if (const toml::table* t = node->as_table()) {
    for (const auto& [k, v] : *t) {
      if (const auto* s = FindSource(&v)) return s;
    }
  } else if (const toml::array* a = node->as_array()) {
    for (const auto& v : *a) {
      if (const auto* s = FindSource(&v)) return s;
    }
  }
  return nullptr;
}

bool IsIndex(const std::string& s) {
  if (s.empty() || s.size() > 9) return false;
  for (char c : s) {
    if (c < '0' || c > '9') return false;
  }
  return true;
}

std::string TomlTrim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t");
  return s.substr(b, e - b + 1);
}

// Moves the parsed value of `text` (or `text` as a string when it is not a TOML value) out of a
// one-key document whose source is the override's label. Text that is not even a TOML string
// (invalid UTF-8, control characters) is a UsageError: toml++'s parse_error must not escape.
toml::table ParseOverrideValue(const std::string& text, const std::string& label) {
  const std::string source = std::string(1, kOverrideMark) + label;
  try {
    return toml::parse("v = " + text, source);
  } catch (const toml::parse_error&) {
  }
  try {
    return toml::parse("v = " + TomlQuote(text), source);
  } catch (const toml::parse_error& e) {
    throw UsageError(label + ": the value is neither a TOML value nor text (" +
                     std::string(e.description()) + ")");
  }
}

template <typename Container, typename Pos>
void PlaceValue(toml::table& holder, Container& dest, Pos pos, bool append) {
  toml::node* value = holder.get("v");
  value->visit([&](auto& v) {
    if constexpr (std::is_same_v<Container, toml::table>) {
      dest.insert_or_assign(pos, std::move(v));
    } else if (append) {
      dest.push_back(std::move(v));
    } else {
      dest.replace(dest.cbegin() + static_cast<std::ptrdiff_t>(pos), std::move(v));
    }
  });
}

}  // namespace

toml::table ParseToml(const std::string& text, const std::string& origin) {
  try {
    return toml::parse(text, origin);
  } catch (const toml::parse_error& e) {
    throw InputError(origin + ":" + std::to_string(e.source().begin.line) + ":" +
                     std::to_string(e.source().begin.column) +
                     ": malformed TOML: " + std::string(e.description()));
  }
}

void ApplyOverride(toml::table& root, const ScenarioOverride& o) {
  const std::string& label = o.label.empty() ? o.assignment : o.label;
  const auto eq = o.assignment.find('=');
  if (eq == std::string::npos) {
    throw UsageError(label + ": expected key.path=value, e.g. disturbance.tones.0.amplitude=2");
  }
  const std::string path = TomlTrim(o.assignment.substr(0, eq));
  const std::string value_text = TomlTrim(o.assignment.substr(eq + 1));
  std::vector<std::string> keys;
  size_t start = 0;
  while (true) {
    const auto dot = path.find('.', start);
    keys.push_back(path.substr(start, dot == std::string::npos ? std::string::npos : dot - start));
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  for (const auto& k : keys) {
    if (k.empty()) throw UsageError(label + ": empty key in path '" + path + "'");
  }
  if (value_text.empty()) throw UsageError(label + ": no value after '='");
  toml::table holder = ParseOverrideValue(value_text, label);

  toml::node* cur = &root;
  std::string walked;
  for (size_t i = 0; i < keys.size(); ++i) {
    const std::string& key = keys[i];
    const bool last = i + 1 == keys.size();
    const bool next_is_index = !last && IsIndex(keys[i + 1]);
    const std::string here = walked.empty() ? key : walked + "." + key;
    if (toml::table* t = cur->as_table()) {
      if (last) {
        PlaceValue(holder, *t, key, false);
        return;
      }
      toml::node* child = t->get(key);
      if (child == nullptr) {
        if (next_is_index) {
          child = &t->insert_or_assign(key, toml::array{}).first->second;
        } else {
          child = &t->insert_or_assign(key, toml::table{}).first->second;
        }
      }
      cur = child;
    } else if (toml::array* a = cur->as_array()) {
      if (!IsIndex(key)) {
        throw UsageError(label + ": '" + walked +
                         "' is an array; expected an index (0, 1, ...) "
                         "after it, got '" +
                         key + "'");
      }
      const size_t idx = std::stoul(key);
      if (idx > a->size()) {
        throw UsageError(label + ": index " + key + " is past the end of '" + walked + "' (" +
                         std::to_string(a->size()) + " elements; index " +
                         std::to_string(a->size()) + " appends one)");
      }
      if (last) {
        PlaceValue(holder, *a, idx, idx == a->size());
        return;
      }
      if (idx == a->size()) {
        if (next_is_index) {
          a->push_back(toml::array{});
        } else {
          a->push_back(toml::table{});
        }
      }
      cur = a->get(idx);
    } else {
      throw UsageError(label + ": '" + walked + "' is a value, not a table or array, so '" + here +
                       "' cannot be set");
    }
    walked = here;
  }
}

void FailAt(const toml::node* node, const std::string& document, const std::string& message) {
  const toml::source_region* src = FindSource(node);
  if (src != nullptr && !src->path->empty() && (*src->path)[0] == kOverrideMark) {
    throw UsageError(src->path->substr(1) + ": " + message);
  }
  if (src != nullptr) {
    throw InputError(*src->path + ":" + std::to_string(src->begin.line) + ": " + message);
  }
  throw InputError(document + ": " + message);
}

// ---------------------------------------------------------------------------------------------

bool Range::Contains(double v) const {
  if (!std::isfinite(v)) return false;
  if (lo_open ? !(v > lo) : !(v >= lo)) return false;
  if (hi_open ? !(v < hi) : !(v <= hi)) return false;
  return true;
}

std::string Range::Text() const {
  const std::string a = std::isinf(lo) ? "-inf" : FormatNumber(lo);
  const std::string b = std::isinf(hi) ? "inf" : FormatNumber(hi);
  std::string t = std::string(lo_open || std::isinf(lo) ? "(" : "[") + a + ", " + b +
                  (hi_open || std::isinf(hi) ? ")" : "]");
  return unit.empty() ? t : t + " " + unit;
}

Range AtLeast(double lo, const std::string& unit) {
  return {lo, std::numeric_limits<double>::infinity(), false, true, unit};
}
Range Above(double lo, const std::string& unit) {
  return {lo, std::numeric_limits<double>::infinity(), true, true, unit};
}
Range Between(double lo, double hi, const std::string& unit) {
  return {lo, hi, false, false, unit};
}
Range BelowNyquist(double nyquist, const std::string& what) {
  return {0.0, nyquist, false, true, "Hz (" + what + ")"};
}
Range AnyFinite(const std::string& unit) {
  const double inf = std::numeric_limits<double>::infinity();
  return {-inf, inf, true, true, unit};
}

// ---------------------------------------------------------------------------------------------

TomlTableReader::TomlTableReader(const toml::table* table, std::string path, std::string document)
    : table_(table), path_(std::move(path)), document_(std::move(document)) {}

bool TomlTableReader::Has(std::string_view key) const { return Node(key) != nullptr; }

const toml::node* TomlTableReader::Node(std::string_view key) const {
  return table_ == nullptr ? nullptr : table_->get(key);
}

std::string TomlTableReader::KeyPath(std::string_view key) const {
  return path_.empty() ? std::string(key) : path_ + "." + std::string(key);
}

void TomlTableReader::Allow(std::string_view key) {
  for (const auto& a : allowed_) {
    if (a == key) return;
  }
  allowed_.emplace_back(key);
}

const toml::node* TomlTableReader::Get(std::string_view key) {
  Allow(key);
  return Node(key);
}

std::string TomlTableReader::Describe(const toml::node& n) const {
  if (n.is_string()) return "a string";
  if (n.is_integer()) return "an integer";
  if (n.is_floating_point()) return "a number";
  if (n.is_boolean()) return "a boolean";
  if (n.is_array()) return "an array";
  if (n.is_table()) return "a table";
  return "a date/time";
}

void TomlTableReader::Fail(std::string_view key, const std::string& message) const {
  const toml::node* n = Node(key);
  FailAt(n != nullptr ? n : table_, document_, KeyPath(key) + ": " + message);
}

void TomlTableReader::FailTable(const std::string& message) const {
  FailAt(table_, document_, (path_.empty() ? std::string("scenario") : path_) + ": " + message);
}

namespace {

bool AsNumber(const toml::node& n, double* out) {
  if (const auto* i = n.as_integer()) {
    *out = static_cast<double>(i->get());
    return true;
  }
  if (const auto* f = n.as_floating_point()) {
    *out = f->get();
    return true;
  }
  return false;
}

std::string Unit(const Range& r) { return r.unit.empty() ? "" : " (" + r.unit + ")"; }

}  // namespace

double TomlTableReader::Number(std::string_view key, double fallback, const Range& range) {
  const toml::node* n = Get(key);
  if (n == nullptr) return fallback;
  double v = 0;
  if (!AsNumber(*n, &v)) Fail(key, "expected a number" + Unit(range) + ", got " + Describe(*n));
  if (!range.Contains(v)) {
    Fail(key, "value " + FormatNumber(v) + " is out of range; expected " + range.Text());
  }
  return v;
}

double TomlTableReader::RequiredNumber(std::string_view key, const Range& range) {
  if (!Has(key)) {
    Allow(key);
    FailTable("missing required key '" + std::string(key) + "' (a number in " + range.Text() + ")");
  }
  return Number(key, 0.0, range);
}

std::int64_t TomlTableReader::Integer(std::string_view key, std::int64_t fallback, std::int64_t lo,
                                  std::int64_t hi) {
  const toml::node* n = Get(key);
  if (n == nullptr) return fallback;
  const auto* i = n->as_integer();
  if (i == nullptr) Fail(key, "expected an integer, got " + Describe(*n));
  const std::int64_t v = i->get();
  if (v < lo || v > hi) {
    Fail(key, "value " + std::to_string(v) + " is out of range; expected an integer in [" +
                  std::to_string(lo) + ", " + std::to_string(hi) + "]");
  }
  return v;
}

std::string TomlTableReader::String(std::string_view key, const std::string& fallback) {
  const toml::node* n = Get(key);
  if (n == nullptr) return fallback;
  const auto* s = n->as_string();
  if (s == nullptr) Fail(key, "expected a string, got " + Describe(*n));
  return s->get();
}

std::string TomlTableReader::Choice(std::string_view key, const std::string& fallback,
                                const std::vector<std::string>& allowed) {
  const std::string v = String(key, fallback);
  for (const auto& a : allowed) {
    if (a == v) return v;
  }
  std::string list;
  for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + std::string("\"") + a + "\"";
  Fail(key, "unknown value \"" + v + "\"; expected one of " + list);
}

std::vector<double> TomlTableReader::Numbers(std::string_view key, size_t count,
                                         const std::optional<std::vector<double>>& fallback,
                                         const Range& range) {
  const toml::node* n = Get(key);
  if (n == nullptr) {
    if (!fallback) {
      FailTable("missing required key '" + std::string(key) + "' (numbers in " + range.Text() +
                ")");
    }
    return *fallback;
  }
  std::vector<double> out;
  double v = 0;
  if (AsNumber(*n, &v)) {
    if (count == 0)
      out = {v};
    else
      out.assign(count, v);
  } else if (const auto* a = n->as_array()) {
    for (size_t i = 0; i < a->size(); ++i) {
      if (!AsNumber(*a->get(i), &v)) {
        Fail(key, "element " + std::to_string(i) + ": expected a number" + Unit(range) + ", got " +
                      Describe(*a->get(i)));
      }
      out.push_back(v);
    }
    if (count > 0 && out.size() != count) {
      Fail(key, "expected " + std::to_string(count) + " numbers (or one for all), got " +
                    std::to_string(out.size()));
    }
  } else {
    Fail(key, "expected a number or an array of numbers" + Unit(range) + ", got " + Describe(*n));
  }
  for (size_t i = 0; i < out.size(); ++i) {
    if (!range.Contains(out[i])) {
      Fail(key, "element " + std::to_string(i) + " = " + FormatNumber(out[i]) +
                    " is out of range; expected " + range.Text());
    }
  }
  return out;
}

std::vector<std::int64_t> TomlTableReader::Integers(std::string_view key,
                                                const std::vector<std::int64_t>& fallback,
                                                std::int64_t lo, std::int64_t hi) {
  const toml::node* n = Get(key);
  if (n == nullptr) return fallback;
  std::vector<std::int64_t> out;
  auto check = [&](const toml::node& e, const std::string& what) {
    const auto* i = e.as_integer();
    if (i == nullptr) Fail(key, what + "expected an integer, got " + Describe(e));
    if (i->get() < lo || i->get() > hi) {
      Fail(key, what + "value " + std::to_string(i->get()) + " is out of range; expected [" +
                    std::to_string(lo) + ", " + std::to_string(hi) + "]");
    }
    out.push_back(i->get());
  };
  if (const auto* a = n->as_array()) {
    for (size_t i = 0; i < a->size(); ++i) check(*a->get(i), "element " + std::to_string(i) + ": ");
  } else {
    check(*n, "");
  }
  return out;
}

std::vector<ProfilePoint> TomlTableReader::Profile(std::string_view key, const Range& frequency) {
  const toml::node* n = Get(key);
  if (n == nullptr) FailTable("missing required key '" + std::string(key) + "'");
  const auto* a = n->as_array();
  if (a == nullptr || a->empty()) {
    Fail(key, "expected an array of [t_s, f_hz] pairs, e.g. [[0, 60], [2, 60], [2.5, 90]]");
  }
  std::vector<ProfilePoint> out;
  for (size_t i = 0; i < a->size(); ++i) {
    const auto* pair = a->get(i)->as_array();
    double t = 0, f = 0;
    if (pair == nullptr || pair->size() != 2 || !AsNumber(*pair->get(0), &t) ||
        !AsNumber(*pair->get(1), &f)) {
      Fail(key, "element " + std::to_string(i) + ": expected a pair [t_s, f_hz] of numbers");
    }
    if (!std::isfinite(t)) Fail(key, "element " + std::to_string(i) + ": time is not finite");
    if (!frequency.Contains(f)) {
      Fail(key, "element " + std::to_string(i) + ": frequency " + FormatNumber(f) +
                    " is out of range; expected " + frequency.Text());
    }
    if (!out.empty() && t < out.back().t_s) {
      Fail(key, "element " + std::to_string(i) + ": time " + FormatNumber(t) +
                    " s is before the previous breakpoint's " + FormatNumber(out.back().t_s) +
                    " s; times must not decrease");
    }
    out.push_back({t, f});
  }
  return out;
}

const toml::table* TomlTableReader::Table(std::string_view key) {
  const toml::node* n = Get(key);
  if (n == nullptr) return nullptr;
  const auto* t = n->as_table();
  if (t == nullptr) Fail(key, "expected a table, got " + Describe(*n));
  return t;
}

std::vector<const toml::table*> TomlTableReader::Tables(std::string_view key) {
  const toml::node* n = Get(key);
  std::vector<const toml::table*> out;
  if (n == nullptr) return out;
  const auto* a = n->as_array();
  if (a == nullptr)
    Fail(key, "expected an array of tables ([[" + KeyPath(key) + "]]), got " + Describe(*n));
  for (size_t i = 0; i < a->size(); ++i) {
    const auto* t = a->get(i)->as_table();
    if (t == nullptr) {
      FailAt(a->get(i), document_,
             KeyPath(key) + "." + std::to_string(i) + ": expected a table, got " +
                 Describe(*a->get(i)));
    }
    out.push_back(t);
  }
  return out;
}

void TomlTableReader::Finish() const {
  if (table_ == nullptr) return;
  for (const auto& [k, v] : *table_) {
    bool ok = false;
    for (const auto& a : allowed_) ok = ok || a == k.str();
    if (ok) continue;
    std::string list;
    for (const auto& a : allowed_) list += (list.empty() ? "" : ", ") + a;
    const std::string where =
        path_.empty() ? "valid top-level keys" : "valid keys in [" + path_ + "]" + note_;
    FailAt(&v, document_,
           "unknown key '" + KeyPath(k.str()) + "'; " + where + ": " +
               (list.empty() ? "(none)" : list));
  }
}

}  // namespace vibiso::scenario_internal
