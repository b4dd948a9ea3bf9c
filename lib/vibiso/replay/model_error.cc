#include "vibiso/replay/model_error.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "vibiso/core/error.h"
#include "vibiso/core/format.h"
#include "vibiso/dsp/welch.h"

namespace vibiso {
namespace {

using Eigen::Index;

// Enough averages for the coherence gate to mean something with six inputs, and segments long
// enough to resolve a plant mode: below these the record is too short to say anything.
constexpr Index kMinModelErrorAverages = 16;
constexpr Index kMinModelErrorSegment = 32;
// Blackman-Harris: sidelobes below -92 dB, so a tone 50 dB above the noise leaks nothing into
// the bins between the lines that the floor and the band are judged on (Hann's -31 dB sidelobes
// decaying 18 dB/octave would add the tone's leakage to the floor for ten bins each side). Its
// main lobe is 4 bins each side; one more bin each side absorbs a tone slightly off its nominal
// frequency.
constexpr WindowKind kModelErrorWindow = WindowKind::kBlackmanHarris;
constexpr int kToneLobeBins = 5;

// I_x(a, b) for integers a, b >= 1: the chance that a Binomial(a + b - 1, x) is at least a.
double RegularizedBetaInteger(int a, int b, double x) {
  if (x <= 0.0) return 0.0;
  if (x >= 1.0) return 1.0;
  const int n = a + b - 1;
  double sum = 0.0;
  for (int j = a; j <= n; ++j) {
    const double log_term = std::lgamma(n + 1.0) - std::lgamma(j + 1.0) - std::lgamma(n - j + 1.0) +
                            j * std::log(x) + (n - j) * std::log1p(-x);
    sum += std::exp(log_term);
  }
  return std::min(sum, 1.0);
}

}  // namespace

double NullCoherenceLevel(int inputs, Eigen::Index segments, double significance) {
  const Eigen::Index dof = segments - inputs;
  if (inputs < 1 || dof < 1) return 1.0;
  // Under no coherence the estimate is Beta(r, K - r): solve I_x(r, K - r) = 1 - significance.
  double lo = 0.0, hi = 1.0;
  for (int it = 0; it < 60; ++it) {
    const double mid = 0.5 * (lo + hi);
    if (RegularizedBetaInteger(inputs, static_cast<int>(dof), mid) < 1.0 - significance) {
      lo = mid;
    } else {
      hi = mid;
    }
  }
  return hi;
}

bool ModelErrorOptions::IsValid(std::string* why) const {
  auto bad = [&](const std::string& w) {
    if (why) *why = w;
    return false;
  };
  if (!(psd_bin_hz > 0.0)) return bad("psd_bin_hz must be > 0");
  if (!(significance > 0.0 && significance < 1.0)) return bad("significance must be in (0, 1)");
  if (!(rank_tolerance > 0.0 && rank_tolerance < 1.0)) {
    return bad("rank_tolerance must be in (0, 1)");
  }
  if (!(max_share > 0.0)) return bad("max_share must be > 0");
  return true;
}

ModelErrorSpectrum EstimateModelErrorSpectrum(const Eigen::Ref<const Eigen::MatrixXd>& y0,
                                              const Eigen::Ref<const Eigen::MatrixXd>& u, double fs,
                                              const std::vector<double>& tones_hz,
                                              const ModelErrorOptions& o) {
  std::string why;
  if (!o.IsValid(&why)) throw UsageError("model error estimate: " + why);
  const Index n = y0.rows(), q = y0.cols(), m = u.cols();
  if ((m != 0 && u.rows() != n) || q == 0) {
    throw InputError("model error estimate: expected u (N x m) beside y0 (N x q), got " +
                     std::to_string(u.rows()) + " x " + std::to_string(m) + " and " +
                     std::to_string(n) + " x " + std::to_string(q));
  }
  WelchOptions welch;
  welch.remove_mean = true;
  welch.window = kModelErrorWindow;
  auto averages = [&](Index length) -> Index {
    return length > n ? 0 : 1 + (n - length) / welch.SegmentStepFor(length);
  };
  Index L = kMinModelErrorSegment;
  while (fs / static_cast<double>(L) > o.psd_bin_hz) L *= 2;
  while (L > kMinModelErrorSegment && averages(L) < kMinModelErrorAverages) L /= 2;
  if (averages(L) < kMinModelErrorAverages) {
    throw InputError("model error estimate: " + std::to_string(n) + " samples are too few for " +
                     std::to_string(kMinModelErrorAverages) + " Welch averages of " +
                     std::to_string(kMinModelErrorSegment) + " samples");
  }
  welch.segment_length = L;
  const CrossSpectra cs = m > 0 ? WelchCrossSpectra(u, y0, fs, welch, "u", "uncontrolled record")
                                : WelchCrossSpectra(y0, fs, welch);
  const Index bins = cs.frequency_hz.size();
  ModelErrorSpectrum s;
  s.frequency_hz = cs.frequency_hz;
  s.bin_hz = fs / static_cast<double>(cs.segment_length);
  s.segments = cs.segments;
  s.error_psd = Eigen::MatrixXd::Zero(bins, q);
  s.record_psd = Eigen::MatrixXd::Zero(bins, q);
  s.in_tone_lobe.assign(static_cast<std::size_t>(bins), 0);
  for (double f : tones_hz) {
    for (Index j = 0; j < bins; ++j) {
      if (std::abs(s.frequency_hz(j) - f) <= kToneLobeBins * s.bin_hz) {
        s.in_tone_lobe[static_cast<std::size_t>(j)] = 1;
      }
    }
  }

  // Pass 1: the rank of S_uu (the gate depends on it); pass 2: the coherent power.
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXcd> eig;
  std::vector<Eigen::MatrixXcd> pinv(static_cast<std::size_t>(bins));
  for (Index j = 0; j < bins; ++j) {
    if (m == 0) continue;
    eig.compute(cs.matrix[static_cast<std::size_t>(j)].topLeftCorner(m, m));
    const Eigen::VectorXd& lambda = eig.eigenvalues();
    const double top = lambda.maxCoeff();
    Eigen::MatrixXcd& p = pinv[static_cast<std::size_t>(j)];
    p = Eigen::MatrixXcd::Zero(m, m);
    if (!(top > 0.0)) continue;
    int r = 0;
    for (Index i = 0; i < m; ++i) {
      if (lambda(i) > o.rank_tolerance * top) {
        p += eig.eigenvectors().col(i) * (1.0 / lambda(i)) * eig.eigenvectors().col(i).adjoint();
        ++r;
      }
    }
    s.rank = std::max(s.rank, r);
  }
  s.coherence_gate = NullCoherenceLevel(s.rank, s.segments, o.significance);
  for (Index j = 0; j < bins; ++j) {
    const Eigen::MatrixXcd& sm = cs.matrix[static_cast<std::size_t>(j)];
    const Eigen::MatrixXcd& p = pinv[static_cast<std::size_t>(j)];
    for (Index c = 0; c < q; ++c) {
      const double total = sm(m + c, m + c).real();
      s.record_psd(j, c) = total;
      if (m == 0) continue;
      const Eigen::VectorXcd v = sm.block(0, m + c, m, 1);
      const double coherent = (v.adjoint() * p * v)(0, 0).real();
      if (total > 0.0 && coherent > s.coherence_gate * total) {
        s.error_psd(j, c) = std::min(coherent, total);
      }
    }
  }
  return s;
}

Eigen::VectorXd BandPower(const ModelErrorSpectrum& s, const Eigen::MatrixXd& psd, double lo_hz,
                          double hi_hz, bool between_lines) {
  Eigen::VectorXd sum = Eigen::VectorXd::Zero(psd.cols());
  Index used = 0, all = 0;
  for (Index j = 0; j < psd.rows(); ++j) {
    const double f = s.frequency_hz(j);
    if (f < lo_hz || f > hi_hz) continue;
    ++all;
    if (between_lines && s.in_tone_lobe[static_cast<std::size_t>(j)]) continue;
    ++used;
    sum += psd.row(j).transpose();
  }
  if (used == 0) return sum;
  return sum * s.bin_hz * static_cast<double>(all) / static_cast<double>(used);
}

double TrustedBandLow(const ModelErrorSpectrum& s, double lo_min_hz, double hi_hz,
                      double max_share) {
  // Suffix sums over the bins between the lines, from the top of the band down.
  const Index bins = s.frequency_hz.size();
  double error = 0.0, record = 0.0;
  std::vector<double> suffix_error(static_cast<std::size_t>(bins) + 1, 0.0);
  std::vector<double> suffix_record(static_cast<std::size_t>(bins) + 1, 0.0);
  for (Index j = bins - 1; j >= 0; --j) {
    const double f = s.frequency_hz(j);
    if (f <= hi_hz && !s.in_tone_lobe[static_cast<std::size_t>(j)]) {
      error += s.error_psd.row(j).sum();
      record += s.record_psd.row(j).sum();
    }
    suffix_error[static_cast<std::size_t>(j)] = error;
    suffix_record[static_cast<std::size_t>(j)] = record;
  }
  bool first = true;
  for (Index j = 0; j < bins; ++j) {
    const double f = s.frequency_hz(j);
    if (f < lo_min_hz) continue;
    if (f >= hi_hz) break;
    const double e = suffix_error[static_cast<std::size_t>(j)];
    const double rest = suffix_record[static_cast<std::size_t>(j)] - e;
    // Already the first candidate passes: nothing dominates above lo_min_hz.
    if (e <= max_share * rest) return first ? lo_min_hz : f;
    first = false;
  }
  return hi_hz;
}

}  // namespace vibiso
