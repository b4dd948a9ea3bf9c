// Learning matrices of the batch (repetition-to-repetition) cancellation laws, one frequency at
// a time, and the analysis of the error iteration they produce.
//
// At a controlled frequency f the plant's steady-state response is G = G(e^{i 2 pi f / fs})
// (q x m complex, sensor unit per actuator unit). With U_j (m) the control phasor of repetition
// j and E_j = Y_d - Y_j (q) the error phasor, the update (Agrawal & Chen 2004, eq. 24)
//   U_j = U_{j-1} + L E_{j-1}                                              (24)
// gives E_j = (I - G L) E_{j-1} = T E_{j-1} (eq. 27; the paper writes I - L G, which has the
// same non-zero eigenvalues). Every frequency component decays when the spectral radius of T is
// below 1 (eq. 30), monotonically in the 2-norm when sigma_max(T) < 1.
//
// Laws (m x q L from the model's G):
//   kPhaseCancellation  eqs. (32)-(34). SISO: L = gamma e^{-i angle G} / max(|G|, g0), so
//       L G = gamma |G| / max(|G|, g0) lies on the real segment (0, gamma]. The OCR'd eq. (32)
//       reads "-angle G": the intent (the text after it) is that L G is real and in (0, 1], which
//       needs L's phase to be minus G's phase and |L G| <= 1. MIMO (square, diagonalizable):
//       G = V Lambda V^-1, L = V Lambda_L V^-1 with lambda_L,i = gamma e^{-i angle lambda_i} /
//       max(|lambda_i|, g0), so that L G = V diag(gamma |lambda_i| / max(|lambda_i|, g0)) V^-1
//       has its eigenvalues on (0, gamma] (eqs. 33-34 with the same correction). g0 is eq. (32)'s
//       magnitude threshold in plant units (the paper's 1); the default 0 normalises every
//       eigenvalue, L = gamma G^-1.
//   kEq32  eq. (32) as printed: the same law with the paper's constants gamma = 1, g0 = 1 (set
//       by the synthesize stage unless the user gives them; LearningGain uses the options' gain
//       and magnitude_floor as they are). It is not an inverse-model law: with an exact model an
//       eigenvalue |lambda| >= 1 (plant units) cancels in one repetition (L G = 1, contraction
//       0), one below 1 contracts by 1 - |lambda| per repetition, so a plant whose response is
//       small in its own units (volts per volt far below 1) converges slowly or, within a
//       record, not at all. The default kPhaseCancellation (gamma = 0.5, g0 = 0) normalises
//       every eigenvalue instead (L = G^-1 / 2: 0.5 per repetition at every frequency,
//       whatever the plant's units), which is why it is the default.
//   kSvd  the same phase cancellation on the singular directions, any shape: G = U S V^H (thin),
//       L = V diag(gamma / max(s_i, g0)) U^H, so G L = U diag(gamma s_i / max(s_i, g0)) U^H is
//       Hermitian with eigenvalues in (0, gamma] on range(G) and 0 elsewhere: T is normal and
//       every error component in range(G) decays monotonically, whatever V's conditioning.
//   kRegularizedInverse  L = gamma (G^H G + eps s_max^2 I)^-1 G^H (eps relative to the largest
//       singular value squared): the per-direction normalised gain, contraction
//       1 - gamma s_i^2 / (s_i^2 + eps s_max^2) in direction i.
//   kAdjoint  L = b G^H (Hätönen et al. 2007, eq. 6 in the frequency domain): contraction
//       |1 - b lambda_i(G G^H)| per period in direction i (eq. 9).
#pragma once

#include <Eigen/Core>
#include <string>

#include "vibiso/core/fields.h"

namespace vibiso {

enum class LearningLaw { kPhaseCancellation, kSvd, kRegularizedInverse, kAdjoint, kEq32 };
std::string ToString(LearningLaw law);  // "phase", "svd", "reginv", "adjoint", "eq32"
// UsageError listing the names for an unknown one; `what` names the option ("--law").
LearningLaw LearningLawFromString(const std::string& name, const std::string& what);
template <>
struct EnumCount<LearningLaw> : std::integral_constant<int, 5> {};

// Eq. (32)'s printed constants, the defaults of kEq32: gamma = 1 and g0 = 1 (plant units).
inline constexpr double kEq32Gain = 1.0;
inline constexpr double kEq32MagnitudeFloor = 1.0;

struct LearningGainOptions {
  LearningLaw law = LearningLaw::kPhaseCancellation;
  // gamma, the learning gain of the normalised laws, in (0, 1]: L G's eigenvalues lie in
  // (0, gamma]. 1 with an exact model cancels in one repetition; 0.5 halves the error per
  // repetition and tolerates a model gain error up to a factor 4 (|1 - 0.5 k| < 1 for k < 4).
  double gain = 0.5;
  // g0 of eqs. (32)/(34), plant units, >= 0: magnitudes below it are not normalised (their
  // L G = gamma |lambda| / g0 < gamma). 0 = normalise all.
  double magnitude_floor = 0.0;
  // eps of kRegularizedInverse, relative to s_max^2, > 0.
  double regularization = 1e-3;
  // b of kAdjoint, (actuator unit / sensor unit)^2: > 0 when law = kAdjoint (no default, it depends
  // on the scale of G; stable for 0 < b < 2 / sigma_max(G)^2), otherwise >= 0 and unused.
  double adjoint_gain = 0.0;

