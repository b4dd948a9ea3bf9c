// Disturbance generators: what shakes an isolation platform, and what a rig records about it.
//
// Everything here is sampled at t = k / fs for integer k (k may be negative: a scenario's settle
// time runs the disturbance before t = 0). Deterministic parts (tones, frequency profiles,
// harmonic series) are closed-form functions of k; random parts (broadband noise) are drawn from
// a seeded std::mt19937_64 in sample order, so a record generated block by block is identical to
// one generated in one go. The TOML schema that fills these specs is docs/scenarios.md.
//
// Phases are integrated in cycles (turns) and reduced to [0, 1) before multiplying by 2 pi, so
// long records keep full precision:  x(k) = A sin(2 pi frac(h c(t_k)) + phi),  c(t) = int_0^t f.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

namespace vibiso {

// ---------------------------------------------------------------------------------------------
// Random numbers

// An independent, reproducible stream for one random component of a scenario: std::seed_seq of
// (seed low 32 bits, seed high 32 bits, purpose, index). seed_seq and mt19937_64 are fully
// specified by the C++ standard, so a seed gives the same stream on every conforming platform.
std::mt19937_64 MakeRandomStream(std::uint64_t seed, std::uint32_t purpose, std::uint32_t index);

// Purposes for MakeRandomStream (a new random component takes a new purpose or index, so adding
// it never changes the draws of the others).
inline constexpr std::uint32_t kStreamDisturbanceNoise = 1;  // index: disturbance.noise entry
inline constexpr std::uint32_t kStreamSensorNoise = 2;       // index: sensor (0-based)
inline constexpr std::uint32_t kStreamExcitation = 3;        // index: actuator (0-based)

// Standard normal deviates N(0, 1) by the Box-Muller transform on 53-bit uniforms. Written out
// (not std::normal_distribution, whose algorithm is implementation-defined) so records are
// reproducible across standard libraries.
class GaussianSource {
 public:
  explicit GaussianSource(std::mt19937_64 rng) : rng_(rng) {}
  double Next();

 private:
  std::mt19937_64 rng_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

// ---------------------------------------------------------------------------------------------
// Frequency profiles and tones

// One breakpoint of a frequency profile: at t_s seconds the frequency is f_hz.
struct ProfilePoint {
  double t_s = 0.0;
  double f_hz = 0.0;
  bool operator==(const ProfilePoint& o) const { return t_s == o.t_s && f_hz == o.f_hz; }
};

// A piecewise-linear instantaneous frequency f(t) through breakpoints (t_i, f_i), t_i
// non-decreasing: f = f_0 before t_0, linear between breakpoints (a hold is two breakpoints with
// equal f; two breakpoints at the same t make a step), f = f_last after the last. The phase is
// the exact integral c(t) = int_0^t f(s) ds in cycles, so it is continuous everywhere, including
// across steps and ramps: there are no phase jumps.
class FrequencyProfile {
 public:
  // Precondition (checked by the scenario parser, asserted here): at least one point, t
  // non-decreasing, every value finite, f >= 0.
  explicit FrequencyProfile(std::vector<ProfilePoint> points);
  static FrequencyProfile Constant(double f_hz) { return FrequencyProfile({{0.0, f_hz}}); }

  double FrequencyAt(double t_s) const;  // Hz
  double CyclesAt(double t_s) const;     // int_0^t f, cycles (negative for t < 0)
  double MaxFrequency() const;           // Hz, the largest f_i
  const std::vector<ProfilePoint>& points() const { return points_; }

