// Attenuation metrics of a replay: how much a controller reduced the sensor signals, per sensor,
// per disturbance tone and overall, how fast it got there and what it cost the actuators (the
// quantities of the replay reports of Agrawal & Chen 2004). docs/algorithms.md, "Attenuation
// metrics", gives every definition; the summary:
//
// Band. When AttenuationOptions::band_lo_hz > 0 or band_hi_hz < fs / 2, before, after and noise
// are first limited to [band_lo_hz, band_hi_hz] by an 8th-order zero-phase Butterworth high-pass
// and/or low-pass (dsp/band_limit.h; -6 dB at each edge): every
// broadband figure below (RMS, attenuation, residual over noise, envelope, convergence) is over
// the band; the tone figures always use the unlimited record. On a recorded log the replay picks
// the band that keeps DC, drift and the identified model's error on the excitation out
// (replay/model_error.h, stages/replay_stage.h).
//
// Inputs (N samples at fs Hz): before = y0, the uncontrolled sensors (N x q); after = y, the
// controlled sensors (N x q); optionally noise, the sensor noise alone (N x q, known for
// simulated logs); u, the applied actuator commands (N x m).
//
// Power envelope. Blocks of Lb = max(1, round(envelope_block_s fs)) samples, the tail that does
// not fill a block left out (B = floor(N / Lb) blocks); block b covers samples [b Lb, (b+1) Lb)
// and is placed at its centre t_b = (b + 1/2) Lb / fs:
//   P(b) = sum_sensors (1/Lb) sum_{k in block b} after(k, s)^2          (unit^2)
// Final level: the mean of P over the last nf = max(1, round(final_fraction B)) blocks (the
// mean square of the final span). Levels are floored at 1e-12 times the before mean square
// (-120 dB) so that an exact cancellation still has finite dB.
// Convergence time: the first time after which 10 log10(P / P_final) stays within
// +-convergence_margin_db, interpolated linearly in dB between the centres of the last block
// outside the band and the next one; 0 if no block is outside; NaN (JSON null) if the last
// block is outside ("never converged").
// Steady window [t0, t1): given (steady_start_s, steady_end_s), or automatic
//   t0 = max(t_conv, min_steady_start_fraction T), at most the start of the final span
//   (the final span when not converged), t1 = T = N / fs.
// A window holds the samples k with t0 <= k / fs < t1.
//
// Over a window, per sensor s and overall (root of the sum of the sensors' mean squares):
//   rms_before, rms_after, attenuation_db = 20 log10(rms_before / rms_after)   (> 0 = reduction)
//   residual_over_noise_db = 20 log10(rms_after / rms_noise)   (noise record or given noise RMS)
// Per tone f (Welch PSD of the window, dsp/welch.h): the line power is the PSD summed over the
// bins of the window's main lobe around f, |f_j - f| <= h fs / L (h = 2 bins for Hann and
// Hamming, 4 for Blackman-Harris, 1 for rectangular), times the bin width fs / L:
//   P_line = sum_{|f_j - f| <= h df} S(f_j) df,     df = fs / L
// (for Hann this holds >= 99.9 % of an off-bin tone's power, where the nearest single bin holds
// as little as 48 %), and
//   tone_reduction_db = 10 log10(P_line,before / P_line,after)     per sensor and summed
//   after_over_floor_db = 10 log10(P_line,after / P_line,floor)
// where the floor is the noise record's PSD in the same bins, or, without a noise record, the
// median of the after PSD over the bins h < |j - f / df| <= h + floor_search_bins (outside every
// tone's lobe) times the number of lobe bins (floor_source says which).
// Actuators: RMS over the record and over the steady window, peak |u|, the saturated fraction
// from the closed loop; overall = the largest actuator's RMS (and steady RMS) and peak, so that
// each is a per-actuator figure like the peak, and the mean saturated fraction.
//
// Why metrics.cc is long (about 700 lines): every figure of the report (per sensor, tone, window,
// actuator; convergence; the JSON and the table for people) is computed from the same windows
// and PSD lobes, so they share one set of helpers in one file.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "vibiso/core/fields.h"
#include "vibiso/dsp/welch.h"
#include "vibiso/dsp/window.h"

