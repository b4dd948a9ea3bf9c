#include "vibiso/scenario/disturbance.h"

#include <algorithm>
#include <cassert>
#include <cmath>

#include "vibiso/core/enum_names.h"

namespace vibiso {
namespace {

constexpr double kTwoPi = 2.0 * M_PI;

double Frac(double x) { return x - std::floor(x); }

double DegToRad(double deg) { return deg * (M_PI / 180.0); }

HarmonicSeries SingleTone(const FrequencyProfile& profile, double amplitude, double phase_deg) {
  HarmonicSeries s;
  s.fundamental = profile;
  s.amplitudes = {amplitude};
  s.phases_rad = {DegToRad(phase_deg)};
  return s;
}

FrequencyProfile ProfileOf(double f_hz, const std::vector<ProfilePoint>& profile) {
  return profile.empty() ? FrequencyProfile::Constant(f_hz) : FrequencyProfile(profile);
}

}  // namespace

std::mt19937_64 MakeRandomStream(std::uint64_t seed, std::uint32_t purpose, std::uint32_t index) {
  std::seed_seq seq{static_cast<std::uint32_t>(seed & 0xffffffffu),
                    static_cast<std::uint32_t>(seed >> 32), purpose, index};
  return std::mt19937_64(seq);
}

double GaussianSource::Next() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  // u1 in (0, 1] so the logarithm is finite; u2 in [0, 1).
  const double u1 = (static_cast<double>(rng_() >> 11) + 1.0) * 0x1.0p-53;
  const double u2 = static_cast<double>(rng_() >> 11) * 0x1.0p-53;
  const double r = std::sqrt(-2.0 * std::log(u1));
  spare_ = r * std::sin(kTwoPi * u2);
  has_spare_ = true;
  return r * std::cos(kTwoPi * u2);
}

// ---------------------------------------------------------------------------------------------

FrequencyProfile::FrequencyProfile(std::vector<ProfilePoint> points) : points_(std::move(points)) {
  assert(!points_.empty());
  cycles_at_point_.resize(points_.size());
  cycles_at_point_[0] = 0.0;
  for (size_t i = 1; i < points_.size(); ++i) {
    assert(points_[i].t_s >= points_[i - 1].t_s);
    const double dt = points_[i].t_s - points_[i - 1].t_s;
    cycles_at_point_[i] =
        cycles_at_point_[i - 1] + 0.5 * (points_[i - 1].f_hz + points_[i].f_hz) * dt;
  }
  offset_ = Antiderivative(0.0);
}

double FrequencyProfile::Antiderivative(double t) const {
  const auto& p = points_;
  if (t <= p.front().t_s) return p.front().f_hz * (t - p.front().t_s);
  // First breakpoint strictly after t; the segment [i-1, i) contains t and has positive length.
  const auto it = std::upper_bound(p.begin(), p.end(), t,
                                   [](double v, const ProfilePoint& q) { return v < q.t_s; });
  if (it == p.end()) return cycles_at_point_.back() + p.back().f_hz * (t - p.back().t_s);
  const size_t i = static_cast<size_t>(it - p.begin()) - 1;
  const double tau = t - p[i].t_s;
  const double slope = (p[i + 1].f_hz - p[i].f_hz) / (p[i + 1].t_s - p[i].t_s);
  return cycles_at_point_[i] + p[i].f_hz * tau + 0.5 * slope * tau * tau;
}

double FrequencyProfile::CyclesAt(double t_s) const { return Antiderivative(t_s) - offset_; }

double FrequencyProfile::FrequencyAt(double t) const {
  const auto& p = points_;
  if (t <= p.front().t_s) return p.front().f_hz;
  const auto it = std::upper_bound(p.begin(), p.end(), t,
                                   [](double v, const ProfilePoint& q) { return v < q.t_s; });
  if (it == p.end()) return p.back().f_hz;
  const size_t i = static_cast<size_t>(it - p.begin()) - 1;
  const double w = (t - p[i].t_s) / (p[i + 1].t_s - p[i].t_s);
  return p[i].f_hz + w * (p[i + 1].f_hz - p[i].f_hz);
}

double FrequencyProfile::MaxFrequency() const {
  double m = 0.0;
  for (const auto& q : points_) m = std::max(m, q.f_hz);
  return m;
}

void AddHarmonicSeries(const HarmonicSeries& series, double fs, std::int64_t k0,
                       Eigen::Ref<Eigen::VectorXd> out) {
  assert(series.amplitudes.size() == series.phases_rad.size());
  const auto& points = series.fundamental.points();
  const bool constant = points.size() == 1;
  const double f1 = points.front().f_hz;
  for (Eigen::Index i = 0; i < out.size(); ++i) {
    const double k = static_cast<double>(k0 + i);
    // Constant fundamental: f k / fs directly (exact at DFT bins); else the profile integral.
    const double c = constant ? f1 * k / fs : series.fundamental.CyclesAt(k / fs);
    double sum = 0.0;
    for (size_t h = 0; h < series.amplitudes.size(); ++h) {
      const double a = series.amplitudes[h];
      if (a == 0.0) continue;
      sum += a * std::sin(kTwoPi * Frac(static_cast<double>(h + 1) * c) + series.phases_rad[h]);
    }
    out(i) += sum;
  }
}

