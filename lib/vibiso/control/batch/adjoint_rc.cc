#include "vibiso/control/batch/adjoint_rc.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cassert>
#include <cmath>
#include <complex>
#include <iterator>
#include <limits>
#include <sstream>

#include "vibiso/core/checks.h"
#include "vibiso/core/enum_names.h"
#include "vibiso/core/error.h"
#include "vibiso/dsp/real_fft.h"

namespace vibiso {

namespace {

using Complex = std::complex<double>;

std::string Str(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

// Shapes and values of the model's taps; the first `taps` are used.
void CheckAdjointFir(const FirModel& plant, const std::string& prefix) {
  if (plant.taps.empty()) throw UsageError(prefix + ": plant model: the FIR has no taps");
  const Eigen::Index q = plant.taps[0].rows(), m = plant.taps[0].cols();
  if (q < 1 || m < 1) {
    throw InputError(prefix + ": plant model: tap 0 is " + std::to_string(q) + " x " +
                     std::to_string(m) + " (expected q >= 1 sensors by m >= 1 actuators)");
  }
  for (std::size_t j = 0; j < plant.taps.size(); ++j) {
    if (plant.taps[j].rows() != q || plant.taps[j].cols() != m) {
      throw InputError(prefix + ": plant model: tap " + std::to_string(j) + " is " +
                       ShapeText(plant.taps[j]) + ", expected " + std::to_string(q) + " x " +
                       std::to_string(m) + " as tap 0");
    }
    if (!plant.taps[j].allFinite()) {
      throw InputError(prefix + ": plant model: tap " + std::to_string(j) +
                       " has non-finite entries");
    }
  }
}

// G(k) = sum_j G_j e^{-i 2 pi k j / L} at bins k = 0 .. L/2 from one real FFT of the taps folded
// modulo L (exact for any J: e^{-i 2 pi k j / L} has period L in j). Column a q + i of the
// result holds G(i, a) over the bins.
Eigen::MatrixXcd BinResponses(const FirModel& plant, int taps, int L) {
  const Eigen::Index q = plant.taps[0].rows(), m = plant.taps[0].cols();
  Eigen::MatrixXd folded = Eigen::MatrixXd::Zero(L, q * m);
  for (int j = 0; j < taps; ++j) {
    const Eigen::MatrixXd& g = plant.taps[j];
    for (Eigen::Index a = 0; a < m; ++a) {
      for (Eigen::Index i = 0; i < q; ++i) folded(j % L, a * q + i) += g(i, a);
    }
  }
  RealFft fft(L, static_cast<int>(q * m));
  Eigen::MatrixXcd response(fft.bins(), q * m);
  fft.Forward(folded, response);
  return response;
}

Eigen::MatrixXcd BinMatrix(const Eigen::MatrixXcd& response, int k, Eigen::Index q,
                           Eigen::Index m) {
  Eigen::MatrixXcd g(q, m);
  for (Eigen::Index a = 0; a < m; ++a) {
    for (Eigen::Index i = 0; i < q; ++i) g(i, a) = response(k, a * q + i);
  }
  return g;
}

// Indexed by AdjointForm.
constexpr const char* kAdjointFormNames[] = {"causal", "batch"};
static_assert(std::size(kAdjointFormNames) == EnumCount<AdjointForm>::value);

}  // namespace

std::string ToString(AdjointForm form) { return NameAt(kAdjointFormNames, form, "causal"); }

AdjointForm AdjointFormFromString(const std::string& name, const std::string& what) {
  if (const auto form = ValueNamed<AdjointForm>(kAdjointFormNames, name)) return *form;
  throw UsageError(what + ": unknown adjoint form '" + name + "' (expected causal or batch)");
}

bool AdjointRcOptions::IsValid(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why != nullptr) *why = "adjoint." + m;
    return false;
  };
  if (period < 2) {
    return fail("period: expected N >= 2 samples, got " + std::to_string(period));
  }
  if (!(gain > 0.0) || !std::isfinite(gain)) {
    return fail("gain: expected a finite b > 0, got " + Str(gain));
  }
  if (taps < 0 || taps > period) {
    return fail("taps: expected 0 (automatic) or 1 <= J <= N = " + std::to_string(period) +
                " (the law is causal only for J <= N), got " + std::to_string(taps));
  }
  return true;
}

