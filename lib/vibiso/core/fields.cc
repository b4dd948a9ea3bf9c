#include "vibiso/core/fields.h"

#include <cmath>

#include "vibiso/core/format.h"

namespace vibiso {

bool FieldRange::Contains(double v) const {
  if (std::isnan(v)) return false;
  if (lo_open ? !(v > lo) : !(v >= lo)) return false;
  if (hi_open ? !(v < hi) : !(v <= hi)) return false;
  // An unbounded range still wants a finite value (no option takes infinity) unless it says so.
  return std::isfinite(v) || (infinite && v > 0);
}

std::string FieldRange::Text() const {
  if (std::isinf(lo) && std::isinf(hi)) return "a finite number";
  auto end = [](double v) {
    return std::isinf(v) ? std::string(v < 0 ? "-inf" : "inf") : ShortNumber(v, 15);
  };
  return std::string(lo_open || std::isinf(lo) ? "(" : "[") + end(lo) + ", " + end(hi) +
         (hi_open || (std::isinf(hi) && !infinite) ? ")" : "]");
}

FieldRange AtLeast(double lo) { return {lo, std::numeric_limits<double>::infinity()}; }
FieldRange Above(double lo) { return {lo, std::numeric_limits<double>::infinity(), true, false}; }
FieldRange Between(double lo, double hi) { return {lo, hi}; }
FieldRange Fraction() { return {0.0, 1.0, true, true}; }
FieldRange AnyValue() { return {}; }
FieldRange AtLeastOrInfinite(double lo) {
  FieldRange r = AtLeast(lo);
  r.infinite = true;
  return r;
}

std::string JoinChoices(const std::vector<std::string>& names) {
  std::string s;
  for (size_t i = 0; i < names.size(); ++i) {
    if (i > 0) s += i + 1 == names.size() ? " or " : ", ";
    s += names[i];
  }
  return s;
}

void FieldRangeChecker::Check(std::string_view name, double v, const FieldInfo& info) {
  if (!why_.empty() || info.range.Contains(v)) return;
  why_ = prefix_ + std::string(name) + ": expected " + info.range.Text() +
         (info.unit.empty() ? "" : " " + std::string(info.unit)) + ", got " + ShortNumber(v, 15);
}

nlohmann::json JsonFieldWriter::Number(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}

}  // namespace vibiso