// ---------------------------------------------------------------------------------------------

BandNoise::BandNoise(double rms, double lo_hz, double hi_hz, double fs, std::mt19937_64 rng)
    : gauss_(rng) {
  assert(rms >= 0.0 && lo_hz >= 0.0 && lo_hz < hi_hz && hi_hz <= fs / 2.0);
  // 4th-order Butterworth = two biquads with Q = 1 / (2 cos(pi/8)) and 1 / (2 cos(3 pi/8)).
  const double qs[2] = {1.0 / (2.0 * std::cos(M_PI / 8.0)),
                        1.0 / (2.0 * std::cos(3.0 * M_PI / 8.0))};
  auto add = [&](double fc, bool highpass) {
    const double K = std::tan(M_PI * fc / fs);  // pre-warped analogue corner
    for (double q : qs) {
      const double norm = 1.0 / (1.0 + K / q + K * K);
      Biquad b{};
      if (highpass) {
        b.b0 = norm;
        b.b1 = -2.0 * norm;
        b.b2 = norm;
      } else {
        b.b0 = K * K * norm;
        b.b1 = 2.0 * b.b0;
        b.b2 = b.b0;
      }
      b.a1 = 2.0 * (K * K - 1.0) * norm;
      b.a2 = (1.0 - K / q + K * K) * norm;
      sections_.push_back(b);
    }
  };
  if (lo_hz > 0.0) add(lo_hz, true);
  if (hi_hz < fs / 2.0) add(hi_hz, false);

  int64_t warmup = 0;
  if (!sections_.empty()) {
    // Impulse response energy of the cascade, until the tail adds < 1e-15 of the total.
    std::vector<Biquad> probe = sections_;
    double energy = 0.0;
    constexpr int64_t kBlock = 1024;
    constexpr int64_t kMaxSamples = int64_t{1} << 26;
    for (int64_t k = 0; k < kMaxSamples; k += kBlock) {
      double block = 0.0;
      for (int64_t j = 0; j < kBlock; ++j) {
        double v = (k + j == 0) ? 1.0 : 0.0;
        for (auto& s : probe) v = s.Step(v);
        block += v * v;
      }
      energy += block;
      warmup = k + kBlock;
      if (k > 0 && block < 1e-15 * energy) break;
    }
    power_gain_ = energy;
  }
  scale_ = power_gain_ > 0.0 ? rms / std::sqrt(power_gain_) : 0.0;
  for (int64_t k = 0; k < warmup; ++k) Filter(gauss_.Next());
}

double BandNoise::Filter(double x) {
  for (auto& s : sections_) x = s.Step(x);
  return x;
}

void BandNoise::Fill(Eigen::Ref<Eigen::VectorXd> out) {
  for (Eigen::Index i = 0; i < out.size(); ++i) out(i) = scale_ * Filter(gauss_.Next());
}

// ---------------------------------------------------------------------------------------------

namespace {

// Indexed by ReferenceType.
constexpr const char* kReferenceTypeNames[] = {"none", "drive", "tachometer"};

// Indexed by TachWaveform.
constexpr const char* kTachWaveformNames[] = {"pulse", "sine"};

}  // namespace

const char* ToString(ReferenceType t) { return NameAt(kReferenceTypeNames, t, "?"); }

const char* ToString(TachWaveform w) { return w == TachWaveform::kPulse ? "pulse" : "sine"; }

bool FromString(const std::string& s, ReferenceType* t) {
  return AssignValueNamed(kReferenceTypeNames, s, t);
}

bool FromString(const std::string& s, TachWaveform* w) {
  return AssignValueNamed(kTachWaveformNames, s, w);
}

// ---------------------------------------------------------------------------------------------

DisturbanceGenerator::DisturbanceGenerator(const DisturbanceSpec& spec, int sources, double fs,
                                           std::uint64_t seed, std::int64_t first_sample)
    : fs_(fs), k_(first_sample), bias_(Eigen::RowVectorXd::Zero(sources)) {
  for (const auto& t : spec.tones) {
    assert(t.source >= 1 && t.source <= sources);
    periodic_.push_back(
        {SingleTone(FrequencyProfile::Constant(t.frequency_hz), t.amplitude, t.phase_deg),
         t.source - 1});
  }
  for (const auto& t : spec.varying_tones) {
    assert(t.source >= 1 && t.source <= sources);
    periodic_.push_back(
        {SingleTone(FrequencyProfile(t.profile), t.amplitude, t.phase_deg), t.source - 1});
  }
  for (const auto& h : spec.harmonics) {
    assert(h.source >= 1 && h.source <= sources);
    HarmonicSeries s;
    s.fundamental = ProfileOf(h.fundamental_hz, h.profile);
    s.amplitudes = h.amplitudes;
    for (double p : h.phases_deg) s.phases_rad.push_back(DegToRad(p));
    periodic_.push_back({std::move(s), h.source - 1});
  }
  for (size_t i = 0; i < spec.noise.size(); ++i) {
    const auto& n = spec.noise[i];
    assert(n.source >= 1 && n.source <= sources);
    noise_.push_back(
        {BandNoise(n.rms, n.band_lo_hz, n.band_hi_hz, fs,
                   MakeRandomStream(seed, kStreamDisturbanceNoise, static_cast<std::uint32_t>(i))),
         n.source - 1});
  }
  for (size_t j = 0; j < spec.bias.size() && j < static_cast<size_t>(sources); ++j) {
    bias_(static_cast<Eigen::Index>(j)) = spec.bias[j];
  }
}

