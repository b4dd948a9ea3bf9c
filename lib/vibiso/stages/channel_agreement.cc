#include "vibiso/stages/channel_agreement.h"

#include <cmath>
#include <cstdlib>
#include <sstream>

#include "vibiso/core/error.h"
#include "vibiso/core/format.h"

namespace vibiso {
namespace {

// SI prefix of a unit and its base: ("mV") -> (1e-3, "V"); a unit without a known prefix is its
// own base with factor 1.
std::pair<double, std::string> SplitPrefix(const std::string& unit) {
  static const std::pair<const char*, double> kPrefixes[] = {
      {"p", 1e-12}, {"n", 1e-9}, {"u", 1e-6}, {"\xC2\xB5", 1e-6}, {"m", 1e-3},
      {"c", 1e-2},  {"k", 1e3},  {"M", 1e6},  {"G", 1e9}};
  for (const auto& [p, f] : kPrefixes) {
    const std::string prefix = p;
    if (unit.size() > prefix.size() && unit.compare(0, prefix.size(), prefix) == 0) {
      return {f, unit.substr(prefix.size())};
    }
  }
  return {1.0, unit};
}

}  // namespace

double PrefixFactor(const std::string& a, const std::string& b) {
  if (a.empty() || b.empty() || a == b) return 0.0;
  const auto [fa, ba] = SplitPrefix(a);
  const auto [fb, bb] = SplitPrefix(b);
  if (ba == bb) return fa / fb;
  // One side may be the bare base ("V") that SplitPrefix left whole; compare bases both ways.
  if (ba == b) return fa;
  if (bb == a) return 1.0 / fb;
  return 0.0;
}

std::string CheckChannelsAgree(const ChannelGroupRef& a, const ChannelGroupRef& b, bool allow_units,
                               const std::string& flag) {
  const auto& an = *a.names;
  const auto& bn = *b.names;
  if (an.size() != bn.size()) {
    throw InputError(a.file + " and " + b.file + ": " + a.group + " have " +
                     std::to_string(an.size()) + " and " + std::to_string(bn.size()) + " channels");
  }
  for (std::size_t i = 0; i < an.size(); ++i) {
    if (an[i] != bn[i]) {
      throw InputError(a.file + " and " + b.file + ": " + a.group + " channel " +
                       std::to_string(i + 1) + " is '" + an[i] + "' in one and '" + bn[i] +
                       "' in the other (the design and model must come from a log with the same "
                       "channels)");
    }
  }
  std::string mismatched;
  for (std::size_t i = 0; i < an.size(); ++i) {
    const std::string ua = i < a.units->size() ? (*a.units)[i] : "";
    const std::string ub = i < b.units->size() ? (*b.units)[i] : "";
    if (ua.empty() || ub.empty() || ua == ub) continue;
    if (!allow_units) {
      const double factor = PrefixFactor(ua, ub);
      const std::string hint = factor != 0.0
                                   ? "; " + flag + " --unit-scale " + a.group.substr(0, 1) + "=" +
                                         ShortNumber(factor) + " converts " + a.file
                                   : "; " + flag + " accepts it";
      throw InputError(a.file + " and " + b.file + ": " + a.group + " channel '" + an[i] +
                       "' is in " + ua + " in one and " + ub + " in the other" + hint);
    }
    if (!mismatched.empty()) mismatched += ", ";
    mismatched += an[i] + " " + ua + " vs " + ub;
  }
  if (mismatched.empty()) return "";
  return a.group + " units differ between " + a.file + " and " + b.file + " (" + mismatched +
         "), accepted by " + flag;
}

std::map<std::string, double> ParseUnitScales(const std::string& text, const std::string& option) {
  std::map<std::string, double> out;
  std::stringstream list(text);
  std::string item;
  while (std::getline(list, item, ',')) {
    const std::size_t eq = item.find('=');
    const std::string group = eq == std::string::npos ? "" : item.substr(0, eq);
    const std::string value = eq == std::string::npos ? "" : item.substr(eq + 1);
    if (group != "y" && group != "u" && group != "x") {
      throw UsageError(option + ": expected GROUP=FACTOR with GROUP y, u or x, got '" + item + "'");
    }
    char* end = nullptr;
    const double f = std::strtod(value.c_str(), &end);
    if (value.empty() || *end != '\0' || !std::isfinite(f) || f == 0.0) {
      throw UsageError(option + ": expected a finite nonzero factor for " + group + ", got '" +
                       item + "'");
    }
    if (!out.emplace(group, f).second) {
      throw UsageError(option + ": " + group + " is given twice in '" + text + "'");
    }
  }
  return out;
}

}  // namespace vibiso