namespace vibiso {

// A named time span [start_s, end_s) of the record, s, 0 <= start_s < end_s <= T.
struct MetricsWindow {
  std::string name;  // non-empty, unique, not "steady" (JSON key under "windows")
  double start_s = 0.0;
  double end_s = 0.0;
};

struct AttenuationOptions {
  // Steady window, s. steady_start_s < 0 = automatic (see above); steady_end_s < 0 = the end
  // of the record. Otherwise 0 <= start < end <= T.
  double steady_start_s = -1.0;
  double steady_end_s = -1.0;
  // Band around the final level that counts as converged, dB, > 0 (the 3 dB).
  double convergence_margin_db = 3.0;
  // Envelope block length, s, > 0 and at most the record; long enough to hold a few periods
  // of the lowest tone (0.05 s = 5 periods at 100 Hz), short against the convergence time.
  double envelope_block_s = 0.05;
  // Fraction of the record (its end) whose mean square is the final level, (0, 1). 0.2:
  // long enough to average the envelope's block-to-block fluctuation (40 blocks for a 10 s
  // record), short enough to lie after convergence when adaptation takes up to half the run.
  double final_fraction = 0.2;
  // The automatic steady window never starts before this fraction of the record, [0, 1):
  // skips the plant's start-from-rest transient even when the envelope is within the band
  // from the start.
  double min_steady_start_fraction = 0.25;
  // Tone PSD. welch.segment_length = 0 picks L automatically: the smallest power of two with
  // fs / L <= psd_bin_hz, but no longer than allows 8 averages (L <= N_window / 4.5 at 50 %
  // overlap), at least 16. welch.remove_mean and overlap are used as given.
  WelchOptions welch;
  double psd_bin_hz = 1.0;  // target bin width, Hz, > 0
  // Half-width in bins of the neighbourhood whose median after-PSD estimates the floor when
  // there is no noise record, >= 1.
  int floor_search_bins = 20;
  // Band of the broadband figures, Hz (see above): 0 <= band_lo_hz < band_hi_hz; band_hi_hz
  // <= 0 or >= fs / 2 = no upper edge. 0, 0 = the whole record.
  double band_lo_hz = 0.0;
  double band_hi_hz = 0.0;
  // Further windows reported besides the steady one (e.g. {"ramp", 4, 6}).
  std::vector<MetricsWindow> windows;

