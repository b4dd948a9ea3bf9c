#include "vibiso/control/adaptive/frequency_tracker.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <iterator>
#include <numeric>

#include "vibiso/core/enum_names.h"
#include "vibiso/core/error.h"
#include "vibiso/ident/arx.h"
#include "vibiso/ident/canonical.h"
#include "vibiso/ident/modes.h"

namespace vibiso {

namespace {

constexpr double kPi = 3.14159265358979323846;

// In-place iterative radix-2 FFT (forward, no scaling); x.size() is a power of two.
void Fft(std::vector<std::complex<double>>* data) {
  std::vector<std::complex<double>>& x = *data;
  const std::size_t n = x.size();
  for (std::size_t i = 1, j = 0; i < n; ++i) {
    std::size_t bit = n >> 1;
    for (; j & bit; bit >>= 1) j ^= bit;
    j ^= bit;
    if (i < j) std::swap(x[i], x[j]);
  }
  for (std::size_t len = 2; len <= n; len <<= 1) {
    const double angle = -2.0 * kPi / static_cast<double>(len);
    for (std::size_t start = 0; start < n; start += len) {
      for (std::size_t k = 0; k < len / 2; ++k) {
        // Twiddles computed directly rather than by repeated multiplication, so rounding does
        // not accumulate along long transforms.
        const std::complex<double> w = std::polar(1.0, angle * static_cast<double>(k));
        const std::complex<double> a = x[start + k];
        const std::complex<double> b = x[start + k + len / 2] * w;
        x[start + k] = a + b;
        x[start + k + len / 2] = a - b;
      }
    }
  }
}

// The automatic ARX modal order's pole budget (frequency_tracker.h): a least-squares AR fit of
// tones in white noise pulls their poles inwards and off frequency, less as the order grows.
// Two tones (amplitudes 1 and 0.3, sigma 0.1, 3 channels, 1 s at 2 kHz): the weaker one is
// 1.1 Hz off with 12 poles, 0.6 Hz with 48, 0.026 Hz with 96, 0.005 Hz with 120 and 0.002 Hz
// with 144; 120 costs ~1e8 flops per update on the UQP's 6 channels, once a second.
constexpr Eigen::Index kArxModalPoles = 120;

// Indexed by FrequencyEstimator.
constexpr const char* kFrequencyEstimatorNames[] = {"periodogram", "arx-modal"};
static_assert(std::size(kFrequencyEstimatorNames) == EnumCount<FrequencyEstimator>::value);

// The L candidates (ascending in the caller) of largest score at least `separation` apart.
struct TrackerCandidate {
  double hz, score;
};
std::vector<double> StrongestCandidates(std::vector<TrackerCandidate> c, int tones,
                                        double separation) {
  std::sort(c.begin(), c.end(),
            [](const TrackerCandidate& a, const TrackerCandidate& b) { return a.score > b.score; });
  std::vector<double> chosen;
  for (const TrackerCandidate& p : c) {
    if (static_cast<int>(chosen.size()) >= tones) break;
    bool far = true;
    for (double f : chosen) far = far && std::abs(f - p.hz) >= separation;
    if (far) chosen.push_back(p.hz);
  }
  std::sort(chosen.begin(), chosen.end());
  return chosen;
}

}  // namespace

std::string ToString(FrequencyEstimator estimator) {
  return CheckedNameAt(kFrequencyEstimatorNames, estimator);
}

FrequencyEstimator FrequencyEstimatorFromString(const std::string& name, const std::string& what) {
  if (const auto e = ValueNamed<FrequencyEstimator>(kFrequencyEstimatorNames, name)) return *e;
  throw UsageError(what + ": unknown frequency estimator '" + name +
                   "', expected periodogram or arx-modal");
}

int AutomaticArxModalOrder(Eigen::Index channels, int tones) {
  const Eigen::Index poles =
      std::max<Eigen::Index>(kArxModalPoles, 4 * static_cast<Eigen::Index>(tones) + 4);
  return static_cast<int>(std::max<Eigen::Index>(2, (poles + channels - 1) / channels));
}

std::vector<double> ArxModalFrequencies(const Eigen::Ref<const Eigen::MatrixXd>& s, double fs,
                                        int tones, const FrequencyTrackerOptions& options) {
  const Eigen::Index n = s.rows(), q = s.cols();
  ArxOptions arx;
  arx.order = options.arx_order > 0 ? options.arx_order : AutomaticArxModalOrder(q, tones);
  // A short window (the first updates) takes a lower automatic order: at least 4 equations per
  // unknown of each output's regression (p q of them).
  if (options.arx_order == 0) {
    arx.order = static_cast<int>(std::max<Eigen::Index>(
        2, std::min<Eigen::Index>(arx.order, n / (5 * std::max<Eigen::Index>(q, 1)))));
  }
  // Remove each channel's mean: a bias is a pole at z = 1, not a tone, and would take one of
  // the model's poles.
  const Eigen::MatrixXd centred = s.rowwise() - s.colwise().mean();
  ModalDecomposition modes;
  try {
    const ArxFit fit = FitArx(centred, Eigen::MatrixXd(n, 0), 1.0 / fs, arx);
    modes = DecomposeModes(ArxCanonical(fit.model), ModesOptions{});
  } catch (const Error&) {
    return {};  // too few samples for the order, or a dead (all-zero) window
  }
  const double lo = options.min_hz;
  const double hi = options.max_hz > 0.0 ? options.max_hz : fs / 2.0;
  const double separation = options.min_separation_hz > 0.0 ? options.min_separation_hz
                                                            : 4.0 * fs / static_cast<double>(n);
  std::vector<TrackerCandidate> c;
  for (const Mode& m : modes.modes) {
    // One of each conjugate pair (Im z > 0); real poles are not tones.
    if (!(m.z.imag() > 0.0) || !std::isfinite(m.frequency_hz)) continue;
    if (m.frequency_hz < lo || m.frequency_hz > hi) continue;
    // The least damped first: an undamped pair on the unit circle is a tone. Ranked by the
    // decay rate |ln |z|| (the line's half-power bandwidth, fs |ln |z|| / pi Hz) rather than by
    // the damping ratio, which divides it by the frequency and so favours high-frequency noise
    // poles; a tone fitted with noise can sit slightly outside the circle, |.| ranks both alike.
    c.push_back({m.frequency_hz, -std::abs(std::log(std::abs(m.z)))});
  }
  return StrongestCandidates(std::move(c), tones, separation);
}

bool FrequencyTrackerOptions::IsValid(const std::string& prefix, std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why != nullptr) *why = prefix + m;
    return false;
  };
  if (!(update_interval_s > 0.0) || !std::isfinite(update_interval_s)) {
    return fail("update_interval_s: expected > 0 s");
  }
  if (!(window_s > 0.0) || !std::isfinite(window_s)) return fail("window_s: expected > 0 s");
  if (zero_padding < 1) return fail("zero_padding: expected >= 1");
  if (!(min_hz >= 0.0) || !(max_hz >= 0.0) || (max_hz > 0.0 && min_hz >= max_hz)) {
    return fail("min_hz/max_hz: expected 0 <= min_hz < max_hz (max_hz 0 = fs / 2)");
  }
  if (!(min_separation_hz >= 0.0)) return fail("min_separation_hz: expected >= 0 Hz");
  if (arx_order < 0) return fail("arx_order: expected p >= 0 (0 = automatic)");
  return true;
}

