// Identification excitation on the actuators: white noise, PRBS, Schroeder multisine, chirp.
//
// All are zero-mean and defined for sample k >= 0 (t = k / fs). With m > 1 excited actuators the
// signals are made mutually uncorrelated (or disjoint in frequency) so a MIMO plant can be
// identified from one record:
//   white      independent Gaussian streams, one per actuator
//   prbs       the same m-sequence, actuator j shifted by j floor(P / m) bits (P = 2^n - 1);
//              shifted m-sequences have circular cross-correlation -1/P
//   multisine  "zippered": the band's lines are dealt out in turn, actuator j gets lines
//              j, j + m, j + 2m, ... so the spectra are disjoint and their union is the band
//   chirp      the same sweep, actuator j delayed by j/m of the sweep period
// The TOML schema that fills ExcitationSpec is docs/scenarios.md.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "vibiso/scenario/disturbance.h"

namespace vibiso {

enum class ExcitationType { kNone, kWhite, kPrbs, kMultisine, kChirp };
enum class ChirpSweep { kLinear, kLog };

const char* ToString(ExcitationType t);
const char* ToString(ChirpSweep s);
bool FromString(const std::string& s, ExcitationType* t);  // false for an unknown name
bool FromString(const std::string& s, ChirpSweep* c);

struct ExcitationSpec {
  ExcitationType type = ExcitationType::kNone;
  std::vector<int> actuators;  // 1-based actuators excited (resolved: never empty unless none)
  double rms = 0.0;            // white, multisine: RMS per actuator, actuator unit
  double amplitude = 0.0;      // prbs: +/- level; chirp: peak; actuator unit
  int prbs_order = 10;         // prbs: LFSR length n in [2, 24], period 2^n - 1 bits
  int prbs_clock_divider = 1;  // prbs: samples per bit, >= 1
  double band_lo_hz = 0.0;     // multisine, chirp: band, 0 <= lo < hi <= fs/2 (log chirp: lo > 0)
  double band_hi_hz = 0.0;
  std::int64_t period_samples = 0;  // multisine: period N (frequency resolution fs / N), >= 4
  double period_s = 0.0;            // chirp: sweep duration (the sweep repeats), > 0
  ChirpSweep sweep = ChirpSweep::kLinear;
};

// A Fibonacci linear-feedback shift register over GF(2) whose feedback taps are a primitive
// polynomial of degree n, so from any non-zero state it runs through all 2^n - 1 non-zero states
// (a maximum-length sequence, "m-sequence"). Starts from the all-ones state.
class MaximumLengthLfsr {
 public:
  static constexpr int kMinOrder = 2;
  static constexpr int kMaxOrder = 24;
  explicit MaximumLengthLfsr(int order);  // kMinOrder <= order <= kMaxOrder (asserted)
  int NextBit();                          // 0 or 1
  std::uint32_t state() const { return state_; }
  static std::int64_t Period(int order) { return (std::int64_t{1} << order) - 1; }

 private:
  int order_;
  std::uint32_t taps_;  // bit i set: stage i + 1 feeds back
  std::uint32_t state_;
};

// The DFT lines (integers k, 1 <= k < N/2) of an N-sample period whose frequency k fs / N lies in
// [lo_hz, hi_hz]; with `actuators` = m > 1, only every m-th of them starting at the `index`-th
// (0-based), i.e. the zippered share of actuator `index`.
std::vector<std::int64_t> MultisineLines(std::int64_t period_samples, double fs, double lo_hz,
                                         double hi_hz, int actuators = 1, int index = 0);

// One period (N samples) of the multisine sum_i A cos(2 pi k_i n / N + phi_i), i = 1..K, with
// Schroeder's phases phi_i = -pi i (i - 1) / K (low crest factor for a flat amplitude spectrum;
// Schroeder 1970) and A = rms sqrt(2 / K), so the RMS over a period is exactly `rms`.
Eigen::VectorXd SchroederMultisine(std::int64_t period_samples,
                                   const std::vector<std::int64_t>& lines, double rms);

// Cycles of a chirp tau seconds into a sweep of duration T from f0 to f1 Hz:
//   linear: f(tau) = f0 + (f1 - f0) tau / T,  c = f0 tau + (f1 - f0) tau^2 / (2 T)
//   log:    f(tau) = f0 (f1 / f0)^(tau / T),  c = f0 T (r^(tau/T) - 1) / ln r,  r = f1 / f0
double ChirpCycles(double tau, double f0, double f1, double T, ChirpSweep sweep);
double ChirpFrequency(double tau, double f0, double f1, double T, ChirpSweep sweep);

// Peak |u| the excitation can reach (for the actuator-limit check): white 4 rms (exceeded with
// probability 6e-5 per sample; such samples are saturated at the limit), prbs and chirp the
// amplitude, multisine the exact peak of its period.
double ExcitationPeak(const ExcitationSpec& spec, double fs);

// The excitation u (samples x m). Sequential: each Next() continues from the last sample.
class ExcitationGenerator {
 public:
  // actuator_limit > 0 saturates at +/- limit (only white noise can reach it after the
  // scenario's limit check).
  ExcitationGenerator(const ExcitationSpec& spec, int actuators, double fs, double actuator_limit,
                      std::uint64_t seed);
  void Next(Eigen::Ref<Eigen::MatrixXd> u);  // overwrites u (rows x m)

 private:
  ExcitationSpec spec_;
  int m_;
  double fs_;
  double limit_;
  std::int64_t k_ = 0;
  std::vector<GaussianSource> white_;
  std::vector<MaximumLengthLfsr> lfsr_;
  std::vector<double> bit_value_;  // current +/- level per excited actuator (prbs)
  Eigen::MatrixXd period_;         // multisine: N x (excited actuators)
  std::int64_t chirp_period_ = 0;  // samples
};

}  // namespace vibiso