 private:
  double Antiderivative(double t_s) const;  // int_{t_0}^t f
  std::vector<ProfilePoint> points_;
  std::vector<double> cycles_at_point_;  // Antiderivative(t_i)
  double offset_ = 0.0;                  // Antiderivative(0)
};

// A harmonic series on a (possibly time-varying) fundamental:
//   x(t) = sum_{h=1..H} a_h sin(2 pi h c(t) + phi_h),   c(t) = int_0^t f_1.
// A single tone is the series with one harmonic.
struct HarmonicSeries {
  FrequencyProfile fundamental = FrequencyProfile::Constant(0.0);
  std::vector<double> amplitudes;  // a_h, any unit (the signal's), h = 1..H
  std::vector<double> phases_rad;  // phi_h, rad, same length as amplitudes
};

// Adds the series sampled at k = k0 .. k0 + out.size() - 1 (t = k / fs) into out.
void AddHarmonicSeries(const HarmonicSeries& series, double fs, std::int64_t k0,
                       Eigen::Ref<Eigen::VectorXd> out);

// ---------------------------------------------------------------------------------------------
// Broadband noise

// Gaussian noise with a given RMS, white or band-limited to [lo_hz, hi_hz]: white N(0, 1)
// filtered by a 4th-order Butterworth high-pass at lo_hz (omitted when lo_hz = 0) and a
// 4th-order Butterworth low-pass at hi_hz (omitted when hi_hz = fs/2), both by the bilinear
// transform with pre-warping, then scaled so the stationary RMS is exactly `rms`
// (scale = rms / sqrt(sum_k h_k^2), h the cascade's impulse response). The filter is run from
// rest through a warm-up as long as its impulse response (until its tail energy is below 1e-15
// of the total) before the first output, so the output is stationary from its first sample.
class BandNoise {
 public:
  // Preconditions: rms >= 0, 0 <= lo_hz < hi_hz <= fs / 2, fs > 0.
  BandNoise(double rms, double lo_hz, double hi_hz, double fs, std::mt19937_64 rng);
  // Overwrites out with the next out.size() samples.
  void Fill(Eigen::Ref<Eigen::VectorXd> out);
  // Stationary variance gain of the filter cascade for unit-variance white input (1 if white).
  double filter_power_gain() const { return power_gain_; }

 private:
  struct Biquad {  // direct form II transposed
    double b0, b1, b2, a1, a2;
    double s1 = 0.0, s2 = 0.0;
    double Step(double x) {
      const double y = b0 * x + s1;
      s1 = b1 * x - a1 * y + s2;
      s2 = b2 * x - a2 * y;
      return y;
    }
  };
  double Filter(double x);

