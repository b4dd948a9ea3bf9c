#include "vibiso/report/figure.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

#include "vibiso/core/error.h"

namespace vibiso {
namespace {

bool ValidName(const std::string& name) {
  if (name.empty()) return false;
  for (char c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c == '-';
    if (!ok) return false;
  }
  return true;
}

void CheckAxis(const Figure& f, const FigureAxis& a, const char* which) {
  const std::string where = "figure '" + f.name + "': " + which + " axis";
  if (a.label.empty()) throw UsageError(where + " has no label");
  if (a.unit.empty())
    throw UsageError(where + " '" + a.label + "' has no unit (use \"1\" if dimensionless)");
  if (a.log && a.min < a.max && a.min <= 0.0)
    throw UsageError(where + " is logarithmic but its range starts at " + std::to_string(a.min));
}

// One panel's checks; `where` names the figure (and the panel in a grid).
void CheckPanel(const Figure& f, const FigurePanel& p, const std::string& where) {
  CheckAxis(f, p.x, "x");
  CheckAxis(f, p.y, "y");
  if (p.series.empty()) throw UsageError(where + " has no series");
  static const char* kPositions[] = {"top right", "top left", "bottom right", "bottom left",
                                     "below"};
  bool known = false;
  for (const char* pos : kPositions) known = known || p.legend_position == pos;
  if (!known)
    throw UsageError(where + ": legend position '" + p.legend_position +
                     "'; expected top right, top left, bottom right, bottom left or below");
  for (std::size_t i = 0; i < p.series.size(); ++i) {
    const FigureSeries& s = p.series[i];
    const std::string at = where + ": series " + std::to_string(i) + " '" + s.label + "'";
    if (s.x.size() != s.y.size())
      throw UsageError(at + " has " + std::to_string(s.x.size()) + " x values but " +
                       std::to_string(s.y.size()) + " y values");
    bool any = false;
    for (std::size_t k = 0; k < s.x.size() && !any; ++k) {
      any = std::isfinite(s.x[k]) && std::isfinite(s.y[k]) && (!p.x.log || s.x[k] > 0.0) &&
            (!p.y.log || s.y[k] > 0.0);
    }
    if (!any) throw UsageError(at + " has no point that can be drawn");
  }
}

}  // namespace

std::vector<const FigurePanel*> Figure::Drawn() const {
  std::vector<const FigurePanel*> out;
  if (panels.empty()) {
    out.push_back(this);
  } else {
    for (const FigurePanel& p : panels) out.push_back(&p);
  }
  return out;
}

int Figure::Rows() const {
  const int n = static_cast<int>(Drawn().size()), c = std::max(1, columns);
  return (n + c - 1) / c;
}

void Figure::Check() const {
  if (!ValidName(name))
    throw UsageError("figure name '" + name + "': expected lowercase letters, digits, '_', '-'");
  if (panels.empty()) {
    CheckPanel(*this, *this, "figure '" + name + "'");
    return;
  }
  if (columns < 1)
    throw UsageError("figure '" + name + "': " + std::to_string(columns) +
                     " columns; expected at least 1");
  if (!series.empty())
    throw UsageError("figure '" + name + "' has panels and series of its own; expected one");
  for (std::size_t i = 0; i < panels.size(); ++i)
    CheckPanel(
        *this, panels[i],
        "figure '" + name + "' panel " + std::to_string(i + 1) + " '" + panels[i].title + "'");
}

std::string EngineeringNumber(double v) {
  if (!std::isfinite(v)) return "NaN";
  // Tick positions come from sums of steps: 1e-17 is 0.
  if (std::fabs(v) < 1e-300) return "0";
  const double a = std::fabs(v);
  auto trimmed = [](double m) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.3g", m);
    return std::string(buf);
  };
  if (a >= 0.01 && a < 1000.0) return trimmed(v);
  if (a >= 1000.0 && a < 1e4) {  // "2500", not "2.5e+03"
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.0f", v);
    return buf;
  }
  static const char* kPrefixes[] = {"y", "z", "a", "f", "p", "n", "\u00b5", "m", "",
                                    "k", "M", "G", "T", "P", "E", "Z",      "Y"};
  int e3 = static_cast<int>(std::floor(std::log10(a) / 3.0));
  double m = v / std::pow(10.0, 3 * e3);
  // 999.96 rounds to "1e+03" at 3 digits: the next prefix.
  if (std::fabs(std::stod(trimmed(m))) >= 1000.0) {
    ++e3;
    m /= 1000.0;
  }
  if (e3 < -8 || e3 > 8) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.3g", v);
    return buf;
  }
  const std::string prefix = kPrefixes[e3 + 8];
  return trimmed(m) + (prefix.empty() ? "" : " " + prefix);
}

