// Internal to scenario/: the parsed TOML tree of a scenario — where each node came from (file
// and line, or a command-line override), overrides ("key.path=value") applied to the tree, and a
// checked reader that records which keys a table may hold so an unknown key is reported with
// the valid ones. Includes toml++, so only .cc files include it: scenario's own, and the stage
// option readers of study files (ident/identify_stage.cc).
#pragma once

#include <toml++/toml.h>

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "vibiso/scenario/disturbance.h"
#include "vibiso/scenario/scenario.h"

namespace vibiso::scenario_internal {

// Parses TOML text; a syntax error is an InputError "<origin>:<line>:<column>: <what>".
toml::table ParseToml(const std::string& text, const std::string& origin);

// Applies one override to the tree (see ScenarioOverride). A malformed assignment or a path that
// cannot be followed (a value where a table is needed, an index past the end) is a UsageError
// starting with the override's label.
void ApplyOverride(toml::table& root, const ScenarioOverride& override_);

// Throws the error for a problem at `node`: InputError "<file>:<line>: <message>" when the node
// came from the document, UsageError "<label>: <message>" when it came from an override.
// `document` names the text when the node carries no source (an empty document).
[[noreturn]] void FailAt(const toml::node* node, const std::string& document,
                         const std::string& message);

// A numeric range for messages and checks: [lo, hi], either end open.
struct Range {
  double lo;
  double hi;
  bool lo_open = false;
  bool hi_open = false;
  std::string unit;  // printed after the range
  bool Contains(double v) const;
  std::string Text() const;  // e.g. "[0, 500) Hz"
};
Range AtLeast(double lo, const std::string& unit);             // [lo, inf)
Range Above(double lo, const std::string& unit);               // (lo, inf)
Range Between(double lo, double hi, const std::string& unit);  // [lo, hi]
Range BelowNyquist(double nyquist, const std::string& what);   // [0, nyquist)
Range AnyFinite(const std::string& unit);

// Reads one table of the schema. Every accessor registers its key as valid for this table;
// Finish() then rejects any other key present. Key paths in messages use the override syntax
// (disturbance.tones.0.amplitude), so a user can copy them into --set.
class TomlTableReader {
 public:
  TomlTableReader(const toml::table* table, std::string path, std::string document);

  bool Has(std::string_view key) const;
  const toml::node* Node(std::string_view key) const;  // nullptr when absent
  const toml::table* table() const { return table_; }
  std::string KeyPath(std::string_view key) const;

  double Number(std::string_view key, double fallback, const Range& range);
  double RequiredNumber(std::string_view key, const Range& range);
  std::int64_t Integer(std::string_view key, std::int64_t fallback, std::int64_t lo,
                       std::int64_t hi);
  std::string String(std::string_view key, const std::string& fallback);
  // A string that must be one of `allowed`.
  std::string Choice(std::string_view key, const std::string& fallback,
                     const std::vector<std::string>& allowed);
  // A list of numbers; `count` > 0 requires that length (a scalar is then broadcast to it).
  // Absent: `fallback` (or a required-key error when fallback is nullopt).
  std::vector<double> Numbers(std::string_view key, size_t count,
                              const std::optional<std::vector<double>>& fallback,
                              const Range& range);
  std::vector<std::int64_t> Integers(std::string_view key,
                                     const std::vector<std::int64_t>& fallback, std::int64_t lo,
                                     std::int64_t hi);
  // [[t, f], ...]: at least one pair, t non-decreasing and finite, f in `frequency`.
  std::vector<ProfilePoint> Profile(std::string_view key, const Range& frequency);
  // A sub-table (nullptr when absent); an array of tables (empty when absent).
  const toml::table* Table(std::string_view key);
  std::vector<const toml::table*> Tables(std::string_view key);
  // Registers a key without reading it (read by other means, e.g. a parameter table).
  void Allow(std::string_view key);

  // Text appended to "valid keys in [table]" (e.g. " for type = \"prbs\"").
  void SetNote(std::string note) { note_ = std::move(note); }

  // Rejects keys that were not asked for: "<origin>: unknown key 'a.b'; valid keys in [a]: ...".
  void Finish() const;

  [[noreturn]] void Fail(std::string_view key, const std::string& message) const;
  [[noreturn]] void FailTable(const std::string& message) const;

 private:
  const toml::node* Get(std::string_view key);         // registers and returns
  std::string Describe(const toml::node& node) const;  // "a string", "an array", ...

  const toml::table* table_;  // may be null: an absent table reads as empty
  std::string path_;
  std::string document_;
  std::vector<std::string> allowed_;
  std::string note_;
};

}  // namespace vibiso::scenario_internal