Proposition1Check CheckProposition1(const FirModel& plant, double gain, int grid) {
  CheckAdjointFir(plant, "adjoint");
  if (!(gain > 0.0) || !std::isfinite(gain)) {
    throw UsageError("adjoint.gain: expected a finite b > 0, got " + Str(gain));
  }
  if (grid < 2) {
    throw UsageError("adjoint: Proposition 1 grid: expected >= 2 frequencies, got " +
                     std::to_string(grid));
  }
  if (!(plant.dt > 0.0) || !std::isfinite(plant.dt)) {
    throw InputError("adjoint: plant model: expected a sample time dt > 0 s, got " + Str(plant.dt));
  }
  const Eigen::Index q = plant.taps[0].rows(), m = plant.taps[0].cols();
  const int L = 2 * (grid - 1);  // bins k = 0 .. grid - 1 are f = k fs / L on [0, fs / 2]
  const Eigen::MatrixXcd response = BinResponses(plant, static_cast<int>(plant.length()), L);
  Proposition1Check check;
  check.gain = gain;
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXcd> eig(q);
  for (int k = 0; k < grid; ++k) {
    const Eigen::MatrixXcd g = BinMatrix(response, k, q, m);
    eig.compute(g * g.adjoint(), Eigen::EigenvaluesOnly);
    // G G^H is Hermitian, so sigma_max(I - b G G^H) = max_i |1 - b lambda_i|; a q > m plant has
    // lambda = 0 (norm 1) at every frequency.
    const double lmin = std::max(0.0, eig.eigenvalues()(0));
    const double lmax = std::max(0.0, eig.eigenvalues()(q - 1));
    const double norm = std::max(std::abs(1.0 - gain * lmin), std::abs(1.0 - gain * lmax));
    if (norm > check.sup_norm || k == 0) {
      check.sup_norm = norm;
      check.worst_frequency_hz = k / (L * plant.dt);
    }
    check.sup_gain_squared = std::max(check.sup_gain_squared, lmax);
  }
  check.gain_bound = check.sup_gain_squared > 0.0 ? 1.0 / check.sup_gain_squared
                                                  : std::numeric_limits<double>::infinity();
  check.satisfied = check.sup_norm < 1.0;
  return check;
}

AdjointConvergencePrediction PredictAdjointConvergence(const FirModel& plant, double gain,
                                                       double frequency_hz) {
  CheckAdjointFir(plant, "adjoint");
  if (!(gain > 0.0) || !std::isfinite(gain)) {
    throw UsageError("adjoint.gain: expected a finite b > 0, got " + Str(gain));
  }
  if (!(plant.dt > 0.0)) {
    throw InputError("adjoint: plant model: expected a sample time dt > 0 s, got " + Str(plant.dt));
  }
  if (!(frequency_hz >= 0.0 && frequency_hz <= 0.5 / plant.dt)) {
    throw UsageError("adjoint: prediction frequency: expected 0 <= f <= fs / 2 = " +
                     Str(0.5 / plant.dt) + " Hz, got " + Str(frequency_hz));
  }
  const Eigen::MatrixXcd g = FirFrequencyResponse(plant, frequency_hz);
  AdjointConvergencePrediction p;
  p.frequency_hz = frequency_hz;
  p.iteration = AnalyseIteration(g, gain * g.adjoint());
  // G L = b G G^H: its eigenvalues are b lambda_i, real and >= 0 up to rounding.
  p.plant_eigenvalues = p.iteration.gain_eigenvalues.real() / gain;
  return p;
}

