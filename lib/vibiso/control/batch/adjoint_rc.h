// Adjoint MIMO repetitive control (Hätönen, Zhang, Daley & Owens 2007, eqs. 6-20) on the
// FeedforwardController interface.
//
// Plant model: the FIR G(q) = sum_{i=0..J-1} G_i q^-i (G_i q x m Markov parameters, e.g. from the
// FRF-derived FIR of `vibiso identify --method frf`, or from a state-space model), J <= N.
// With the error e = -y (disturbance rejection, r = 0: the sensors are the errors) and the
// period N (samples, a multiple of the disturbance's period):
//
//   kCausal (the paper's eq. 6, implemented causally as in the paper):
//     u(t) = u(t - N) - b sum_{i=0..J-1} G_i^T y(t - N + i)
//   i <= J - 1 <= N - 1, so the newest sample used is y(t - 1): the law needs only the past.
//   Cost per sample: J m q multiply-adds as one matrix-vector product over a contiguous window
//   of a doubled ring buffer (no allocation). Measured (Release, one core of the shared 2-core
//   machine): ~3.5e9 multiply-adds/s, e.g. 24 us per sample for q = m = 6, J = 2400.
//
//   kBatch (the same law, updated once per period from the whole previous period):
//     u_p(tau) = u_{p-1}(tau) - b sum_i G_i^T y_{p-1}((tau + i) mod N),   tau = 0 .. N-1
//   computed with FFTs (dsp/real_fft.h, plans made once): U_p(k) = U_{p-1}(k) - b G(k)^H
//   Y_{p-1}(k) at every DFT bin k of the period (G(k) the N-point DFT of the J taps). For a
//   periodic steady state it equals kCausal. When the plant's output over each period is its
//   periodic steady state (y_p = d + G (circular) u_p: a per-repetition replay, or a plant that
//   settles quickly) the error phasors obey E_p(k) = (I - b G(k) G(k)^H) E_{p-1}(k) exactly, so
//   the coordinate of E along eigenvector i of G G^H contracts by exactly |1 - b lambda_i| per
//   period (eq. 9). In a per-sample loop the update's step at the period boundary adds a
//   transient of J - 1 samples to the next period, so that holds only approximately there.
//   Cost: ~0.2 us per sample amortised for q = m = 6, N = 2400 (measured as above).
//   kCausal's closed-loop poles satisfy z^N = 1 - b lambda_i(G(z) G(1/z)^T) (eq. 17): the same
//   contraction to first order in b (eq. 20).
//
// Internal model memory u(t - N) is the command as applied (Observe's u_applied), so a saturated
// actuator does not wind the stored period up beyond what the plant received.
//
// Proposition 1: sup_w sigma_max(I - b G(e^{iw}) G(e^{iw})^H) < 1 implies e -> 0 (eq. 8); it
// holds for 0 < b < 1 / sup_w sigma_max(G(e^{iw}))^2 (the sufficient bound below it) provided
// G(e^{iw}) has full row rank at every w (G G^H > 0). G G^H being Hermitian, sigma_max(I - b G
// G^H) = max_i |1 - b lambda_i|, so eq. (8) fails (norm 1) wherever G G^H is singular: at 0 Hz
// for accelerometers, at every w when q > m. The error at such frequencies is then not reduced,
// but it does not grow either; the practical stability condition is 0 < b lambda_max < 2.
// Convergence speed (eq. 20): at a harmonic w_n the per-direction closed-loop poles satisfy
// z^N = 1 - b lambda_i(G G^H) to first order, so direction i (eigenvector of G G^H) contracts by
// |1 - b lambda_i| per period: learning_gain.h's AnalyseIteration(G, b G^H) gives it with the
// repetitions to -20 and -40 dB.
//
// Coefficients(): the current period's command u(t - N + 1 .. t) is too long to snapshot; the
// coefficients are the N-sample command buffer's RMS per actuator (m). Tracked(): "repetition",
// the number of whole periods observed. Healthy() is false once a command or sensor value was
// not finite (a sticky flag, O(1) to read).
#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "vibiso/control/batch/learning_gain.h"
#include "vibiso/control/controller.h"
#include "vibiso/core/fields.h"
#include "vibiso/dsp/fir.h"

