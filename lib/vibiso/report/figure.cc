#include "vibiso/report/figure.h"

#include <cassert>
#include <cmath>
#include <limits>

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

}  // namespace

void Figure::Check() const {
  if (!ValidName(name))
    throw UsageError("figure name '" + name + "': expected lowercase letters, digits, '_', '-'");
  CheckAxis(*this, x, "x");
  CheckAxis(*this, y, "y");
  if (series.empty()) throw UsageError("figure '" + name + "' has no series");
  static const char* kPositions[] = {"top right", "top left", "bottom right", "bottom left",
                                     "below"};
  bool known = false;
  for (const char* p : kPositions) known = known || legend_position == p;
  if (!known)
    throw UsageError("figure '" + name + "': legend position '" + legend_position +
                     "'; expected top right, top left, bottom right, bottom left or below");
  for (std::size_t i = 0; i < series.size(); ++i) {
    const FigureSeries& s = series[i];
    const std::string where =
        "figure '" + name + "': series " + std::to_string(i) + " '" + s.label + "'";
    if (s.x.size() != s.y.size())
      throw UsageError(where + " has " + std::to_string(s.x.size()) + " x values but " +
                       std::to_string(s.y.size()) + " y values");
    bool any = false;
    for (std::size_t k = 0; k < s.x.size() && !any; ++k) {
      any = std::isfinite(s.x[k]) && std::isfinite(s.y[k]) && (!x.log || s.x[k] > 0.0) &&
            (!y.log || s.y[k] > 0.0);
    }
    if (!any) throw UsageError(where + " has no point that can be drawn");
  }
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

}  // namespace vibiso