AdjointEq20Poles AdjointClosedLoopPolesEq20(const Eigen::Ref<const Eigen::VectorXd>& eigenvalues,
                                            double gain, int period, double harmonic_angle_rad) {
  if (!(gain > 0.0) || !std::isfinite(gain)) {
    throw UsageError("adjoint eq. (20): gain: expected a finite b > 0, got " + Str(gain));
  }
  if (period < 1) {
    throw UsageError("adjoint eq. (20): period: expected N >= 1 samples, got " +
                     std::to_string(period));
  }
  if (!std::isfinite(harmonic_angle_rad)) {
    throw UsageError("adjoint eq. (20): harmonic angle: expected a finite n w_0 in rad");
  }
  for (Eigen::Index i = 0; i < eigenvalues.size(); ++i) {
    if (!(eigenvalues(i) >= 0.0) || !std::isfinite(eigenvalues(i))) {
      throw UsageError("adjoint eq. (20): eigenvalue " + std::to_string(i + 1) +
                       ": expected a finite lambda >= 0, got " + Str(eigenvalues(i)));
    }
  }
  const double g_n = -1.0 / period;
  const Complex harmonic = std::polar(1.0, harmonic_angle_rad);
  AdjointEq20Poles poles;
  poles.first_order.resize(eigenvalues.size());
  poles.exact_static_modulus.resize(eigenvalues.size());
  for (Eigen::Index i = 0; i < eigenvalues.size(); ++i) {
    poles.first_order(i) = harmonic * (1.0 + gain * g_n * eigenvalues(i));
    poles.exact_static_modulus(i) = std::pow(std::abs(1.0 - gain * eigenvalues(i)), 1.0 / period);
  }
  return poles;
}

struct AdjointRepetitiveController::State {
  int N = 0, J = 0;
  Eigen::Index q = 0, m = 0;
  double fs = 0.0, b = 0.0;
  AdjointForm form = AdjointForm::kCausal;
  bool frozen = false;
  long long k = 0;        // samples observed
  long long updates = 0;  // batch updates done
  bool finite = true;
  std::string why;
  Proposition1Check prop1;

  // kCausal. bW = b [G_0^T G_1^T ... G_{J-1}^T] (m x q J), so that the sum of the law is one
  // matrix-vector product with the J error samples y(t - N .. t - N + J - 1) stacked; y_ring
  // (q x 2 N) holds every y(s) at columns s mod N and s mod N + N, so that window is always the
  // contiguous columns t mod N .. t mod N + J - 1. u_ring (m x N): column t mod N holds u(t - N)
  // until Command(t) overwrites it.
  Eigen::MatrixXd bW, y_ring, u_ring;

  // kBatch. The period's command u_period (N x m) and error y_period (N x q); bGH[k] = b G(k)^H
  // (m x q) at the N / 2 + 1 DFT bins of the period; FFT workspaces.
  Eigen::MatrixXd u_period, y_period, du;
  std::vector<Eigen::MatrixXcd> bGH;
  Eigen::MatrixXcd Y, dU;
  std::unique_ptr<RealFft> fft_y, fft_u;

  void MarkNonFinite(const std::string& what) {
    if (!finite) return;
    finite = false;
    why = "adjoint: " + what + " is no longer finite (sample " + std::to_string(k) +
          ", repetition " + std::to_string(k / N) + ")";
  }
};