  GaussianSource gauss_;
  std::vector<Biquad> sections_;
  double scale_ = 1.0;
  double power_gain_ = 1.0;
};

// ---------------------------------------------------------------------------------------------
// Disturbance specification (the [disturbance], [sensor_disturbance] and [reference] tables)

// A constant tone on one disturbance source: amplitude sin(2 pi f t + phase).
struct ToneSpec {
  double frequency_hz = 0.0;  // [0, fs/2)
  double amplitude = 0.0;     // >= 0, in the source's unit (e.g. N for the UQP shaker)
  double phase_deg = 0.0;     // degrees
  int source = 1;             // 1-based disturbance source (column of Bw)
};

// A tone whose frequency follows a profile (hold / ramp / hold, ...), phase continuous.
struct VaryingToneSpec {
  std::vector<ProfilePoint> profile;
  double amplitude = 0.0;
  double phase_deg = 0.0;
  int source = 1;
};

// A harmonic series: harmonic h (1-based) at h times the fundamental. The fundamental is
// constant (fundamental_hz) or follows a profile (profile non-empty; fundamental_hz unused).
struct HarmonicsSpec {
  double fundamental_hz = 0.0;
  std::vector<ProfilePoint> profile;
  std::vector<double> amplitudes;  // per harmonic, >= 0, source unit
  std::vector<double> phases_deg;  // per harmonic
  int source = 1;
};

// Broadband Gaussian noise on one source (BandNoise).
struct NoiseSpec {
  double rms = 0.0;  // >= 0, source unit
  double band_lo_hz = 0.0;
  double band_hi_hz = 0.0;  // resolved: fs/2 means no low-pass (white up to Nyquist)
  int source = 1;
};

// Everything that drives the disturbance input w of the plant (PlantModel::Bw, Dw).
struct DisturbanceSpec {
  std::vector<ToneSpec> tones;
  std::vector<VaryingToneSpec> varying_tones;
  std::vector<HarmonicsSpec> harmonics;
  std::vector<NoiseSpec> noise;
  std::vector<double> bias;  // per source (d), source unit
};

// A tone added directly at the sensors: amplitude_s sin(2 pi f t + phase_s) on sensor s.
struct SensorToneSpec {
  double frequency_hz = 0.0;
  std::vector<double> amplitude;  // per sensor (q), output unit
  std::vector<double> phase_deg;  // per sensor (q)
};

// Disturbance specified where it is measured: tones and a constant offset at each sensor.
struct SensorDisturbanceSpec {
  std::vector<SensorToneSpec> tones;
  std::vector<double> bias;  // per sensor (q), output unit
};

// The disturbance-correlated reference x a rig records.
enum class ReferenceType {
  kNone,        // no /x dataset
  kDrive,       // the disturbance sources w themselves (the shaker drive), d channels
  kTachometer,  // one channel: a once-per-cycle pulse or a sine at the fundamental
};
enum class TachWaveform { kPulse, kSine };

struct ReferenceSpec {
  ReferenceType type = ReferenceType::kNone;
  TachWaveform waveform = TachWaveform::kPulse;
  double amplitude = 5.0;             // V: pulse height (TTL-like) or sine amplitude
  double duty = 0.1;                  // pulse: fraction of each cycle that is high, (0, 1)
  double frequency_hz = 0.0;          // tachometer frequency when profile is empty
  std::vector<ProfilePoint> profile;  // else the tachometer follows this profile
  double phase_deg = 0.0;  // pulse rises / sine crosses zero upwards at cycle phase -phase
};

const char* ToString(ReferenceType t);
const char* ToString(TachWaveform w);
// Return false for an unknown name.
bool FromString(const std::string& s, ReferenceType* t);
bool FromString(const std::string& s, TachWaveform* w);

// ---------------------------------------------------------------------------------------------
// Generators (sequential: each Next() continues where the last one ended)

// The disturbance source signals w (samples x d) from a resolved DisturbanceSpec: the sum of all
// tones, varying tones, harmonic series, noise and the bias, each on its source column.
class DisturbanceGenerator {
 public:
  // first_sample: k of the first sample (negative when the scenario settles before t = 0).
  DisturbanceGenerator(const DisturbanceSpec& spec, int sources, double fs, std::uint64_t seed,
                       std::int64_t first_sample);
  void Next(Eigen::Ref<Eigen::MatrixXd> w);  // overwrites w (rows x d)

 private:
  struct Periodic {
    HarmonicSeries series;
    int column;
  };
  struct Noise {
    BandNoise noise;
    int column;
  };
  double fs_;
  std::int64_t k_;
  std::vector<Periodic> periodic_;
  std::vector<Noise> noise_;
  Eigen::RowVectorXd bias_;
  Eigen::VectorXd scratch_;
};

// The sensor-side disturbance (tones + bias, samples x q).
class SensorDisturbanceGenerator {
 public:
  SensorDisturbanceGenerator(const SensorDisturbanceSpec& spec, int sensors, double fs,
                             std::int64_t first_sample);
  void Next(Eigen::Ref<Eigen::MatrixXd> out);  // overwrites out (rows x q)

 private:
  double fs_;
  std::int64_t k_;
  std::vector<std::vector<HarmonicSeries>> per_sensor_;  // tones of each sensor
  Eigen::RowVectorXd bias_;
};

// White Gaussian sensor noise, RMS per sensor (samples x q), one stream per sensor.
class SensorNoiseGenerator {
 public:
  SensorNoiseGenerator(const std::vector<double>& rms, std::uint64_t seed);
  void Next(Eigen::Ref<Eigen::MatrixXd> out);

 private:
  std::vector<double> rms_;
  std::vector<GaussianSource> sources_;
};

// The reference x: for kDrive a copy of w; for kTachometer one channel from the profile.
class ReferenceGenerator {
 public:
  ReferenceGenerator(const ReferenceSpec& spec, int sources, double fs, std::int64_t first_sample);
  int channels() const { return channels_; }
  // x is rows x channels(); w is the same rows of the disturbance sources.
  void Next(const Eigen::Ref<const Eigen::MatrixXd>& w, Eigen::Ref<Eigen::MatrixXd> x);

 private:
  ReferenceSpec spec_;
  FrequencyProfile profile_;
  double fs_;
  std::int64_t k_;
  int channels_;
};

}  // namespace vibiso