void DisturbanceGenerator::Next(Eigen::Ref<Eigen::MatrixXd> w) {
  assert(w.cols() == bias_.size());
  const Eigen::Index rows = w.rows();
  w.rowwise() = bias_;
  for (const auto& p : periodic_) AddHarmonicSeries(p.series, fs_, k_, w.col(p.column));
  if (scratch_.size() != rows) scratch_.resize(rows);
  for (auto& n : noise_) {
    n.noise.Fill(scratch_);
    w.col(n.column) += scratch_;
  }
  k_ += rows;
}

SensorDisturbanceGenerator::SensorDisturbanceGenerator(const SensorDisturbanceSpec& spec,
                                                       int sensors, double fs,
                                                       std::int64_t first_sample)
    : fs_(fs), k_(first_sample), per_sensor_(sensors), bias_(Eigen::RowVectorXd::Zero(sensors)) {
  for (const auto& t : spec.tones) {
    assert(t.amplitude.size() == static_cast<size_t>(sensors));
    assert(t.phase_deg.size() == static_cast<size_t>(sensors));
    for (int s = 0; s < sensors; ++s) {
      if (t.amplitude[s] == 0.0) continue;
      per_sensor_[s].push_back(
          SingleTone(FrequencyProfile::Constant(t.frequency_hz), t.amplitude[s], t.phase_deg[s]));
    }
  }
  for (size_t j = 0; j < spec.bias.size() && j < static_cast<size_t>(sensors); ++j) {
    bias_(static_cast<Eigen::Index>(j)) = spec.bias[j];
  }
}

void SensorDisturbanceGenerator::Next(Eigen::Ref<Eigen::MatrixXd> out) {
  assert(out.cols() == bias_.size());
  out.rowwise() = bias_;
  for (size_t s = 0; s < per_sensor_.size(); ++s) {
    for (const auto& tone : per_sensor_[s]) {
      AddHarmonicSeries(tone, fs_, k_, out.col(static_cast<Eigen::Index>(s)));
    }
  }
  k_ += out.rows();
}

SensorNoiseGenerator::SensorNoiseGenerator(const std::vector<double>& rms, std::uint64_t seed)
    : rms_(rms) {
  for (size_t s = 0; s < rms.size(); ++s) {
    sources_.emplace_back(
        MakeRandomStream(seed, kStreamSensorNoise, static_cast<std::uint32_t>(s)));
  }
}

void SensorNoiseGenerator::Next(Eigen::Ref<Eigen::MatrixXd> out) {
  assert(out.cols() == static_cast<Eigen::Index>(rms_.size()));
  for (Eigen::Index s = 0; s < out.cols(); ++s) {
    const double r = rms_[s];
    auto& g = sources_[s];
    for (Eigen::Index i = 0; i < out.rows(); ++i) out(i, s) = r * g.Next();
  }
}

ReferenceGenerator::ReferenceGenerator(const ReferenceSpec& spec, int sources, double fs,
                                       std::int64_t first_sample)
    : spec_(spec),
      profile_(ProfileOf(spec.frequency_hz, spec.profile)),
      fs_(fs),
      k_(first_sample),
      channels_(spec.type == ReferenceType::kNone    ? 0
                : spec.type == ReferenceType::kDrive ? sources
                                                     : 1) {}

void ReferenceGenerator::Next(const Eigen::Ref<const Eigen::MatrixXd>& w,
                              Eigen::Ref<Eigen::MatrixXd> x) {
  assert(x.cols() == channels_ && x.rows() == w.rows());
  if (spec_.type == ReferenceType::kDrive) {
    x = w;
  } else if (spec_.type == ReferenceType::kTachometer) {
    const auto& points = profile_.points();
    const bool constant = points.size() == 1;
    const double f1 = points.front().f_hz;
    const double offset = spec_.phase_deg / 360.0;
    for (Eigen::Index i = 0; i < x.rows(); ++i) {
      const double k = static_cast<double>(k_ + i);
      const double c = (constant ? f1 * k / fs_ : profile_.CyclesAt(k / fs_)) + offset;
      if (spec_.waveform == TachWaveform::kPulse) {
        // The guard keeps a cycle phase that lands on the duty boundary up to rounding (as with
        // whole samples per cycle) consistently low, so every pulse has the same width.
        x(i, 0) = Frac(c) < spec_.duty - 1e-9 ? spec_.amplitude : 0.0;
      } else {
        x(i, 0) = spec_.amplitude * std::sin(kTwoPi * Frac(c));
      }
    }
  }
  k_ += x.rows();
}

}  // namespace vibiso