  // The field list (core/fields.h): the replay file's /metrics attributes, the provenance and
  // the JSON summary. The windows are in the metrics themselves.
  template <typename Archive>
  void Serialize(Archive* a) {
    a->Visit("steady_start_s", &steady_start_s, {"s", "steady window start; < 0 = automatic"});
    a->Visit("steady_end_s", &steady_end_s, {"s", "steady window end; < 0 = the record's end"});
    a->Visit("convergence_margin_db", &convergence_margin_db,
             {"dB", "band around the final level that counts as converged", Above(0)});
    a->Visit("envelope_block_s", &envelope_block_s, {"s", "envelope block length", Above(0)});
    a->Visit("final_fraction", &final_fraction,
             {"", "end fraction of the record whose mean square is the final level", Fraction()});
    a->Visit(
        "min_steady_start_fraction", &min_steady_start_fraction,
        {"", "the automatic steady window starts no earlier than this fraction", Between(0, 1)});
    a->Visit("psd_segment_length", &welch.segment_length,
             {"samples", "tone PSD segment length; 0 = automatic", AtLeast(0)});
    a->Visit("psd_bin_hz", &psd_bin_hz, {"Hz", "target tone PSD bin width", Above(0)});
    a->Visit("floor_search_bins", &floor_search_bins,
             {"bins", "half-width of the noise-floor neighbourhood", AtLeast(1)});
    a->Visit("band_lo_hz", &band_lo_hz,
             {"Hz", "lower edge of the broadband figures' band", AtLeast(0)});
    a->Visit("band_hi_hz", &band_hi_hz,
             {"Hz", "upper edge of the broadband figures' band; <= 0 = fs/2"});
  }
};

// What the data are (everything but the sample blocks).
struct AttenuationInputs {
  double fs = 0.0;                          // Hz, > 0
  std::vector<std::string> sensor_names;    // q, unique; empty = y1, y2, ...
  std::vector<std::string> sensor_units;    // q or empty ("")
  std::vector<std::string> actuator_names;  // m, unique; empty = u1, u2, ...
  std::vector<std::string> actuator_units;  // m or empty
  std::vector<double> tone_hz;              // disturbance frequencies, 0 < f < fs / 2; may be empty
  Eigen::VectorXd saturated_fraction;       // m, in [0, 1] (ClosedLoopResult); empty = unknown
  // Per-sensor noise RMS (q) in the band, used when there is no noise record (a record takes
  // precedence); empty = unknown. noise_source says where it came from (reported).
  Eigen::VectorXd noise_rms;
  std::string noise_source;
  // Why the band is what it is (reported; "" = given or the whole record).
  std::string band_source;
  // Recorded logs: the identified model's error on the excitation (replay/model_error.h), per
  // sensor mean square (q) in the band and over all frequencies; empty = not estimated.
  Eigen::VectorXd model_error_band_ms;
  Eigen::VectorXd model_error_total_ms;
};

// One sensor (or the overall sum) over one window. NaN = undefined (JSON null).
struct SensorLevels {
  std::string name;
  std::string unit;
  double before_rms = 0.0;
  double after_rms = 0.0;
  double attenuation_db = 0.0;
  double noise_rms = 0.0;               // NaN when unknown
  double residual_over_noise_db = 0.0;  // NaN when the noise is unknown
};

// One tone, one sensor (or summed over sensors): line RMS = sqrt(P_line), sensor unit.
struct LineLevels {
  double before_line_rms = 0.0;
  double after_line_rms = 0.0;
  double floor_line_rms = 0.0;
  double tone_reduction_db = 0.0;
  double after_over_floor_db = 0.0;
};

struct ToneMetrics {
  double frequency_hz = 0.0;
  std::vector<LineLevels> sensors;  // q, in sensor order
  LineLevels overall;
  int bins = 0;                      // PSD bins summed
  bool lobe_overlaps_other = false;  // another tone's lobe shares bins: both lines are mixed
};

struct WindowMetrics {
  std::string name;  // "steady" or the MetricsWindow's name
  double start_s = 0.0;
  double end_s = 0.0;
  Eigen::Index samples = 0;
  std::vector<SensorLevels> sensors;  // q
  SensorLevels overall;               // name "overall"
  std::vector<ToneMetrics> tones;     // one per AttenuationInputs::tone_hz
  // Tone PSD (only when there are tones): segment length, averages, bin width.
  Eigen::Index psd_segment_length = 0;
  Eigen::Index psd_segments = 0;
  double psd_bin_hz = 0.0;
  std::string floor_source;  // "noise record" | "median of after PSD" | "" (no tones)
};

struct ActuatorLevels {
  std::string name;
  std::string unit;
  double rms = 0.0;                 // whole record
  double steady_rms = 0.0;          // steady window
  double peak = 0.0;                // max |u| over the record
  double saturated_fraction = 0.0;  // NaN when unknown
};

// The model's error on the excitation of a recorded log (AttenuationInputs::model_error_*), in
// the sensors' unit, and its share of the controlled residual over the steady window's band.
struct ModelErrorLevels {
  bool estimated = false;
  std::vector<double> band_rms, total_rms;  // q
  double overall_band_rms = 0.0, overall_total_rms = 0.0;
  // Model error mean square in the band / after mean square in the band (steady window), overall
  // and per sensor: how much of what is left is the model's, not the disturbance's.
  double share_of_residual = 0.0;
  std::vector<double> sensor_share_of_residual;  // q
};

struct AttenuationReport {
  double fs = 0.0;
  double band_lo_hz = 0.0, band_hi_hz = 0.0;  // as used (band_hi_hz = fs/2 without upper edge)
  std::string band_source;
  std::string noise_source;  // "noise record", the inputs' noise_source, or ""
  ModelErrorLevels model_error;
  Eigen::Index samples = 0;
  double duration_s = 0.0;
  // Convergence (of the summed after envelope).
  double convergence_time_s = 0.0;            // NaN = never
  Eigen::VectorXd sensor_convergence_time_s;  // q, each sensor's own envelope
  double convergence_margin_db = 0.0;
  double envelope_block_s = 0.0;  // as used: Lb / fs
  double final_span_start_s = 0.0;
  double final_level_rms = 0.0;  // sqrt(P_final), overall
  // "given", "convergence", "min_fraction", "final_span" (automatic start capped at, or set
  // to, the final span: converged late or never).
  std::string steady_source;
  WindowMetrics steady;
  std::vector<WindowMetrics> windows;
  std::vector<ActuatorLevels> actuators;  // m
  ActuatorLevels actuator_overall;  // name "largest": each figure the largest over the actuators
  std::string psd_window;           // "hann", ...
  int lobe_half_width_bins = 0;