AxisScale AxisTicks(double lo, double hi, bool log) {
  AxisScale s;
  if (log) {
    assert(lo > 0.0 && hi >= lo);
    // Data within 5 % of a decade (a first bin at 0.98 Hz) do not open a whole empty decade.
    constexpr double kDecadeSlack = 0.02;  // log10(1.047)
    int d0 = static_cast<int>(std::floor(std::log10(lo) + kDecadeSlack));
    int d1 = static_cast<int>(std::ceil(std::log10(hi) - kDecadeSlack));
    if (d1 <= d0) d1 = d0 + 1;
    const int decades = d1 - d0;
    const int every = decades > 12 ? 3 : decades > 6 ? 2 : 1;
    // The range starts on a labelled decade so the first tick is not lost.
    d0 -= ((d0 % every) + every) % every;
    while ((d1 - d0) % every != 0) ++d1;
    s.min = std::pow(10.0, d0);
    s.max = std::pow(10.0, d1);
    for (int d = d0; d <= d1; d += every) {
      const double v = std::pow(10.0, d);
      s.tics.emplace_back(v, EngineeringNumber(v));
    }
    return s;
  }
  assert(hi >= lo);
  if (hi - lo <= 1e-12 * std::max(std::fabs(lo), std::fabs(hi)) || hi == lo) {
    // A constant: one unit (or one tenth of its size) either side.
    const double half = lo == 0.0 ? 1.0 : 0.1 * std::fabs(lo);
    lo -= half;
    hi += half;
  }
  const double raw = (hi - lo) / 5.0;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = 10.0 * mag;
  for (double m : {1.0, 2.0, 5.0}) {
    if (m * mag >= raw * 0.999) {
      step = m * mag;
      break;
    }
  }
  // Data a thousandth of a step past a tick (2.0000001 s) do not open a whole empty step.
  const double k0 = std::floor(lo / step + 1e-3), k1 = std::ceil(hi / step - 1e-3);
  s.min = k0 * step;
  s.max = k1 * step;
  for (double k = k0; k <= k1 + 0.5; k += 1.0) {
    const double v = std::fabs(k) < 0.5 ? 0.0 : k * step;
    s.tics.emplace_back(v, EngineeringNumber(v));
  }
  return s;
}

std::string Slug(const std::string& text) {
  std::string out;
  for (char c : text) {
    char d = c;
    if (c >= 'A' && c <= 'Z') d = static_cast<char>(c - 'A' + 'a');
    const bool ok = (d >= 'a' && d <= 'z') || (d >= '0' && d <= '9') || d == '-';
    if (!ok) d = '_';
    if (d == '_' && !out.empty() && out.back() == '_') continue;
    out += d;
  }
  while (!out.empty() && out.back() == '_') out.pop_back();
  while (!out.empty() && out.front() == '_') out.erase(out.begin());
  return out.empty() ? "run" : out;
}

std::pair<std::vector<double>, std::vector<double>> DecimateMinMax(
    const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& y,
    Eigen::Index max_points) {
  assert(x.size() == y.size());
  assert(max_points >= 4);
  const Eigen::Index n = x.size();
  std::pair<std::vector<double>, std::vector<double>> out;
  auto& [ox, oy] = out;
  if (n <= max_points) {
    ox.assign(x.data(), x.data() + n);
    oy.assign(y.data(), y.data() + n);
    return out;
  }
  // Two points per bucket plus the first and last sample.
  const Eigen::Index buckets = (max_points - 2) / 2;
  ox.reserve(static_cast<std::size_t>(2 * buckets + 2));
  oy.reserve(ox.capacity());
  ox.push_back(x(0));
  oy.push_back(y(0));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (Eigen::Index b = 0; b < buckets; ++b) {
    // Buckets over samples 1 .. n-2 (the ends are kept explicitly).
    const Eigen::Index lo = 1 + b * (n - 2) / buckets;
    const Eigen::Index hi = 1 + (b + 1) * (n - 2) / buckets;  // exclusive
    Eigen::Index imin = -1, imax = -1;
    for (Eigen::Index k = lo; k < hi; ++k) {
      if (!std::isfinite(y(k))) continue;
      if (imin < 0 || y(k) < y(imin)) imin = k;
      if (imax < 0 || y(k) > y(imax)) imax = k;
    }
    if (imin < 0) {
      ox.push_back(x(lo));
      oy.push_back(nan);
      continue;
    }
    const Eigen::Index first = std::min(imin, imax), second = std::max(imin, imax);
    ox.push_back(x(first));
    oy.push_back(y(first));
    if (second != first) {
      ox.push_back(x(second));
      oy.push_back(y(second));
    }
  }
  ox.push_back(x(n - 1));
  oy.push_back(y(n - 1));
  return out;
}

std::pair<std::vector<double>, std::vector<double>> ThinLogX(const std::vector<double>& x,
                                                             const std::vector<double>& y,
                                                             int per_decade) {
  assert(x.size() == y.size());
  assert(per_decade >= 1);
  std::pair<std::vector<double>, std::vector<double>> out;
  auto& [ox, oy] = out;
  std::size_t k = 0;
  while (k < x.size()) {
    if (!(x[k] > 0.0) || !std::isfinite(x[k])) {
      ++k;
      continue;
    }
    const double bucket = std::floor(std::log10(x[k]) * per_decade);
    std::size_t end = k;
    std::size_t imin = k, imax = k;
    while (end < x.size() && x[end] > 0.0 && std::isfinite(x[end]) &&
           std::floor(std::log10(x[end]) * per_decade) == bucket) {
      if (std::isfinite(y[end])) {
        if (!std::isfinite(y[imin]) || y[end] < y[imin]) imin = end;
        if (!std::isfinite(y[imax]) || y[end] > y[imax]) imax = end;
      }
      ++end;
    }
    if (end - k <= 2) {
      for (std::size_t j = k; j < end; ++j) {
        ox.push_back(x[j]);
        oy.push_back(y[j]);
      }
    } else {
      const std::size_t a = std::min(imin, imax), b = std::max(imin, imax);
      ox.push_back(x[a]);
      oy.push_back(y[a]);
      if (b != a) {
        ox.push_back(x[b]);
        oy.push_back(y[b]);
      }
    }
    k = end;
  }
  return out;
}

}  // namespace vibiso
