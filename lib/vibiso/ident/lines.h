// Periodic lines in an output-only record: spectral peaks above a robust noise floor, each
// classified as a narrow-band line or a lightly damped resonance, lines refined by the tone fit
// (ident/tone_fit.h) and grouped into harmonic families. See docs/algorithms.md, "Periodic
// lines in output-only records".
//
// 1. PSD S(f_j) of the channel by Welch (dsp/welch.h; default window Blackman-Harris, whose
//    -92 dB sidelobes keep a strong line's leakage from posing as further peaks), f_j = j fs / L.
// 2. Noise floor: the running median of S over 2 W + 1 bins (W = floor_halfwidth_bins, clipped
//    at the band edges). A median ignores the few bins a line or a resonance occupies as long
//    as they are fewer than half the window, so the default W is wide (1/12 of the bins).
// 3. Peaks: local maxima of S with S(f_j) > floor(f_j) 10^(threshold_db / 10), taken in order
//    of height. A maximum within an accepted peak's half-power band widened by the window's
//    main-lobe half-width (2 x its half-power width) is the same feature and is dropped; so is
//    one in an accepted peak's zone (its run of bins above the threshold and, for a resonance,
//    its Lorentzian skirts down to 6 dB below the threshold) unless it stands the threshold
//    above S just outside its own main lobe on at least one side (a line on a resonance's
//    skirt or a sideband beside its carrier does; noise ripple on a skirt does not). Detection
//    rule: a fixed threshold in dB above the median floor (default 10 dB). With K Welch averages
//    the PSD of noise scatters as chi^2_{2K} / (2K) about its mean (about +-1 dB for K = 28), so 10
//    dB leaves no noise bin above it in practice.
// 4. Width: the full width between the points, interpolated linearly between bins, where S falls
//    (and stays, for a main-lobe half-width) below floor + (peak - floor) / 2, or the valley
//    before S climbs above the peak (a stronger neighbour). A stationary
//    sinusoid's width is the window's main lobe, w_win = (half-power width of |W(f)|^2 in
//    bins) fs / L (1.90 bins for Blackman-Harris, 1.44 for Hann). A peak wider than
//    line_width_ratio w_win is a resonance. Its centre and half-power width 2 b come from a
//    Lorentzian H / (1 + ((f - f_n) / b)^2) fitted to S - floor over 1.5 half-widths either
//    side (the shape of a lightly damped mode's PSD near f_n), and its damping ratio is
//    zeta = sqrt((2 b)^2 - w_win^2) / (2 f_n) (half-power bandwidth 2 zeta f_n, less the
//    window's width in quadrature). The tests find it within -20 .. +14 % of zeta.
// 5. Lines are refined together by FitTones on the time series (started from the PSD peaks,
//    scanned over +-1 Welch bin), giving frequency, amplitude (of A cos(2 pi f t + phi), in the
//    signal's unit) and phase with standard errors. The fit's errors assume a white residual;
//    they are scaled by sqrt(S_local fs / 2 / sigma^2) when that is > 1 (S_local the median
//    PSD within 4 main-lobe half-widths of the line, its main lobe left out: the noise next to
//    it, against the residual variance), since a tone's Cramer-Rao bound in coloured noise
//    depends on the noise PSD at its frequency.
// 6. Families: repeatedly, the line f0 with the most other lines f at |f - k f0| <= tol_k,
//    k = round(f / f0) >= 2, tol_k = max(family_sigma sqrt(se_f^2 + k^2 se_f0^2),
//    family_resolution_fraction fs / N), becomes a family's fundamental (ties: the larger sum
//    of SNR); f0 is then re-estimated by weighted least squares over the members,
//    f0 = sum(k f_k / se_k^2) / sum(k^2 / se_k^2), with the standard error min_k se_k / k (not
//    1 / sqrt(sum(k^2 / se_k^2)): the members' errors are correlated when a common timing
//    jitter moves every harmonic, as for impacts; the simulated bearing of the tests shows the
//    independent-error value 3-5 times too small). A family has
//    >= 2 members; a missing fundamental is not inferred; one line per harmonic number.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "vibiso/dsp/welch.h"
#include "vibiso/ident/tone_fit.h"