  // Documented keys (docs/cli.md, `vibiso replay --json`); NaN and infinities are null.
  nlohmann::json ToJson() const;
  // A small table for people: sensors, tones, convergence, windows, actuators.
  std::string BriefReport() const;
};

// Computes the report. before, after: N x q; noise: N x q or empty (0 x 0); u: N x m (m may be
// 0). Throws InputError when shapes or names disagree with each other or with inputs (naming
// which) or a value is not finite, UsageError naming the option for a bad option or a window
// outside the record, InputError when a window is too short for the tone PSD.
AttenuationReport ComputeAttenuation(
    const Eigen::Ref<const Eigen::MatrixXd>& before, const Eigen::Ref<const Eigen::MatrixXd>& after,
    const Eigen::Ref<const Eigen::MatrixXd>& u, const AttenuationInputs& inputs,
    const AttenuationOptions& options,
    const Eigen::Ref<const Eigen::MatrixXd>& noise = Eigen::MatrixXd());

// ---- The pieces, on Eigen types -------------------------------------------------------------

// P(b) of the columns of x (N x c) summed over columns, block length block >= 1: floor(N/block)
// values (empty when N < block).
Eigen::VectorXd PowerEnvelope(const Eigen::Ref<const Eigen::MatrixXd>& x, Eigen::Index block);

// Convergence time, s, of an envelope sampled at the block centres (b + 1/2) block_s against
// final_level (> 0, same unit as the envelope) with the margin in dB; 0 when every value is
// within the band, NaN when the last one is not. Values are compared after flooring at `floor`.
double ConvergenceTime(const Eigen::Ref<const Eigen::VectorXd>& envelope, double block_s,
                       double final_level, double margin_db, double floor = 0.0);

// Per-column mean square of rows [begin, end) of x.
Eigen::VectorXd WindowMeanSquare(const Eigen::Ref<const Eigen::MatrixXd>& x, Eigen::Index begin,
                                 Eigen::Index end);

// 10 log10(num / den) for powers; +inf / -inf / NaN as IEEE gives them for zeros.
double PowerRatioDb(double num, double den);

// Half-width in bins of the main lobe of the window (zeros of its transform): 1 rectangular,
// 2 Hann and Hamming, 4 Blackman-Harris.
int MainLobeHalfWidthBins(WindowKind kind);

// First and one-past-last PSD bin index j with |j df - f| <= half_width df, clipped to the
// one-sided range [0, bins).
std::pair<Eigen::Index, Eigen::Index> LobeBins(double f_hz, double df, int half_width,
                                               Eigen::Index bins);

// Sample index of time t in a record at fs: the first k with k / fs >= t (tolerating rounding
// of t fs to 1e-9 samples).
Eigen::Index SampleAtTime(double t_s, double fs);

}  // namespace vibiso
