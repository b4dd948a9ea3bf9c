#include "vibiso/replay/clip_repair.h"

#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <set>

#include "vibiso/dsp/channel_stats.h"

namespace vibiso {
namespace {

using Eigen::Index;

// The fit window: this many periods of the lowest tone each side (the tones' phases pinned by
// the unclipped samples, while the rest of the record -- the model error and slow disturbances
// -- stays close to the quadratic over so short a span), at least this many run lengths, and
// without tones this many samples each side.
constexpr double kFillPeriods = 1.0;
constexpr Index kFillRunMultiple = 4;
constexpr Index kFillSamplesNoTone = 8;
// Unclipped samples per fitted parameter below which a run is left as it is.
constexpr Index kFillSamplesPerParameter = 4;
constexpr int kFillMaxWidening = 8;

}  // namespace

std::vector<ClippedRun> FindClippedRuns(const Eigen::Ref<const Eigen::MatrixXd>& x) {
  std::vector<ClippedRun> runs;
  const Index n = x.rows();
  for (Index c = 0; c < x.cols(); ++c) {
    if (n < kClipRun) continue;
    const double hi = x.col(c).maxCoeff(), lo = x.col(c).minCoeff();
    if (!(hi > lo)) continue;  // constant: not clipping
    std::set<double> levels;
    for (Index k = 0; k < n && static_cast<Index>(levels.size()) <= kLevelSignal; ++k) {
      levels.insert(x(k, c));
    }
    if (static_cast<Index>(levels.size()) <= kLevelSignal) continue;  // a level signal
    // An extreme is a rail when it holds a run of kClipRun samples; then every sample at it is
    // clipped, single ones included (a peak that touched the range for one or two samples).
    bool rail_hi = false, rail_lo = false;
    for (Index k = 0; k < n;) {
      const double v = x(k, c);
      Index e = k + 1;
      while (e < n && x(e, c) == v) ++e;
      if (e - k >= kClipRun && v == hi) rail_hi = true;
      if (e - k >= kClipRun && v == lo) rail_lo = true;
      k = e;
    }
    for (Index k = 0; k < n;) {
      const double v = x(k, c);
      Index e = k + 1;
      while (e < n && x(e, c) == v) ++e;
      if ((v == hi && rail_hi) || (v == lo && rail_lo)) runs.push_back({c, k, e, v == hi, false});
      k = e;
    }
  }
  return runs;
}

void FillClippedRuns(std::vector<ClippedRun>* runs, const std::vector<double>& tones_hz, double fs,
                     Eigen::Ref<Eigen::MatrixXd> y0) {
  const Index n = y0.rows();
  double lowest = 0.0;
  for (double f : tones_hz) lowest = lowest > 0.0 ? std::min(lowest, f) : f;
  // Samples of each channel inside any run: excluded from every fit.
  std::vector<std::vector<char>> clipped(static_cast<std::size_t>(y0.cols()),
                                         std::vector<char>(static_cast<std::size_t>(n), 0));
  for (const ClippedRun& r : *runs) {
    for (Index k = r.begin; k < r.end; ++k) {
      clipped[static_cast<std::size_t>(r.channel)][static_cast<std::size_t>(k)] = 1;
    }
  }
  const Index params = 2 * static_cast<Index>(tones_hz.size()) + 3;
  for (ClippedRun& r : *runs) {
    const Index len = r.end - r.begin;
    Index w = lowest > 0.0 ? static_cast<Index>(std::ceil(kFillPeriods * fs / lowest))
                           : kFillSamplesNoTone;
    w = std::max(w, kFillRunMultiple * len);
    const auto& mask = clipped[static_cast<std::size_t>(r.channel)];
    std::vector<Index> rows;
    // Near the record's ends the window is short on one side: widen it (up to kFillMaxWidening
    // times) until it holds enough unclipped samples.
    for (int widen = 1; widen <= kFillMaxWidening; widen *= 2) {
      const Index b = std::max<Index>(0, r.begin - widen * w);
      const Index e = std::min(n, r.end + widen * w);
      rows.clear();
      for (Index k = b; k < e; ++k) {
        if (!mask[static_cast<std::size_t>(k)]) rows.push_back(k);
      }
      if (static_cast<Index>(rows.size()) >= kFillSamplesPerParameter * params) break;
    }
    if (static_cast<Index>(rows.size()) < kFillSamplesPerParameter * params) continue;
    auto regressors = [&](Index k, auto&& phi) {
      const double t = static_cast<double>(k - r.begin);
      for (std::size_t i = 0; i < tones_hz.size(); ++i) {
        const double ph = 2.0 * M_PI * tones_hz[i] * static_cast<double>(k) / fs;
        phi(static_cast<Index>(2 * i)) = std::cos(ph);
        phi(static_cast<Index>(2 * i + 1)) = std::sin(ph);
      }
      phi(params - 3) = 1.0;
      phi(params - 2) = t;
      phi(params - 1) = t * t;
    };
    Eigen::MatrixXd a(static_cast<Index>(rows.size()), params);
    Eigen::VectorXd rhs(static_cast<Index>(rows.size()));
    for (std::size_t i = 0; i < rows.size(); ++i) {
      regressors(rows[i], a.row(static_cast<Index>(i)));
      rhs(static_cast<Index>(i)) = y0(rows[i], r.channel);
    }
    const Eigen::VectorXd theta = a.colPivHouseholderQr().solve(rhs);
    Eigen::RowVectorXd phi(params);
    for (Index k = r.begin; k < r.end; ++k) {
      regressors(k, phi);
      y0(k, r.channel) = phi.dot(theta);
    }
    r.filled = true;
  }
}

}  // namespace vibiso