namespace vibiso {

enum class AdjointForm { kCausal, kBatch };
std::string ToString(AdjointForm form);  // "causal", "batch"
AdjointForm AdjointFormFromString(const std::string& name, const std::string& what);
template <>
struct EnumCount<AdjointForm> : std::integral_constant<int, 2> {};

struct AdjointRcOptions {
  int period = 0;     // N samples, >= 2
  double gain = 0.0;  // b, > 0, (input unit / sensor unit)^2 (the unit of 1 / |G|^2)
  int taps = 0;       // J used, 1 <= J <= N; 0 = min(model taps, N)
  AdjointForm form = AdjointForm::kCausal;

  bool IsValid(std::string* why) const;  // messages "adjoint.<option>"

  // The field list (core/fields.h): vibiso.ff attributes (group /adjoint), JSON.
  template <typename Archive>
  void Serialize(Archive* a) {
    a->Visit("period", &period, {"samples", "N, the disturbance period", AtLeast(2)});
    a->Visit("gain", &gain, {"(input/sensor unit)^2", "b of eq. (6)", Above(0)});
    a->Visit("taps", &taps, {"samples", "J used; 0 = min(model taps, N)", AtLeast(0)});
    a->Visit("form", &form, {"", "causal or batch"});
  }
};

struct Proposition1Check {
  double gain = 0.0;                // b
  double sup_norm = 0.0;            // sup_w sigma_max(I - b G G^H) over the grid
  double worst_frequency_hz = 0.0;  // where the sup is reached
  double sup_gain_squared = 0.0;    // sup_w sigma_max(G)^2
  double gain_bound = 0.0;          // 1 / sup_gain_squared: b below it satisfies eq. (8)
  bool satisfied = false;           // sup_norm < 1