std::vector<double> PeriodogramPeaks(const Eigen::Ref<const Eigen::MatrixXd>& s, double fs,
                                     int tones, const FrequencyTrackerOptions& options) {
  const Eigen::Index n = s.rows();
  std::size_t m = 1;
  while (m < static_cast<std::size_t>(options.zero_padding) * static_cast<std::size_t>(n)) m <<= 1;
  std::vector<double> power(m / 2 + 1, 0.0);
  std::vector<std::complex<double>> x(m);
  for (Eigen::Index c = 0; c < s.cols(); ++c) {
    const double mean = s.col(c).mean();  // a bias would leak into the lowest bins
    std::fill(x.begin(), x.end(), std::complex<double>(0.0, 0.0));
    for (Eigen::Index k = 0; k < n; ++k) {
      const double w = 0.5 - 0.5 * std::cos(2.0 * kPi * (static_cast<double>(k) + 0.5) / n);
      x[static_cast<std::size_t>(k)] = w * (s(k, c) - mean);
    }
    Fft(&x);
    for (std::size_t j = 0; j < power.size(); ++j) power[j] += std::norm(x[j]);
  }
  const double df = fs / static_cast<double>(m);
  const double lo = options.min_hz;
  const double hi = options.max_hz > 0.0 ? options.max_hz : fs / 2.0;
  const double separation = options.min_separation_hz > 0.0 ? options.min_separation_hz
                                                            : 4.0 * fs / static_cast<double>(n);
  struct Peak {
    double hz, power;
  };
  std::vector<Peak> peaks;
  for (std::size_t j = 1; j + 1 < power.size(); ++j) {
    const double f = static_cast<double>(j) * df;
    if (f < lo || f > hi) continue;
    if (!(power[j] > power[j - 1] && power[j] >= power[j + 1])) continue;
    double offset = 0.0;
    if (power[j - 1] > 0.0 && power[j + 1] > 0.0) {
      const double a = std::log(power[j - 1]), b = std::log(power[j]), c = std::log(power[j + 1]);
      const double denom = a - 2.0 * b + c;
      if (denom < 0.0) offset = std::clamp(0.5 * (a - c) / denom, -0.5, 0.5);
    }
    peaks.push_back({(static_cast<double>(j) + offset) * df, power[j]});
  }
  std::vector<TrackerCandidate> candidates;
  for (const Peak& p : peaks) candidates.push_back({p.hz, p.power});
  return StrongestCandidates(std::move(candidates), tones, separation);
}