AdjointRepetitiveController::AdjointRepetitiveController(const FirModel& plant, double fs,
                                                         const AdjointRcOptions& options)
    : s_(std::make_unique<State>()) {
  std::string why;
  if (!options.IsValid(&why)) throw UsageError(why);
  if (!(fs > 0.0) || !std::isfinite(fs)) {
    throw UsageError("adjoint: sample rate: expected fs > 0 Hz, got " + Str(fs));
  }
  CheckAdjointFir(plant, "adjoint");
  if (plant.dt < 0.0 || (plant.dt > 0.0 && std::abs(plant.dt * fs - 1.0) > 1e-6)) {
    throw InputError("adjoint: plant model: sampled at " + Str(1.0 / plant.dt) +
                     " Hz (dt = " + Str(plant.dt) + " s), but the loop runs at " + Str(fs) + " Hz");
  }
  State& s = *s_;
  s.N = options.period;
  if (options.taps > plant.length()) {
    throw UsageError("adjoint.taps: expected at most the model's " +
                     std::to_string(plant.length()) + " taps, got " + std::to_string(options.taps));
  }
  s.J = options.taps > 0 ? options.taps
                         : static_cast<int>(std::min<Eigen::Index>(plant.length(), s.N));
  s.q = plant.taps[0].rows();
  s.m = plant.taps[0].cols();
  s.fs = fs;
  s.b = options.gain;
  s.form = options.form;
  {
    FirModel used = plant;
    used.taps.resize(s.J);
    used.dt = 1.0 / fs;
    s.prop1 = CheckProposition1(used, s.b);
  }
  const int N = s.N, J = s.J;
  const Eigen::Index q = s.q, m = s.m;
  if (s.form == AdjointForm::kCausal) {
    s.bW.resize(m, q * J);
    for (int i = 0; i < J; ++i) s.bW.middleCols(i * q, q) = s.b * plant.taps[i].transpose();
    s.y_ring = Eigen::MatrixXd::Zero(q, 2 * N);
    s.u_ring = Eigen::MatrixXd::Zero(m, N);
  } else {
    s.u_period = Eigen::MatrixXd::Zero(N, m);
    s.y_period = Eigen::MatrixXd::Zero(N, q);
    s.du = Eigen::MatrixXd::Zero(N, m);
    const Eigen::MatrixXcd response = BinResponses(plant, J, N);
    const int bins = N / 2 + 1;
    s.bGH.resize(bins);
    for (int k = 0; k < bins; ++k) s.bGH[k] = s.b * BinMatrix(response, k, q, m).adjoint();
    s.Y = Eigen::MatrixXcd::Zero(bins, q);
    s.dU = Eigen::MatrixXcd::Zero(bins, m);
    s.fft_y = std::make_unique<RealFft>(N, static_cast<int>(q));
    s.fft_u = std::make_unique<RealFft>(N, static_cast<int>(m));
  }
}

AdjointRepetitiveController::~AdjointRepetitiveController() = default;

Eigen::Index AdjointRepetitiveController::actuators() const { return s_->m; }
Eigen::Index AdjointRepetitiveController::sensors() const { return s_->q; }
int AdjointRepetitiveController::taps() const { return s_->J; }
int AdjointRepetitiveController::period() const { return s_->N; }
Eigen::Index AdjointRepetitiveController::RepetitionSamples() const { return s_->N; }

void AdjointRepetitiveController::Command(const Eigen::Ref<const Eigen::VectorXd>& x,
                                          Eigen::Ref<Eigen::VectorXd> u) {
  (void)x;
  State& s = *s_;
  assert(u.size() == s.m);
  const Eigen::Index idx = static_cast<Eigen::Index>(s.k % s.N);
  if (s.form == AdjointForm::kCausal) {
    u = s.u_ring.col(idx);  // u(t - N)
    if (!s.frozen) {
      const Eigen::Map<const Eigen::VectorXd> window(s.y_ring.data() + idx * s.q, s.q * s.J);
      u.noalias() -= s.bW * window;
    }
    s.u_ring.col(idx) = u;
  } else {
    u = s.u_period.row(idx).transpose();
  }
  if (!u.allFinite()) s.MarkNonFinite("the command u");
}

void AdjointRepetitiveController::Observe(const Eigen::Ref<const Eigen::VectorXd>& y,
                                          const Eigen::Ref<const Eigen::VectorXd>& u_applied) {
  State& s = *s_;
  assert(y.size() == s.q && u_applied.size() == s.m);
  const Eigen::Index idx = static_cast<Eigen::Index>(s.k % s.N);
  if (!y.allFinite()) s.MarkNonFinite("the sensor signal y");
  // The memory u(t - N) of the internal model is the command as applied, so that a saturated
  // actuator does not wind the stored period up beyond what the plant received.
  if (s.form == AdjointForm::kCausal) {
    s.y_ring.col(idx) = y;
    s.y_ring.col(idx + s.N) = y;
    s.u_ring.col(idx) = u_applied;
    ++s.k;
  } else {
    s.y_period.row(idx) = y.transpose();
    s.u_period.row(idx) = u_applied.transpose();
    ++s.k;
    if (idx == s.N - 1 && !s.frozen) UpdateBatch(s.y_period);
  }
}

