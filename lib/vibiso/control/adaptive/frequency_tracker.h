// Batch frequency re-estimation for the clear-box sine/cosine method (Agrawal & Chen 2004,
// sec. 3.2.2 and 4: the frequency estimates are "updated through batch processing once per
// second").
//
// The tracker keeps the last window_s of a q-channel signal (the disturbance effect eta(k)) and,
// every update_interval_s, re-estimates the L frequencies from it:
//
//   coarse  the Hann-windowed periodogram summed over channels,
//             P(f) = sum_c |sum_k w(k) s_c(k) exp(-i 2 pi f k / fs)|^2,
//           on the grid f = j fs / M of a zero-padded DFT (M = the power of two >= zero_padding x
//           the window length; radix-2 FFT, so no FFTW in control); the L largest local maxima
//           inside [min_hz, max_hz] at least min_separation_hz apart, each refined by a
//           parabola through the log-periodogram at the peak and its two neighbours, and
//           returned in ascending order;
//   refine  (refine = true) ident's FitTones (tone_fit.h) on the window from the coarse
//           frequencies; a tone whose fit converged replaces its coarse value, one that did
//           not keeps it (a chirp inside the window is not a tone, and the fit says so).
//
// Or, estimator = kArxModal, the paper's own re-identification (Agrawal & Chen 2004, sec. 3.2.1,
// the ARX modal method of eqs. 9-14 applied to the batch): an output-only ARX (AR) model of
// order p is fitted to the window (ident/arx.h, m = 0), its companion form decomposed into
// modes (ident/modes.h), and the L least damped modes inside [min_hz, max_hz] at least
// min_separation_hz apart give the frequencies (|s| / (2 pi), ascending). A tone is an
// undamped pole pair of the AR model; noise and the plant's filtering give damped ones. No tone
// fit follows (refine applies to the periodogram). The modes are ranked by their decay rate
// |ln |z|| (the line's bandwidth), not the damping ratio, which would favour high-frequency
// noise poles. arx_order 0 = automatic: the smallest p with p q >= max(120, 4 L + 4) poles, at
// least 2 and at most N / (5 q) for a window of N samples: a least-squares AR fit biases a tone
// in noise inwards and off frequency, less as the order grows (frequency_tracker.cc).
//
// Accuracy in white noise: coarse within about 0.1 grid steps after interpolation (a Hann peak
// is nearly parabolic in dB); refined about the Cramer-Rao bound of tone_fit.h,
// sqrt(24) sigma fs / (2 pi N^1.5 |A|). Between updates the estimate is held, so a frequency that
// moves is always late by between one interval and one interval plus half a window: the
// sine/cosine method's weakness on fast ramps (sec. 4, Fig. 8) is this lag, reproduced, not
// hidden.
//
// Push stores one sample and does not allocate; the update (at most once per interval)
// allocates its work arrays.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "vibiso/core/fields.h"
#include "vibiso/ident/tone_fit.h"

namespace vibiso {

enum class FrequencyEstimator { kPeriodogram, kArxModal };
std::string ToString(FrequencyEstimator estimator);  // "periodogram", "arx-modal"
template <>
struct EnumCount<FrequencyEstimator> : std::integral_constant<int, 2> {};
// UsageError listing the names for an unknown one; `what` names the option ("--tracker").
FrequencyEstimator FrequencyEstimatorFromString(const std::string& name, const std::string& what);

struct FrequencyTrackerOptions {
  // kPeriodogram: the periodogram peaks, refined by the tone fit (the default: it needs no
  // model order and its refined error is at the Cramer-Rao bound); kArxModal: the paper's ARX
  // modal re-identification.
  FrequencyEstimator estimator = FrequencyEstimator::kPeriodogram;
  int arx_order = 0;               // kArxModal: AR order p >= 0 (0 = automatic, above)
  double update_interval_s = 1.0;  // > 0; the paper's once per second
  double window_s = 1.0;           // > 0, length of the batch: at most the last window_s
  int zero_padding = 4;            // >= 1, DFT grid = fs / (zero_padding x window) or finer
  double min_hz = 0.0;             // search band, Hz; 0 <= min_hz < max_hz
  double max_hz = 0.0;             // 0 = fs / 2
  // Two peaks closer than this are one (Hz, >= 0); 0 = 4 DFT bins of the window (fs / N), about
  // the Hann main-lobe width.
  double min_separation_hz = 0.0;
  bool refine = true;  // FitTones after the coarse search
  ToneFitOptions tone_fit;