FrequencyTracker::FrequencyTracker(Eigen::Index channels, double fs, int tones,
                                   const FrequencyTrackerOptions& options,
                                   const std::string& prefix)
    : options_(options), fs_(fs), tones_(tones), q_(channels) {
  std::string why;
  if (!options.IsValid(prefix, &why)) throw UsageError(why);
  if (!(fs > 0.0)) throw UsageError(prefix + "fs: expected > 0 Hz");
  if (channels < 1) throw UsageError(prefix + "channels: expected >= 1");
  if (tones < 1) throw UsageError(prefix + "tones: expected L >= 1 frequencies to track");
  window_ = static_cast<Eigen::Index>(std::lround(options.window_s * fs));
  interval_ = std::max<Eigen::Index>(
      1, static_cast<Eigen::Index>(std::lround(options.update_interval_s * fs)));
  if (window_ < 8) {
    throw UsageError(prefix + "window_s: expected at least 8 samples, got " +
                     std::to_string(window_));
  }
  ring_ = Eigen::MatrixXd::Zero(window_, q_);
}

bool FrequencyTracker::Push(const Eigen::Ref<const Eigen::VectorXd>& sample) {
  ring_.row(count_ % window_) = sample.transpose();
  ++count_;
  ++since_update_;
  if (since_update_ < interval_) return false;
  since_update_ = 0;
  if (count_ < 8) return false;
  const int before = updates_;
  Estimate();
  return updates_ != before;
}

void FrequencyTracker::Estimate() {
  const Eigen::Index n = std::min<Eigen::Index>(count_, window_);
  Eigen::MatrixXd s(n, q_);
  for (Eigen::Index k = 0; k < n; ++k) s.row(k) = ring_.row((count_ - n + k) % window_);
  FrequencyUpdate update;
  update.time_s = static_cast<double>(count_ - 1) / fs_;
  const bool arx = options_.estimator == FrequencyEstimator::kArxModal;
  update.coarse_hz = arx ? ArxModalFrequencies(s, fs_, tones_, options_)
                         : PeriodogramPeaks(s, fs_, tones_, options_);
  if (update.coarse_hz.empty()) return;  // nothing found: keep the last estimate
  // Fewer peaks than tones: the missing ones keep their previous estimate.
  update.frequencies_hz = update.coarse_hz;
  update.refined.assign(update.coarse_hz.size(), false);
  if (options_.refine && !arx) {
    try {
      const ToneFitResult fit = FitTones(s, fs_, update.coarse_hz, options_.tone_fit);
      for (std::size_t t = 0; t < fit.tones.size(); ++t) {
        if (fit.tones[t].converged && std::isfinite(fit.tones[t].frequency_hz)) {
          update.frequencies_hz[t] = fit.tones[t].frequency_hz;
          update.refined[t] = true;
        }
      }
    } catch (const Error&) {
      // A window the fit cannot use (too short for the parameter count): the coarse values stand.
    }
  }
  while (static_cast<int>(update.frequencies_hz.size()) < tones_) {
    const std::size_t t = update.frequencies_hz.size();
    update.frequencies_hz.push_back(t < last_.frequencies_hz.size() ? last_.frequencies_hz[t]
                                                                    : update.frequencies_hz.back());
    update.refined.push_back(false);
  }
  last_ = std::move(update);
  ++updates_;
}

}  // namespace vibiso