namespace vibiso {

enum class PeakKind { kLine, kResonance };
std::string ToString(PeakKind kind);  // "line", "resonance"

struct LineSearchOptions {
  // Welch PSD. segment_length 0 = automatic (dsp/welch.h: the largest power of two <= N / 8).
  WelchOptions welch = [] {
    WelchOptions w;
    w.window = WindowKind::kBlackmanHarris;
    return w;
  }();
  double threshold_db = 10.0;               // peak height above the floor, dB, > 0
  Eigen::Index floor_halfwidth_bins = 0;    // W, >= 1; 0 = automatic: max(8, (L/2 + 1) / 12)
  double line_width_ratio = 2.0;            // > 1: wider than this times w_win is a resonance
  int max_peaks = 20;                       // most peaks kept (the highest above the floor), >= 1
  double family_sigma = 4.0;                // > 0, standard errors allowed for |f - k f0|
  double family_resolution_fraction = 0.5;  // >= 0, of fs / N: smallest tolerance
  bool refine = true;                       // refine lines by the tone fit
  int tone_max_iterations = 100;            // >= 1

  // False with *why naming the option (CLI spelling where there is one) when out of range.
  bool IsValid(std::string* why) const;
};

struct SpectralPeak {
  PeakKind kind = PeakKind::kLine;
  // Lines: the tone fit's values when refined; else the PSD peak (parabolic interpolation of
  // log S over three bins), frequency_se_hz a quarter Welch bin, amplitude from the peak's
  // power above the floor (A = sqrt(2 P)) and amplitude_se / phase NaN.
  // Resonances: the PSD peak; frequency_se_hz, amplitude, amplitude_se and phase are NaN.
  double frequency_hz = 0.0;
  double frequency_se_hz = 0.0;
  double amplitude = 0.0;
  double amplitude_se = 0.0;
  double phase_rad = 0.0;
  double phase_se_rad = 0.0;
  bool refined = false;      // the tone fit converged for this line
  double se_scale = 1.0;     // the coloured-noise factor applied to the fit's errors (step 5)
  double psd_peak = 0.0;     // S at the peak bin, unit^2 / Hz
  double psd_floor = 0.0;    // the floor there
  double psd_local = 0.0;    // S_local (step 5), unit^2 / Hz
  double snr_db = 0.0;       // 10 log10(psd_peak / psd_floor)
  double width_hz = 0.0;     // measured half-power width
  double width_ratio = 0.0;  // width_hz / w_win
  double damping = 0.0;      // resonances: zeta (step 4); NaN for lines
  double band_rms = 0.0;     // sqrt(sum (S - floor) fs / L) over the half-power band, unit
  int family = -1;           // index into LineSearchResult::families, -1 = none
  int harmonic = 0;          // k within the family, 0 = none
};

struct LineFamily {
  double fundamental_hz = 0.0;
  double fundamental_se_hz = 0.0;
  std::vector<int> members;    // indices into the peaks, ascending frequency
  std::vector<int> harmonics;  // k of each member
};

struct LineSearchResult {
  std::vector<SpectralPeak> peaks;   // ascending frequency
  std::vector<LineFamily> families;  // ascending fundamental
  double fs = 0.0;
  Eigen::Index samples = 0;
  Eigen::Index segment_length = 0, segments = 0, floor_halfwidth_bins = 0;
  double resolution_hz = 0.0;                // fs / L
  double window_width_hz = 0.0;              // w_win
  Eigen::VectorXd frequency_hz, psd, floor;  // the PSD and its floor, L/2 + 1 values
};

// Searches the record x (N samples at fs > 0 Hz). Throws UsageError for bad options, InputError
// for a record too short for the Welch segment or with a non-finite value.
LineSearchResult FindLines(const Eigen::Ref<const Eigen::VectorXd>& x, double fs,
                           const LineSearchOptions& options);

// Running median of v over [j - halfwidth, j + halfwidth] clipped to the vector (halfwidth >= 0).
Eigen::VectorXd RunningMedian(const Eigen::Ref<const Eigen::VectorXd>& v, Eigen::Index halfwidth);

// Full width, in bins, at which |W(f)|^2 of the window of length L falls to half its peak.
double WindowHalfPowerWidthBins(WindowKind kind, Eigen::Index length);

// Step 6 on *peaks (only kind == kLine take part): sets their family and harmonic and returns
// the families. min_tolerance_hz >= 0 is the floor of tol_k.
std::vector<LineFamily> GroupHarmonicFamilies(std::vector<SpectralPeak>* peaks, double sigma,
                                              double min_tolerance_hz);

}  // namespace vibiso
