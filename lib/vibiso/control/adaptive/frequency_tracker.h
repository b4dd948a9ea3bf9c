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

struct FrequencyTrackerOptions {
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
  }
};

struct FrequencyUpdate {
  double time_s = 0.0;                 // of the last sample in the window
  std::vector<double> coarse_hz;       // periodogram peaks (L), ascending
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

}  // namespace vibiso
