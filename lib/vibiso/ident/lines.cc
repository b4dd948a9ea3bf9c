#include "vibiso/ident/lines.h"

#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <numeric>

#include "vibiso/core/error.h"
#include "vibiso/core/format.h"
#include "vibiso/dsp/window.h"

namespace vibiso {
namespace {

constexpr double kLinesPi = 3.141592653589793238462643383280;
constexpr double kLinesNaN = std::numeric_limits<double>::quiet_NaN();
// Smallest automatic floor half-width, bins: below this a median of 2 W + 1 bins is itself noisy.
constexpr Eigen::Index kMinFloorHalfwidth = 8;

// |W(delta)|^2 of window w at delta bins from its centre (DTFT at delta / L cycles per sample).
double WindowPower(const Eigen::VectorXd& w, double delta) {
  const double l = static_cast<double>(w.size());
  std::complex<double> sum = 0.0;
  for (Eigen::Index n = 0; n < w.size(); ++n) {
    sum += w(n) * std::polar(1.0, -2.0 * kLinesPi * delta * static_cast<double>(n) / l);
  }
  return std::norm(sum);
}

// Position (fractional bin) where s crosses below `level` walking from bin p towards step
// (+-1) and stays below for `hold` bins: a dip of a few bins in the Welch scatter on a
// resonance's flat top is not its edge (neighbouring bins are correlated over the main lobe).
// A line's kernel falls monotonically to its first null, so its edge is unchanged. A walk that
// climbs above s(p) has entered a stronger feature (a carrier beside its sideband): the edge is
// then the lowest bin passed, the valley between them.
double HalfPowerEdge(const Eigen::VectorXd& s, Eigen::Index p, double level, int step,
                     Eigen::Index hold) {
  Eigen::Index j = p, valley = p;
  while (true) {
    const Eigen::Index next = j + step;
    if (next < 0 || next >= s.size()) return static_cast<double>(j);
    if (s(next) > s(p)) return static_cast<double>(valley);
    if (s(next) < level) {
      bool stays = true;
      for (Eigen::Index h = 1; h < hold && stays; ++h) {
        const Eigen::Index k = next + step * h;
        if (k >= 0 && k < s.size() && s(k) >= level) stays = false;
      }
      if (stays) {
        const double t = (s(j) - level) / (s(j) - s(next));  // s(j) >= level > s(next)
        return static_cast<double>(j) + step * t;
      }
    }
    j = next;
    if (s(j) < s(valley)) valley = j;
  }
}

// Least-squares Lorentzian S(j) - floor(j) = H / (1 + ((j - c) / b)^2) over bins [lo, hi]: the
// shape of a lightly damped mode's PSD near its peak. 1 / S is the quadratic
// alpha + beta j + gamma j^2, fitted with relative residuals (S times it minus 1, since the
// Welch scatter is proportional to S), which is linear in alpha, beta, gamma. False when the
// fit is not a peak (gamma <= 0 or H <= 0).
bool FitLorentzian(const Eigen::VectorXd& s, const Eigen::VectorXd& floor, Eigen::Index lo,
                   Eigen::Index hi, double* centre, double* half_width) {
  const Eigen::Index m = hi - lo + 1;
  if (m < 5) return false;
  Eigen::MatrixXd a(m, 3);
  const double mid = 0.5 * static_cast<double>(lo + hi);
  for (Eigen::Index i = 0; i < m; ++i) {
    const double v = std::max(s(lo + i) - floor(lo + i), 0.0);
    const double d = static_cast<double>(lo + i) - mid;  // centred: a well-conditioned basis
    a(i, 0) = v;
    a(i, 1) = v * d;
    a(i, 2) = v * d * d;
  }
  const Eigen::Vector3d coef = a.colPivHouseholderQr().solve(Eigen::VectorXd::Ones(m));
  const double alpha = coef(0), beta = coef(1), gamma = coef(2);
  if (!(gamma > 0.0)) return false;
  const double c = -beta / (2.0 * gamma);
  const double inv_h = alpha - beta * beta / (4.0 * gamma);
  if (!(inv_h > 0.0) || std::abs(c) > 0.5 * static_cast<double>(m)) return false;
  *centre = mid + c;
  *half_width = std::sqrt(inv_h / gamma);  // 1 + (d/b)^2 = 2 at d = b
  return true;
}

struct PeakBand {
  double left = 0.0, right = 0.0;  // fractional bins of the half-power edges
};

}  // namespace

std::string ToString(PeakKind kind) { return kind == PeakKind::kLine ? "line" : "resonance"; }

bool LineSearchOptions::IsValid(std::string* why) const {
  const auto fail = [why](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (!(threshold_db > 0.0) || !std::isfinite(threshold_db))
    return fail("--threshold-db must be > 0 dB, got " + ShortNumber(threshold_db));
  if (floor_halfwidth_bins < 0)
    return fail("floor half-width must be >= 1 bin (0 = automatic), got " +
                std::to_string(floor_halfwidth_bins));
  if (!(line_width_ratio > 1.0) || !std::isfinite(line_width_ratio))
    return fail("line width ratio must be > 1, got " + ShortNumber(line_width_ratio));
  if (max_peaks < 1) return fail("--max-lines must be >= 1, got " + std::to_string(max_peaks));
  if (!(family_sigma > 0.0) || !std::isfinite(family_sigma))
    return fail("family tolerance must be > 0 standard errors, got " + ShortNumber(family_sigma));
  if (!(family_resolution_fraction >= 0.0) || !std::isfinite(family_resolution_fraction))
    return fail("family resolution fraction must be >= 0, got " +
                ShortNumber(family_resolution_fraction));
  if (tone_max_iterations < 1)
    return fail("tone fit iterations must be >= 1, got " + std::to_string(tone_max_iterations));
  if (!(welch.overlap >= 0.0 && welch.overlap < 1.0))
    return fail("Welch overlap must be in [0, 1), got " + ShortNumber(welch.overlap));
  if (welch.segment_length < 0 || welch.segment_length == 1)
    return fail("--segment-length must be >= 2 samples (or 0 = automatic), got " +
                std::to_string(welch.segment_length));
  return true;
}

Eigen::VectorXd RunningMedian(const Eigen::Ref<const Eigen::VectorXd>& v, Eigen::Index halfwidth) {
  if (halfwidth < 0) {
    throw UsageError("RunningMedian: half-width must be >= 0, got " + std::to_string(halfwidth));
  }
  const Eigen::Index n = v.size();
  Eigen::VectorXd out(n);
  std::vector<double> window;
  for (Eigen::Index j = 0; j < n; ++j) {
    const Eigen::Index a = std::max<Eigen::Index>(0, j - halfwidth);
    const Eigen::Index b = std::min<Eigen::Index>(n - 1, j + halfwidth);
    window.assign(v.data() + a, v.data() + b + 1);
    const size_t mid = window.size() / 2;
    std::nth_element(window.begin(), window.begin() + static_cast<std::ptrdiff_t>(mid),
                     window.end());
    double m = window[mid];
    if (window.size() % 2 == 0) {
      m = 0.5 * (m + *std::max_element(window.begin(),
                                       window.begin() + static_cast<std::ptrdiff_t>(mid)));
    }
    out(j) = m;
  }
  return out;
}

double WindowHalfPowerWidthBins(WindowKind kind, Eigen::Index length) {
  const Eigen::VectorXd w = MakeWindow(kind, length);
  const double peak = WindowPower(w, 0.0);
  // |W|^2 falls monotonically from the centre to the first null (<= 4 bins for these windows);
  // bisection for the half-power point on [0, 4].
  double lo = 0.0, hi = 4.0;
  for (int i = 0; i < 60; ++i) {
    const double mid = 0.5 * (lo + hi);
    (WindowPower(w, mid) > 0.5 * peak ? lo : hi) = mid;
  }
  return 2.0 * 0.5 * (lo + hi);
}

std::vector<LineFamily> GroupHarmonicFamilies(std::vector<SpectralPeak>* peaks, double sigma,
                                              double min_tolerance_hz) {
  std::vector<SpectralPeak>& p = *peaks;
  for (SpectralPeak& q : p) {
    q.family = -1;
    q.harmonic = 0;
  }
  std::vector<int> free;
  for (size_t i = 0; i < p.size(); ++i) {
    if (p[i].kind == PeakKind::kLine && p[i].frequency_hz > 0.0)
      free.push_back(static_cast<int>(i));
  }
  const auto tolerance = [&](const SpectralPeak& line, const SpectralPeak& f0, int k) {
    const double se = std::hypot(line.frequency_se_hz, k * f0.frequency_se_hz);
    return std::max(sigma * (std::isfinite(se) ? se : 0.0), min_tolerance_hz);
  };
  // Members of candidate fundamental c among the free lines: the closest line (in tolerances)
  // for each harmonic number k >= 2.
  const auto members_of = [&](int c) {
    std::vector<std::pair<int, int>> best;  // (k, line)
    std::vector<double> score;
    for (int i : free) {
      if (i == c || p[i].frequency_hz <= p[c].frequency_hz) continue;
      const int k = static_cast<int>(std::lround(p[i].frequency_hz / p[c].frequency_hz));
      if (k < 2) continue;
      const double miss =
          std::abs(p[i].frequency_hz - k * p[c].frequency_hz) / tolerance(p[i], p[c], k);
      if (miss > 1.0) continue;
      auto it = std::find_if(best.begin(), best.end(), [k](const auto& e) { return e.first == k; });
      if (it == best.end()) {
        best.emplace_back(k, i);
        score.push_back(miss);
      } else if (miss < score[static_cast<size_t>(it - best.begin())]) {
        *it = {k, i};
        score[static_cast<size_t>(it - best.begin())] = miss;
      }
    }
    return best;
  };
  std::vector<LineFamily> families;
  while (free.size() >= 2) {
    int best_c = -1;
    size_t best_count = 0;
    double best_snr = -std::numeric_limits<double>::infinity();
    for (int c : free) {
      const auto m = members_of(c);
      double snr = p[c].snr_db;
      for (const auto& e : m) snr += p[e.second].snr_db;
      if (m.size() > best_count || (m.size() == best_count && m.size() > 0 && snr > best_snr)) {
        best_c = c;
        best_count = m.size();
        best_snr = snr;
      }
    }
    if (best_c < 0 || best_count == 0) break;
    auto m = members_of(best_c);
    m.emplace_back(1, best_c);
    std::sort(m.begin(), m.end());
    LineFamily fam;
    // Weighted least squares for f0 over f_k = k f0 + e_k, var e_k = se_k^2 (equal weights when
    // a standard error is missing or zero).
    double num = 0.0, den = 0.0;
    bool weighted = true;
    for (const auto& [k, i] : m) {
      const double se = p[i].frequency_se_hz;
      if (!(se > 0.0) || !std::isfinite(se)) weighted = false;
    }
    for (const auto& [k, i] : m) {
      const double w = weighted ? 1.0 / (p[i].frequency_se_hz * p[i].frequency_se_hz) : 1.0;
      num += w * k * p[i].frequency_hz;
      den += w * k * k;
    }
    fam.fundamental_hz = num / den;
    // Not 1 / sqrt(den): the members' errors need not be independent (a common timing jitter
    // moves every harmonic's phase together, k times as much), so averaging them is not taken
    // to reduce the error below the best single member's se_k / k.
    double best_se = std::numeric_limits<double>::infinity();
    for (const auto& [k, i] : m) best_se = std::min(best_se, p[i].frequency_se_hz / k);
    fam.fundamental_se_hz = weighted ? best_se : kLinesNaN;
    const int id = static_cast<int>(families.size());
    for (const auto& [k, i] : m) {
      fam.members.push_back(i);
      fam.harmonics.push_back(k);
      p[i].family = id;
      p[i].harmonic = k;
      free.erase(std::remove(free.begin(), free.end(), i), free.end());
    }
    families.push_back(std::move(fam));
  }
  // Ascending fundamental, family indices renumbered to match.
  std::vector<int> order(families.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(),
            [&](int a, int b) { return families[a].fundamental_hz < families[b].fundamental_hz; });
  std::vector<LineFamily> sorted;
  std::vector<int> new_id(families.size());
  for (size_t r = 0; r < order.size(); ++r) {
    new_id[order[r]] = static_cast<int>(r);
    sorted.push_back(families[order[r]]);
  }
  for (SpectralPeak& q : p) {
    if (q.family >= 0) q.family = new_id[q.family];
  }
  return sorted;
}

LineSearchResult FindLines(const Eigen::Ref<const Eigen::VectorXd>& x, double fs,
                           const LineSearchOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw UsageError("lines: " + why);
  LineSearchResult r;
  r.fs = fs;
  r.samples = x.size();
  const CrossSpectra spectra = WelchCrossSpectra(x, fs, options.welch);
  const Eigen::Index bins = spectra.frequency_hz.size();
  r.segment_length = spectra.segment_length;
  r.segments = spectra.segments;
  r.resolution_hz = fs / static_cast<double>(r.segment_length);
  const double win_bins = WindowHalfPowerWidthBins(options.welch.window, r.segment_length);
  r.window_width_hz = win_bins * r.resolution_hz;
  r.frequency_hz = spectra.frequency_hz;
  r.psd.resize(bins);
  for (Eigen::Index j = 0; j < bins; ++j) r.psd(j) = spectra.matrix[j](0, 0).real();
  r.floor_halfwidth_bins = options.floor_halfwidth_bins > 0
                               ? options.floor_halfwidth_bins
                               : std::max(kMinFloorHalfwidth, bins / 12);
  r.floor = RunningMedian(r.psd, r.floor_halfwidth_bins);

  // Candidates: local maxima above the threshold, away from DC and Nyquist by the main lobe
  // (none where the floor is exactly zero: no noise to stand above).
  const Eigen::Index edge =
      std::max<Eigen::Index>(2, static_cast<Eigen::Index>(std::ceil(2.0 * win_bins)));
  const double gain = std::pow(10.0, options.threshold_db / 10.0);
  std::vector<Eigen::Index> candidates;
  for (Eigen::Index j = edge; j + edge < bins; ++j) {
    const double s = r.psd(j);
    if (s > r.psd(j - 1) && s >= r.psd(j + 1) && s > gain * r.floor(j) && r.floor(j) > 0.0) {
      candidates.push_back(j);
    }
  }
  std::sort(candidates.begin(), candidates.end(),
            [&](Eigen::Index a, Eigen::Index b) { return r.psd(a) > r.psd(b); });
  std::vector<std::pair<Eigen::Index, PeakBand>> accepted;
  // Each accepted peak's zone: its connected run of bins above the threshold and, for a
  // resonance, its skirts: noise ripple there makes local maxima that are not features of
  // their own.
  std::vector<std::pair<Eigen::Index, Eigen::Index>> runs;
  const double guard = 2.0 * win_bins;  // the main lobe's half-width, about
  const Eigen::Index reach = static_cast<Eigen::Index>(std::ceil(guard)) + 1;
  const Eigen::Index hold = static_cast<Eigen::Index>(std::ceil(guard));
  for (Eigen::Index j : candidates) {
    const double fj = static_cast<double>(j);
    bool drop = false;
    for (size_t i = 0; i < accepted.size() && !drop; ++i) {
      const PeakBand& a = accepted[i].second;
      if (fj >= a.left - guard && fj <= a.right + guard) drop = true;
      if (j >= runs[i].first && j <= runs[i].second) {
        // Inside the zone it is its own feature only if it stands the threshold above the
        // spectrum just outside its own main lobe on one side at least (a line on a
        // resonance's skirt, a sideband beside its carrier); a Lorentzian skirt changes by a
        // few dB over that distance.
        const double side = std::min(r.psd(std::max<Eigen::Index>(0, j - reach)),
                                     r.psd(std::min<Eigen::Index>(bins - 1, j + reach)));
        if (!(r.psd(j) > gain * side)) drop = true;
      }
    }
    if (drop) continue;
    const double level = r.floor(j) + 0.5 * (r.psd(j) - r.floor(j));
    PeakBand band{HalfPowerEdge(r.psd, j, level, -1, hold),
                  HalfPowerEdge(r.psd, j, level, +1, hold)};
    accepted.emplace_back(j, band);
    Eigen::Index lo = j, hi = j;
    while (lo > 0 && r.psd(lo - 1) > gain * r.floor(lo - 1)) --lo;
    while (hi + 1 < bins && r.psd(hi + 1) > gain * r.floor(hi + 1)) ++hi;
    const double width = band.right - band.left;
    if (width > options.line_width_ratio * win_bins) {
      // A resonance's skirts fall as a Lorentzian, H / (1 + (d / b)^2) above the floor (b the
      // half-width at half power), and its noise ripple can leave the run above the threshold
      // and come back: the zone reaches where the Lorentzian is 6 dB below the threshold.
      const double height = r.psd(j) / r.floor(j);
      const double reach_skirt = 0.5 * width * std::sqrt(std::max(0.0, 4.0 * height / gain - 1.0));
      const double centre = 0.5 * (band.left + band.right);
      lo = std::min(lo, static_cast<Eigen::Index>(std::floor(centre - reach_skirt)));
      hi = std::max(hi, static_cast<Eigen::Index>(std::ceil(centre + reach_skirt)));
    }
    runs.emplace_back(lo, hi);
  }
  // Keep the max_peaks highest above the floor.
  std::stable_sort(accepted.begin(), accepted.end(), [&](const auto& a, const auto& b) {
    return r.psd(a.first) / r.floor(a.first) > r.psd(b.first) / r.floor(b.first);
  });
  if (accepted.size() > static_cast<size_t>(options.max_peaks)) {
    accepted.resize(static_cast<size_t>(options.max_peaks));
  }
  std::sort(accepted.begin(), accepted.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });

  const double df = r.resolution_hz;
  std::vector<int> line_index;
  std::vector<double> starts;
  for (const auto& [j, band] : accepted) {
    SpectralPeak q;
    q.psd_peak = r.psd(j);
    q.psd_floor = r.floor(j);
    q.snr_db = 10.0 * std::log10(q.psd_peak / q.psd_floor);
    {
      // Median of the PSD within 4 main-lobe half-widths of the peak, its main lobe left out:
      // the noise next to it (the floor's median window is too wide to follow a steep
      // spectrum such as an envelope's).
      std::vector<double> near;
      const Eigen::Index span = static_cast<Eigen::Index>(std::ceil(4.0 * guard));
      for (Eigen::Index i = std::max<Eigen::Index>(0, j - span);
           i <= std::min<Eigen::Index>(bins - 1, j + span); ++i) {
        if (std::abs(static_cast<double>(i - j)) > guard) near.push_back(r.psd(i));
      }
      std::nth_element(near.begin(), near.begin() + static_cast<std::ptrdiff_t>(near.size() / 2),
                       near.end());
      q.psd_local = near.empty() ? q.psd_floor : near[near.size() / 2];
    }
    q.width_hz = (band.right - band.left) * df;
    q.width_ratio = q.width_hz / r.window_width_hz;
    // Parabolic interpolation of log S: the vertex of the parabola through three bins.
    const double a = std::log(r.psd(j - 1)), b = std::log(r.psd(j)), c = std::log(r.psd(j + 1));
    const double denom = a - 2.0 * b + c;
    const double offset = denom < 0.0 ? std::clamp(0.5 * (a - c) / denom, -0.5, 0.5) : 0.0;
    q.frequency_hz = (static_cast<double>(j) + offset) * df;
    // Power above the floor over the half-power band widened by the main lobe (a line's power
    // spreads over its whole main lobe).
    const Eigen::Index lo =
        std::max<Eigen::Index>(0, static_cast<Eigen::Index>(std::floor(band.left - guard)));
    const Eigen::Index hi =
        std::min<Eigen::Index>(bins - 1, static_cast<Eigen::Index>(std::ceil(band.right + guard)));
    double power = 0.0;
    for (Eigen::Index i = lo; i <= hi; ++i) power += std::max(0.0, r.psd(i) - r.floor(i)) * df;
    q.band_rms = std::sqrt(power);
    q.phase_rad = kLinesNaN;
    q.phase_se_rad = kLinesNaN;
    if (q.width_ratio > options.line_width_ratio) {
      q.kind = PeakKind::kResonance;
      // The top of a resonance is flat within its half-power band, where the Welch scatter
      // decides which bin is highest and how high it is (which biases the half-power level,
      // and so the width, of the raw PSD). The Lorentzian fit over 1.5 half-widths either side
      // of the band's centre uses all those bins: its centre and width are the estimates.
      double centre = 0.5 * (band.left + band.right), half = 0.5 * (band.right - band.left);
      double fit_centre = 0.0, fit_half = 0.0;
      const Eigen::Index fit_lo =
          std::max<Eigen::Index>(1, static_cast<Eigen::Index>(std::floor(centre - 1.5 * half)));
      const Eigen::Index fit_hi = std::min<Eigen::Index>(
          bins - 2, static_cast<Eigen::Index>(std::ceil(centre + 1.5 * half)));
      if (FitLorentzian(r.psd, r.floor, fit_lo, fit_hi, &fit_centre, &fit_half) &&
          fit_centre >= band.left && fit_centre <= band.right) {
        centre = fit_centre;
        half = fit_half;
      }
      q.frequency_hz = centre * df;
      const double full = 2.0 * half * df;
      const double intrinsic =
          std::sqrt(std::max(0.0, full * full - r.window_width_hz * r.window_width_hz));
      q.damping = intrinsic / (2.0 * q.frequency_hz);
      q.frequency_se_hz = kLinesNaN;
      q.amplitude = kLinesNaN;
      q.amplitude_se = kLinesNaN;
    } else {
      q.kind = PeakKind::kLine;
      q.damping = kLinesNaN;
      q.frequency_se_hz = 0.25 * df;
      q.amplitude = std::sqrt(2.0) * q.band_rms;
      q.amplitude_se = kLinesNaN;
      line_index.push_back(static_cast<int>(r.peaks.size()));
      starts.push_back(q.frequency_hz);
    }
    r.peaks.push_back(q);
  }

  if (options.refine && !starts.empty()) {
    ToneFitOptions t;
    t.max_iterations = options.tone_max_iterations;
    // Starts are good to about a Welch bin, which is N / L bins of the whole record.
    const double record_bins =
        static_cast<double>(x.size()) / static_cast<double>(r.segment_length);
    t.start_scan_bins = std::max(1.0, record_bins);
    t.max_shift_bins = t.start_scan_bins + 2.0;
    bool fitted = true;
    ToneFitResult fit;
    try {
      fit = FitTones(x, fs, starts, t);
    } catch (const Error&) {
      fitted = false;  // e.g. a record too short for the parameter count: keep the PSD values
    }
    for (size_t i = 0; fitted && i < line_index.size(); ++i) {
      const ToneEstimate& e = fit.tones[i];
      if (!e.converged || !std::isfinite(e.frequency_se_hz)) continue;
      SpectralPeak& q = r.peaks[static_cast<size_t>(line_index[i])];
      // The fit's errors take the residual as white, of variance sigma^2. What limits a tone
      // is the noise near it (Kay 1993, sec. 3.7, with sigma^2 the local PSD times fs / 2),
      // which for coloured residuals (resonances, the continuous part of an envelope spectrum)
      // can be far above the average: the errors are scaled by sqrt(local fs / 2 / sigma^2)
      // when that exceeds 1 (never made smaller than the white-noise value).
      const double sigma2 = fit.residual_rms(0) * fit.residual_rms(0);
      const double local = q.psd_local * 0.5 * fs;
      const double scale = sigma2 > 0.0 ? std::sqrt(std::max(1.0, local / sigma2)) : 1.0;
      q.refined = true;
      q.frequency_hz = e.frequency_hz;
      q.frequency_se_hz = scale * e.frequency_se_hz;
      q.amplitude = e.amplitude(0);
      q.amplitude_se = scale * e.amplitude_se(0);
      q.phase_rad = e.phase_rad(0);
      q.phase_se_rad = scale * e.phase_se_rad(0);
      q.se_scale = scale;
    }
  }
  r.families = GroupHarmonicFamilies(
      &r.peaks, options.family_sigma,
      options.family_resolution_fraction * fs / static_cast<double>(x.size()));
  return r;
}

}  // namespace vibiso