  // The field list (core/fields.h): vibiso.ff group /adjoint/proposition1.
  template <typename Archive>
  void Serialize(Archive* a) {
    a->Visit("gain", &gain, {"(input/sensor unit)^2", "b", Above(0)});
    a->Visit("sup_norm", &sup_norm, {"", "sup_w sigma_max(I - b G G^H)", AtLeast(0)});
    a->Visit("worst_frequency_hz", &worst_frequency_hz,
             {"Hz", "where the sup is reached", AtLeast(0)});
    a->Visit("sup_gain_squared", &sup_gain_squared,
             {"(sensor/input unit)^2", "sup_w sigma_max(G)^2", AtLeast(0)});
    a->Visit("gain_bound", &gain_bound,
             {"(input/sensor unit)^2", "1 / sup_gain_squared", AtLeastOrInfinite(0)});
    a->Visit("satisfied", &satisfied, {"", "sup_norm < 1"});
  }
};
// Evaluates eq. (8) for the FIR (all its taps) on `grid` (>= 2) frequencies uniform on
// [0, fs / 2], f_k = k fs / (2 (grid - 1)), from its frequency response (one real FFT of length
// 2 (grid - 1) of the taps folded to that length: exact at the grid frequencies for any J).
// UsageError for b <= 0 or grid < 2 or a model without taps; InputError for dt <= 0 or
// inconsistent / non-finite taps.
Proposition1Check CheckProposition1(const FirModel& plant, double gain, int grid = 2049);

// The predicted convergence of the adjoint law at one frequency (eq. 20 to first order; exact
// per period for kBatch on a periodic steady state): iteration = AnalyseIteration(G, b G^H)
// with G = FirFrequencyResponse(plant, f), so iteration.contraction(i) = |1 - b lambda_i| and
// iteration.repetitions_to_20db the periods to -20 dB along direction i.
struct AdjointConvergencePrediction {
  double frequency_hz = 0.0;
  // q, lambda_i(G G^H) in the order of iteration.eigenvalues (slowest direction first; sort
  // descending for the paper's Table 1), sensor unit^2 per actuator unit^2.
  Eigen::VectorXd plant_eigenvalues;
  IterationAnalysis iteration;
};
// 0 <= f <= fs / 2 (UsageError otherwise, or for b <= 0); InputError as CheckProposition1.
AdjointConvergencePrediction PredictAdjointConvergence(const FirModel& plant, double gain,
                                                       double frequency_hz);

// Eq. (20): the closed-loop pole of direction i near the harmonic e^{j theta} (theta = n w_0 =
// 2 pi f / fs, rad), to first order in b:
//   z_i = e^{j theta} [1 + b g_n lambda_i(G G*)],   g_n = -1 / N.
// g_n follows from the paper's eqs. (11)-(13): the loop gain L(q) = b G G^T / (q^N - 1) has at
// q = e^{j theta} (a root of q^N = 1) the residue b G G* / (N q^{N-1}) = b e^{j theta} G G* / N,
// which eq. (13) writes -b g_n e^{j theta} G G*; eq. (14)'s printed product is that 1 / N in
// another form. For a static plant (J = 1 tap) the poles are exact roots of z^N = 1 - b lambda_i,
// so the one near e^{j theta} has modulus |1 - b lambda_i|^{1/N}: eq. (20) is its first-order
// expansion, valid for b lambda_i << 1 (it puts z_i at 0 for b lambda_i = N, where the exact pole
// has modulus (N - 1)^{1/N} > 1). The paper's section 4 (b = 0.2963 puts z_1 = 0 for
// lambda_1 = 607.455) is this with N = b lambda_1 = 180 (tests/control/batch/adjoint_rc_test.cc).
struct AdjointEq20Poles {
  Eigen::VectorXcd first_order;          // z_i of eq. (20), in the order of the eigenvalues given
  Eigen::VectorXd exact_static_modulus;  // |1 - b lambda_i|^{1/N}: the static plant's exact |z_i|
};
// eigenvalues: lambda_i >= 0 (any order, sensor unit^2 per actuator unit^2); gain b > 0; period
// N >= 1; harmonic_angle_rad theta, finite. UsageError naming the argument otherwise.
AdjointEq20Poles AdjointClosedLoopPolesEq20(const Eigen::Ref<const Eigen::VectorXd>& eigenvalues,
                                            double gain, int period, double harmonic_angle_rad);

class AdjointRepetitiveController : public FeedforwardController {
 public:
  // plant.taps[0..J-1] (q x m each), fs = 1 / dt (dt = 0: unknown, taken as 1 / fs). Throws
  // UsageError for bad options (options.taps above the model's length included) or an empty
  // model, InputError when the model's dt disagrees with fs or its taps are ragged/non-finite.
  // Evaluates Proposition 1 once (for Describe).
  AdjointRepetitiveController(const FirModel& plant, double fs, const AdjointRcOptions& options);
  ~AdjointRepetitiveController() override;

  std::string method() const override { return "adjoint"; }
  Eigen::Index actuators() const override;
  Eigen::Index sensors() const override;
  Eigen::Index references() const override { return 0; }
  void Command(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> u) override;
  void Observe(const Eigen::Ref<const Eigen::VectorXd>& y,
               const Eigen::Ref<const Eigen::VectorXd>& u_applied) override;
  void Freeze(bool frozen) override;
  Eigen::Index CoefficientCount() const override;
  void Coefficients(Eigen::Ref<Eigen::VectorXd> out) const override;
  std::vector<std::string> TrackedNames() const override;
  void Tracked(Eigen::Ref<Eigen::VectorXd> out) const override;
  bool Healthy(std::string* why) const override;
  std::string Describe() const override;
  Eigen::Index RepetitionSamples() const override;

  int taps() const;    // J used
  int period() const;  // N

  // kBatch's once-per-period update from a whole period of y (N x q): public for the benchmark.
  // Observe calls it after the period's last sample unless frozen. UsageError for the causal
  // form, InputError for another shape. Cost: FFTs of length N over q + m columns plus
  // (N / 2 + 1) m q complex multiply-adds.
  void UpdateBatch(const Eigen::Ref<const Eigen::MatrixXd>& y_period);

 private:
  struct State;
  std::unique_ptr<State> s_;
};

}  // namespace vibiso
