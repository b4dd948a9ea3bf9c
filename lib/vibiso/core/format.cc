#include "vibiso/core/format.h"

#include <charconv>
#include <cmath>
#include <cstdio>

namespace vibiso {

std::string ShortNumber(double v, int significant) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", significant, v);
  return buf;
}

std::string RoundTripNumber(double v) {
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, res.ptr);
}

std::string FormatNumber(double v) {
  std::string s = RoundTripNumber(v);
  if (std::isfinite(v) && s.find_first_of(".eE") == std::string::npos) s += ".0";
  return s;
}

}  // namespace vibiso