  bool IsValid(const std::string& prefix, std::string* why) const;

  // The field list (core/fields.h): vibiso.ff attributes, JSON. tone_fit keeps its defaults.
  template <typename Archive>
  void Serialize(Archive* a) {
    a->Visit("update_interval_s", &update_interval_s, {"s", "re-estimation interval", Above(0)});
    a->Visit("window_s", &window_s, {"s", "batch length of each estimate", Above(0)});
    a->Visit("zero_padding", &zero_padding, {"", "DFT zero padding factor", AtLeast(1)});
    a->Visit("min_hz", &min_hz, {"Hz", "search band, lower edge", AtLeast(0)});
    a->Visit("max_hz", &max_hz, {"Hz", "search band, upper edge; 0 = fs / 2", AtLeast(0)});
    a->Visit("min_separation_hz", &min_separation_hz,
             {"Hz", "closest two tracked tones may be", AtLeast(0)});
    a->Visit("refine", &refine, {"", "refine the coarse search by the tone fit"});
    a->Visit("estimator", &estimator, {"", "periodogram or arx-modal"});
    a->Visit("arx_order", &arx_order, {"", "AR order of arx-modal; 0 = automatic", AtLeast(0)});
  }
};

struct FrequencyUpdate {
  double time_s = 0.0;                 // of the last sample in the window
  std::vector<double> coarse_hz;       // periodogram peaks or ARX modal frequencies, ascending
  std::vector<double> frequencies_hz;  // the new estimates (refined where the fit converged)
  std::vector<bool> refined;           // per tone: FitTones converged and was used
};

class FrequencyTracker {
 public:
  // channels q >= 1, fs > 0 Hz, tones L >= 1. Throws UsageError for bad options (prefixed by
  // `prefix`) or a window shorter than 8 samples.
  FrequencyTracker(Eigen::Index channels, double fs, int tones,
                   const FrequencyTrackerOptions& options, const std::string& prefix = "track.");

  // Appends one sample (q). Returns true when this sample completed an update interval and the
  // estimates were re-computed (then last_update() holds them).
  bool Push(const Eigen::Ref<const Eigen::VectorXd>& sample);

  const FrequencyUpdate& last_update() const { return last_; }
  int updates() const { return updates_; }
  Eigen::Index window_samples() const { return window_; }
  Eigen::Index channels() const { return q_; }
  const FrequencyTrackerOptions& options() const { return options_; }

 private:
  void Estimate();

  FrequencyTrackerOptions options_;
  double fs_ = 0.0;
  int tones_ = 0;
  Eigen::Index q_ = 0, window_ = 0, interval_ = 0;
  Eigen::MatrixXd ring_;  // window x q, row (count mod window)
  long count_ = 0;
  long since_update_ = 0;
  int updates_ = 0;
  FrequencyUpdate last_;
};

// The coarse estimate on its own (exposed for tests): the L largest periodogram peaks of s
// (N x q) at fs as described above, ascending. Fewer than L when fewer peaks exist.
std::vector<double> PeriodogramPeaks(const Eigen::Ref<const Eigen::MatrixXd>& s, double fs,
                                     int tones, const FrequencyTrackerOptions& options);

// The ARX modal estimate on its own (exposed for tests): the frequencies of the L least damped
// modes of an AR(p) fit to s (N x q) at fs as described above, ascending; p = options.arx_order
// or the automatic order. Fewer than L when fewer modes qualify; empty when the fit fails (too
// few samples, a singular regressor).
std::vector<double> ArxModalFrequencies(const Eigen::Ref<const Eigen::MatrixXd>& s, double fs,
                                        int tones, const FrequencyTrackerOptions& options);
// The automatic AR order of kArxModal for q channels and L tones (before the window's cap).
int AutomaticArxModalOrder(Eigen::Index channels, int tones);

}  // namespace vibiso
