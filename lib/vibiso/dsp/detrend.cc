#include "vibiso/dsp/detrend.h"

#include <iterator>

#include "vibiso/core/enum_names.h"
#include "vibiso/core/error.h"

namespace vibiso {
namespace {

// Indexed by DetrendKind.
constexpr const char* kDetrendNames[] = {"none", "mean", "linear"};
static_assert(std::size(kDetrendNames) == EnumCount<DetrendKind>::value);

}  // namespace

std::string ToString(DetrendKind kind) { return NameAt(kDetrendNames, kind, "?"); }

DetrendKind DetrendKindFromString(const std::string& name, const std::string& option) {
  if (const auto kind = ValueNamed<DetrendKind>(kDetrendNames, name)) return *kind;
  throw UsageError(option + ": unknown detrend '" + name + "'; expected none, mean or linear");
}

Trend FitTrend(const Eigen::Ref<const Eigen::MatrixXd>& x, DetrendKind kind, double fs,
               Eigen::Index first, Eigen::Index count) {
  const Eigen::Index c = x.cols();
  if (!(fs > 0.0)) throw UsageError("FitTrend: sample rate must be > 0");
  if (first < 0 || count < 0 || first + count > x.rows()) {
    throw UsageError("FitTrend: range " + std::to_string(first) + " + " + std::to_string(count) +
                     " outside the " + std::to_string(x.rows()) + " samples");
  }
  Trend t;
  t.kind = kind;
  t.offset = Eigen::VectorXd::Zero(c);
  t.slope_per_s = Eigen::VectorXd::Zero(c);
  if (kind == DetrendKind::kNone || c == 0) return t;
  const Eigen::Index need = kind == DetrendKind::kLinear ? 2 : 1;
  if (count < need) {
    throw UsageError("FitTrend: " + ToString(kind) + " detrending needs at least " +
                     std::to_string(need) + " samples, got " + std::to_string(count));
  }
  const auto block = x.middleRows(first, count);
  const Eigen::VectorXd mean = block.colwise().mean().transpose();
  if (kind == DetrendKind::kMean) {
    t.offset = mean;
    return t;
  }
  // Least squares on centred time: with tau_k = t_k - tbar the normal equations decouple,
  // b = sum tau_k (x_k - xbar) / sum tau_k^2 and the line passes through (tbar, xbar).
  const double n = static_cast<double>(count);
  const double tbar = (static_cast<double>(first) + 0.5 * (n - 1.0)) / fs;
  // sum of tau_k^2 for k = 0..n-1 at spacing 1/fs: (n^3 - n) / 12 / fs^2, exact.
  const double stt = (n * n * n - n) / 12.0 / (fs * fs);
  Eigen::VectorXd stx = Eigen::VectorXd::Zero(c);
  for (Eigen::Index k = 0; k < count; ++k) {
    const double tau = static_cast<double>(first + k) / fs - tbar;
    stx += tau * (block.row(k).transpose() - mean);
  }
  t.slope_per_s = stx / stt;
  t.offset = mean - t.slope_per_s * tbar;
  return t;
}

void RemoveTrend(const Trend& trend, double fs, Eigen::Index first_sample,
                 Eigen::Ref<Eigen::MatrixXd> x) {
  if (trend.kind == DetrendKind::kNone || trend.offset.size() == 0) return;
  if (trend.offset.size() != x.cols() || trend.slope_per_s.size() != x.cols()) {
    throw UsageError("RemoveTrend: trend has " + std::to_string(trend.offset.size()) +
                     " channels, data " + std::to_string(x.cols()));
  }
  if (!(fs > 0.0)) throw UsageError("RemoveTrend: sample rate must be > 0");
  x.rowwise() -= trend.offset.transpose();
  if (trend.kind != DetrendKind::kLinear) return;
  for (Eigen::Index k = 0; k < x.rows(); ++k) {
    x.row(k) -= (static_cast<double>(k + first_sample) / fs) * trend.slope_per_s.transpose();
  }
}

}  // namespace vibiso