  bool IsValid(std::string* why) const;  // messages name the option ("learning.gain", ...)

  // The field list (core/fields.h): vibiso.ff attributes, JSON.
  template <typename Archive>
  void Serialize(Archive* a) {
    a->Visit("law", &law, {"", "phase, svd, reginv, adjoint or eq32"});
    a->Visit("gain", &gain, {"", "gamma, eqs. (32)-(34)", FieldRange{0.0, 1.0, true, false}});
    a->Visit("magnitude_floor", &magnitude_floor, {"", "g0 of eq. (32)", AtLeast(0)});
    a->Visit("regularization", &regularization, {"", "eps of reginv", Above(0)});
    a->Visit("adjoint_gain", &adjoint_gain, {"", "b of the adjoint law", AtLeast(0)});
  }
};

// L (m x q) for the model response G (q x m). Throws NumericalError when the law cannot be
// formed: kPhaseCancellation or kEq32 on a non-square G, a G with a zero eigenvalue (|lambda_i| <=
// 1e-12 sigma_max(G)), or a defective (numerically non-diagonalizable: eigenvector matrix
// condition number above 1e12) one, naming the cause; any law on G = 0 or a non-finite G.
// kSvd and kRegularizedInverse accept a rank-deficient G (kSvd gives no gain to singular values
// <= 1e-12 s_max: their directions are outside range(G)). UsageError for invalid options or an
// empty G.
Eigen::MatrixXcd LearningGain(const Eigen::Ref<const Eigen::MatrixXcd>& G,
                              const LearningGainOptions& options);

// The iteration E_j = T E_{j-1}, T = I - G L (q x q), for the plant response G (q x m, the true
// one to study robustness, the model's for the design) and a learning matrix L (m x q).
// Entries are sorted by contraction, largest (slowest) first. When T is normal to rounding (its
// Schur form's strictly upper part below 1e-10 of its norm: the kSvd, kAdjoint and exact-model
// phase laws), `directions` are the orthonormal Schur vectors and `coordinates` their adjoint;
// otherwise unit right eigenvectors and the LU inverse (NaN if T is defective, i.e. has no
// eigenvector basis). Throws UsageError when the shapes disagree, NumericalError on non-finite
// input.
struct IterationAnalysis {
  Eigen::VectorXcd gain_eigenvalues;  // q, of G L, in the order of `eigenvalues`
  Eigen::VectorXcd eigenvalues;       // q, of T = 1 - gain_eigenvalues, |.| descending
  Eigen::MatrixXcd directions;        // q x q, right eigenvectors of T (unit columns)
  Eigen::MatrixXcd coordinates;       // q x q, inverse of directions: c = coordinates * E
  double spectral_radius = 0.0;       // max |eigenvalues|: < 1 converges (eq. 30)
  double norm = 0.0;                  // sigma_max(T): < 1 decays monotonically in the 2-norm
  Eigen::VectorXd contraction;        // q, |eigenvalues|: per-repetition factor per direction
  // Repetitions for direction i to fall by 20 dB and 40 dB (RepetitionsToReach below).
  Eigen::VectorXd repetitions_to_20db, repetitions_to_40db;
  // Directions outside range(G L): gain eigenvalue zero to rounding (|mu| <= 1e-10 max |mu|),
  // contraction exactly 1. A plant with more sensors than actuators (q > m) has q - rank(G L) of
  // them: no command reaches them, so the error's component there stays (Hatonen et al. 2007,
  // Remark 1: the least-squares limit); for the laws acting on range(G) (svd, reginv, adjoint)
  // with the exact model the limit is E_inf = (I - G G^+) E_0. 0 for a square, invertible G.
  Eigen::Index OutsideRange() const;
  // max contraction over the other directions (spectral_radius when OutsideRange() is 0; +inf
  // when G L is zero): < 1 converges, to the least-squares limit when OutsideRange() > 0.
  double ControlledRadius() const;
  bool converges() const { return ControlledRadius() < 1.0; }
};
IterationAnalysis AnalyseIteration(const Eigen::Ref<const Eigen::MatrixXcd>& G,
                                   const Eigen::Ref<const Eigen::MatrixXcd>& L);

// Repetitions for a per-repetition contraction c >= 0 to reach `db` (< 0) dB:
// ceil(db / (20 log10 c)) (a ratio within 1e-12 relative of an integer n gives n, so that
// c = 0.1 reaches -20 dB in 1); 1 for c == 0; +infinity for c >= 1. UsageError for c < 0 or
// db >= 0.
double RepetitionsToReach(double contraction, double db);

}  // namespace vibiso
