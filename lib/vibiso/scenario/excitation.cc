#include "vibiso/scenario/excitation.h"

#include <algorithm>
#include <cassert>
#include <cmath>

#include "vibiso/core/enum_names.h"

namespace vibiso {
namespace {

constexpr double kExcitationTwoPi = 2.0 * M_PI;

// Feedback stages (1-based) of a primitive polynomial per register length; the test suite checks
// that each gives period 2^n - 1.
std::uint32_t TapsFor(int order) {
  static const std::vector<std::vector<int>> kTaps = {
      {},
      {},
      {2, 1},
      {3, 2},
      {4, 3},
      {5, 3},
      {6, 5},
      {7, 6},
      {8, 6, 5, 4},
      {9, 5},
      {10, 7},
      {11, 9},
      {12, 6, 4, 1},
      {13, 4, 3, 1},
      {14, 5, 3, 1},
      {15, 14},
      {16, 15, 13, 4},
      {17, 14},
      {18, 11},
      {19, 6, 2, 1},
      {20, 17},
      {21, 19},
      {22, 21},
      {23, 18},
      {24, 23, 22, 17},
  };
  std::uint32_t mask = 0;
  for (int s : kTaps[order]) mask |= std::uint32_t{1} << (s - 1);
  return mask;
}

int Parity(std::uint32_t v) {
  v ^= v >> 16;
  v ^= v >> 8;
  v ^= v >> 4;
  v ^= v >> 2;
  v ^= v >> 1;
  return static_cast<int>(v & 1u);
}

double ExcitationFrac(double x) { return x - std::floor(x); }

// Indexed by ExcitationType.
constexpr const char* kExcitationTypeNames[] = {"none", "white", "prbs", "multisine", "chirp"};

// Indexed by ChirpSweep.
constexpr const char* kChirpSweepNames[] = {"linear", "log"};

}  // namespace

const char* ToString(ExcitationType t) { return NameAt(kExcitationTypeNames, t, "?"); }

const char* ToString(ChirpSweep s) { return s == ChirpSweep::kLinear ? "linear" : "log"; }

bool FromString(const std::string& s, ExcitationType* t) {
  return AssignValueNamed(kExcitationTypeNames, s, t);
}

bool FromString(const std::string& s, ChirpSweep* c) {
  return AssignValueNamed(kChirpSweepNames, s, c);
}

MaximumLengthLfsr::MaximumLengthLfsr(int order)
    : order_(order), taps_(TapsFor(order)), state_((std::uint32_t{1} << order) - 1) {
  assert(order >= kMinOrder && order <= kMaxOrder);
}

int MaximumLengthLfsr::NextBit() {
  const int out = static_cast<int>((state_ >> (order_ - 1)) & 1u);
  const std::uint32_t feedback = static_cast<std::uint32_t>(Parity(state_ & taps_));
  state_ = ((state_ << 1) | feedback) & ((std::uint32_t{1} << order_) - 1);
  return out;
}

std::vector<std::int64_t> MultisineLines(std::int64_t period_samples, double fs, double lo_hz,
                                         double hi_hz, int actuators, int index) {
  assert(actuators >= 1 && index >= 0 && index < actuators);
  std::vector<std::int64_t> all;
  const double df = fs / static_cast<double>(period_samples);
  for (std::int64_t k = 1; 2 * k < period_samples; ++k) {
    const double f = static_cast<double>(k) * df;
    if (f >= lo_hz && f <= hi_hz) all.push_back(k);
  }
  std::vector<std::int64_t> mine;
  for (size_t i = static_cast<size_t>(index); i < all.size(); i += static_cast<size_t>(actuators)) {
    mine.push_back(all[i]);
  }
  return mine;
}

Eigen::VectorXd SchroederMultisine(std::int64_t period_samples,
                                   const std::vector<std::int64_t>& lines, double rms) {
  const std::int64_t N = period_samples;
  Eigen::VectorXd u = Eigen::VectorXd::Zero(N);
  const size_t K = lines.size();
  if (K == 0 || rms == 0.0) return u;
  const double A = rms * std::sqrt(2.0 / static_cast<double>(K));
  // cos(2 pi k n / N + phi) from a table of cos/sin(2 pi j / N): index (k n) mod N is exact.
  Eigen::VectorXd c(N), s(N);
  for (std::int64_t j = 0; j < N; ++j) {
    const double a = kExcitationTwoPi * static_cast<double>(j) / static_cast<double>(N);
    c(j) = std::cos(a);
    s(j) = std::sin(a);
  }
  for (size_t i = 0; i < K; ++i) {
    const double idx = static_cast<double>(i + 1);
    const double phi = -M_PI * idx * (idx - 1.0) / static_cast<double>(K);
    const double cp = A * std::cos(phi), sp = A * std::sin(phi);
    const std::int64_t k = lines[i];
    std::int64_t j = 0;
    for (std::int64_t n = 0; n < N; ++n) {
      u(n) += cp * c(j) - sp * s(j);
      j += k;
      if (j >= N) j -= N;
    }
  }
  return u;
}

double ChirpCycles(double tau, double f0, double f1, double T, ChirpSweep sweep) {
  if (sweep == ChirpSweep::kLinear) return f0 * tau + (f1 - f0) * tau * tau / (2.0 * T);
  const double lr = std::log(f1 / f0);
  return f0 * T * std::expm1(lr * tau / T) / lr;
}

double ChirpFrequency(double tau, double f0, double f1, double T, ChirpSweep sweep) {
  if (sweep == ChirpSweep::kLinear) return f0 + (f1 - f0) * tau / T;
  return f0 * std::pow(f1 / f0, tau / T);
}

double ExcitationPeak(const ExcitationSpec& spec, double fs) {
  switch (spec.type) {
    case ExcitationType::kNone:
      return 0.0;
    case ExcitationType::kWhite:
      return 4.0 * spec.rms;
    case ExcitationType::kPrbs:
    case ExcitationType::kChirp:
      return spec.amplitude;
    case ExcitationType::kMultisine: {
      double peak = 0.0;
      const int m = static_cast<int>(spec.actuators.size());
      for (int j = 0; j < m; ++j) {
        const auto lines =
            MultisineLines(spec.period_samples, fs, spec.band_lo_hz, spec.band_hi_hz, m, j);
        peak = std::max(
            peak, SchroederMultisine(spec.period_samples, lines, spec.rms).cwiseAbs().maxCoeff());
      }
      return peak;
    }
  }
  return 0.0;
}

ExcitationGenerator::ExcitationGenerator(const ExcitationSpec& spec, int actuators, double fs,
                                         double actuator_limit, std::uint64_t seed)
    : spec_(spec), m_(actuators), fs_(fs), limit_(actuator_limit) {
  const int e = static_cast<int>(spec.actuators.size());
  for (int a : spec.actuators) {
    (void)a;
    assert(a >= 1 && a <= actuators);
  }
  switch (spec.type) {
    case ExcitationType::kNone:
      break;
    case ExcitationType::kWhite:
      for (int j = 0; j < e; ++j) {
        white_.emplace_back(MakeRandomStream(seed, kStreamExcitation,
                                             static_cast<std::uint32_t>(spec.actuators[j] - 1)));
      }
      break;
    case ExcitationType::kPrbs: {
      const std::int64_t shift = MaximumLengthLfsr::Period(spec.prbs_order) / std::max(e, 1);
      for (int j = 0; j < e; ++j) {
        MaximumLengthLfsr l(spec.prbs_order);
        for (std::int64_t s = 0; s < j * shift; ++s) l.NextBit();
        lfsr_.push_back(l);
      }
      bit_value_.assign(e, 0.0);
      break;
    }
    case ExcitationType::kMultisine:
      period_.resize(spec.period_samples, e);
      for (int j = 0; j < e; ++j) {
        period_.col(j) = SchroederMultisine(
            spec.period_samples,
            MultisineLines(spec.period_samples, fs, spec.band_lo_hz, spec.band_hi_hz, e, j),
            spec.rms);
      }
      break;
    case ExcitationType::kChirp:
      chirp_period_ = std::max<std::int64_t>(1, std::llround(spec.period_s * fs));
      break;
  }
}

void ExcitationGenerator::Next(Eigen::Ref<Eigen::MatrixXd> u) {
  assert(u.cols() == m_);
  u.setZero();
  const Eigen::Index rows = u.rows();
  const int e = static_cast<int>(spec_.actuators.size());
  for (int j = 0; j < e && spec_.type != ExcitationType::kNone; ++j) {
    auto col = u.col(spec_.actuators[j] - 1);
    switch (spec_.type) {
      case ExcitationType::kNone:
        break;
      case ExcitationType::kWhite:
        for (Eigen::Index i = 0; i < rows; ++i) col(i) = spec_.rms * white_[j].Next();
        break;
      case ExcitationType::kPrbs: {
        const std::int64_t D = spec_.prbs_clock_divider;
        for (Eigen::Index i = 0; i < rows; ++i) {
          if ((k_ + i) % D == 0) {
            bit_value_[j] = lfsr_[j].NextBit() ? spec_.amplitude : -spec_.amplitude;
          }
          col(i) = bit_value_[j];
        }
        break;
      }
      case ExcitationType::kMultisine: {
        const std::int64_t N = spec_.period_samples;
        std::int64_t n = k_ % N;
        for (Eigen::Index i = 0; i < rows; ++i) {
          col(i) = period_(n, j);
          if (++n == N) n = 0;
        }
        break;
      }
      case ExcitationType::kChirp: {
        const std::int64_t P = chirp_period_;
        const std::int64_t delay = j * P / e;
        const double T = static_cast<double>(P) / fs_;
        for (Eigen::Index i = 0; i < rows; ++i) {
          // Actuator j runs the sweep delayed by j/e of a period; before its first start it
          // wraps round to the end of the previous sweep, so every actuator is busy from t = 0.
          std::int64_t n = (k_ + i + P - delay) % P;
          const double tau = static_cast<double>(n) / fs_;
          const double c = ChirpCycles(tau, spec_.band_lo_hz, spec_.band_hi_hz, T, spec_.sweep);
          col(i) = spec_.amplitude * std::sin(kExcitationTwoPi * ExcitationFrac(c));
        }
        break;
      }
    }
  }
  if (limit_ > 0.0) u = u.cwiseMax(-limit_).cwiseMin(limit_);
  k_ += rows;
}

}  // namespace vibiso
