#include "vibiso/core/option_values.h"

#include <cmath>
#include <cstdlib>
#include <sstream>
#include <vector>

#include "vibiso/core/error.h"

namespace vibiso {
namespace {

bool ParseNumber(const std::string& s, double* v) {
  char* end = nullptr;
  *v = std::strtod(s.c_str(), &end);
  return !s.empty() && end != s.c_str() && *end == '\0' && std::isfinite(*v);
}

}  // namespace

std::pair<std::optional<double>, std::optional<double>> ParseRange(const std::string& text,
                                                                   const std::string& option,
                                                                   const std::string& form,
                                                                   bool allow_empty) {
  const size_t colon = text.find(':');
  const std::string expected = option + ": expected " + form +
                               (allow_empty ? " (either may be empty)" : "") + ", got '" + text +
                               "'";
  if (colon == std::string::npos) throw UsageError(expected);
  std::pair<std::optional<double>, std::optional<double>> out;
  const std::string sides[2] = {text.substr(0, colon), text.substr(colon + 1)};
  for (int i = 0; i < 2; ++i) {
    double v = 0;
    if (sides[i].empty() && allow_empty) continue;
    if (!ParseNumber(sides[i], &v)) throw UsageError(expected);
    (i == 0 ? out.first : out.second) = v;
  }
  return out;
}

Eigen::VectorXd ParsePerChannel(const std::string& text, Eigen::Index m, const std::string& option,
                                bool allow_none, bool positive) {
  if (allow_none && text == "none") return Eigen::VectorXd::Zero(m);
  std::vector<double> values;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    double v = 0;
    if (!ParseNumber(item, &v) || v < 0 || (positive && v == 0)) {
      throw UsageError(option + ": expected " + (allow_none ? "'none', " : "") + "a value " +
                       (positive ? "> 0" : ">= 0") + " or " + std::to_string(m) +
                       " comma-separated values, got '" + text + "'");
    }
    values.push_back(v);
  }
  if (values.size() == 1) return Eigen::VectorXd::Constant(m, values[0]);
  if (static_cast<Eigen::Index>(values.size()) != m) {
    throw UsageError(option + ": expected 1 or " + std::to_string(m) +
                     " values (one per actuator), got " + std::to_string(values.size()));
  }
  return Eigen::Map<Eigen::VectorXd>(values.data(), m);
}

}  // namespace vibiso