void AdjointRepetitiveController::UpdateBatch(const Eigen::Ref<const Eigen::MatrixXd>& y_period) {
  State& s = *s_;
  if (s.form != AdjointForm::kBatch) {
    throw UsageError("adjoint.form: UpdateBatch needs the batch form, this controller is causal");
  }
  if (y_period.rows() != s.N || y_period.cols() != s.q) {
    throw InputError("adjoint: UpdateBatch: expected one period of y, " + std::to_string(s.N) +
                     " x " + std::to_string(s.q) + ", got " + ShapeText(y_period));
  }
  // U_p(k) = U_{p-1}(k) - b G(k)^H Y_{p-1}(k): the circular correlation sum_i G_i^T y(tau + i)
  // over the period, bin by bin.
  s.fft_y->Forward(y_period, s.Y);
  const int bins = static_cast<int>(s.bGH.size());
  for (int k = 0; k < bins; ++k) {
    const Eigen::MatrixXcd& h = s.bGH[k];
    for (Eigen::Index a = 0; a < s.m; ++a) {
      Complex acc = 0.0;
      for (Eigen::Index i = 0; i < s.q; ++i) acc += h(a, i) * s.Y(k, i);
      s.dU(k, a) = acc;
    }
  }
  s.fft_u->Inverse(s.dU, s.du);
  s.u_period -= s.du;
  ++s.updates;
  if (!s.u_period.allFinite()) s.MarkNonFinite("the period's command u");
}

void AdjointRepetitiveController::Freeze(bool frozen) { s_->frozen = frozen; }

Eigen::Index AdjointRepetitiveController::CoefficientCount() const { return s_->m; }

void AdjointRepetitiveController::Coefficients(Eigen::Ref<Eigen::VectorXd> out) const {
  const State& s = *s_;
  assert(out.size() == s.m);
  const double scale = 1.0 / std::sqrt(static_cast<double>(s.N));
  if (s.form == AdjointForm::kCausal) {
    out = s.u_ring.rowwise().norm().transpose() * scale;
  } else {
    out = s.u_period.colwise().norm().transpose() * scale;
  }
}

std::vector<std::string> AdjointRepetitiveController::TrackedNames() const {
  return {"repetition"};
}

void AdjointRepetitiveController::Tracked(Eigen::Ref<Eigen::VectorXd> out) const {
  out(0) = static_cast<double>(s_->k / s_->N);
}

bool AdjointRepetitiveController::Healthy(std::string* why) const {
  if (!s_->finite && why != nullptr) *why = s_->why;
  return s_->finite;
}

std::string AdjointRepetitiveController::Describe() const {
  const State& s = *s_;
  std::ostringstream o;
  o << "adjoint repetitive control (Hatonen et al. 2007, eq. 6), " << ToString(s.form)
    << " form: q = " << s.q << " sensors, m = " << s.m << " actuators, period N = " << s.N
    << " samples (" << s.N / s.fs << " s), J = " << s.J << " plant taps\n";
  o << "  gain b = " << s.b
    << "; Proposition 1 (eq. 8): sup_w sigma_max(I - b G G^H) = " << s.prop1.sup_norm << " at "
    << s.prop1.worst_frequency_hz << " Hz (" << (s.prop1.satisfied ? "satisfied" : "NOT satisfied")
    << "), sufficient bound "
    << "b < 1 / sup_w sigma_max(G)^2 = " << s.prop1.gain_bound << "\n";
  if (s.form == AdjointForm::kCausal) {
    o << "  cost: " << static_cast<long long>(s.J) * s.m * s.q
      << " multiply-adds per sample (J m q)";
  } else {
    o << "  cost: one update per period (" << s.updates
      << " so far): FFTs of length N over q + m channels and " << s.bGH.size()
      << " bin products b G(k)^H Y(k)";
  }
  return o.str();
}

}  // namespace vibiso
