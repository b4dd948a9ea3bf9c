// Robust convergence of a batch learning law under a measured model error (Hätönen et al. 2007,
// point 3 after eq. 20), one controlled frequency at a time.
//
// The design forms L (m x q) from the model's G (q x m); the plant the law runs on is G_t. The
// error iteration is E_j = (I - G_t L) E_{j-1} (control/batch/learning_gain.h; the adjoint law
// has L = b G^H at the frequency). The model's loop gain G L = V Lambda V^-1 has eigenvalues
// lambda_i in (0, gamma] for the normalised laws and b lambda_i(G G^H) for the adjoint one. In
// those coordinates the true loop gain is
//   V^-1 G_t L V = Utilde Lambda,   Utilde = V^-1 G_t L V Lambda^-1                    (R1)
// the multiplicative model error seen by the iteration (Utilde = I for an exact model). Hätönen's
// plant y = G U u has G_t = G U; with the adjoint law G_t L = b G U G^H, whose numerical range
// lies in the right half-plane when U + U^H > 0: for x != 0, Re x^H G U G^H x =
// y^H (U + U^H) y / 2 with y = G^H x. The same argument on (R1), with Lambda^(1/2) Utilde
// Lambda^(1/2) similar to Utilde Lambda, shows for every law: if
//   Utilde + Utilde^H > 0                                                              (R2)
// every eigenvalue of the true loop gain has a positive real part, and a small enough gain
// converges (Hätönen's sufficient condition). (R2) is the "+-90 degrees in every direction"
// statement: for a diagonal Utilde, u_i = k_i e^{i phi_i}, it is |phi_i| < 90 degrees.
//
// How large a gain is small enough, direction by direction: a scalar error u in direction i
// turns its contraction into |1 - lambda_i u|, below 1 inside the disk
//   |u - 1 / lambda_i| < 1 / |lambda_i|                                                (R3)
// (centre and radius 1 / |lambda_i|, through u = 0). For a real lambda_i this tolerates a gain
// error k in (0, 2 / lambda_i) at zero phase (gain margin 2 / lambda_i - 1) and a phase error
// |phi| < acos(lambda_i / 2) at unit gain (phase margin: 75.5 degrees for gamma = 0.5, 60 for
// gamma = 1, 90 as b -> 0). The measured u_i is Utilde's diagonal entry; its uncertainty radius
// r_i bounds |delta Utilde_ii| for an error in G_t of at most c se entry by entry:
//   r_i = c sum_ab |(V^-1)_ia| se_ab |(L V)_bi| / |lambda_i|                            (R4)
// Verdict per direction: robust when the disk of radius r_i about u_i lies inside (R3); not
// robust when it lies outside; uncertain otherwise. The off-diagonal part of Utilde couples
// directions; the frequency's own figures (the spectral radius of I - G_t L with the measured
// G_t, and the smallest eigenvalue of (Utilde + Utilde^H) / 2 for (R2)) cover it.
#pragma once

#include <Eigen/Core>
#include <complex>
#include <string>
#include <vector>

namespace vibiso {

enum class RobustVerdict { kRobust, kUncertain, kNotRobust };
std::string ToString(RobustVerdict v);  // "robust", "uncertain", "not robust"

// c of (R4): 2 standard errors (a complex Gaussian entry exceeds it with probability e^-4 = 1.8 %).
inline constexpr double kRobustConfidenceFactor = 2.0;

struct RobustDirection {
  std::complex<double> loop_gain;       // lambda_i, eigenvalue of the model's G L
  std::complex<double> measured_error;  // u_i = Utilde_ii of (R1)
  double error_radius = 0.0;            // r_i of (R4)
  // (R3)'s margins for this direction's lambda_i (independent of the measurement): the largest
  // gain error at zero phase, in % (2 cos(arg lambda) / |lambda| - 1, times 100), and the largest
  // phase error at unit gain, in degrees (acos(|lambda| / 2) - |arg lambda|); <= 0 when the
  // direction does not converge even with an exact model.
  double gain_margin_pct = 0.0;
  double phase_margin_deg = 0.0;
  // 1 - |u_i - 1/lambda_i| |lambda_i|: > 0 inside (R3); the measured contraction is about
  // |1 - lambda_i u_i|.
  double measured_contraction = 0.0;
  RobustVerdict verdict = RobustVerdict::kUncertain;
};

struct RobustFrequency {
  double frequency_hz = 0.0;
  std::vector<RobustDirection> directions;  // those with lambda_i != 0, |lambda| descending
  double measured_spectral_radius = 0.0;    // of I - G_t L with the measured G_t
  double hermitian_part_min = 0.0;          // smallest eigenvalue of (Utilde + Utilde^H) / 2
  RobustVerdict verdict = RobustVerdict::kUncertain;                 // the worst direction's
  bool hatonen_condition() const { return hermitian_part_min > 0; }  // (R2)
};

// G (q x m) the model the law was formed from, L (m x q), G_t the measured plant (q x m) and se
// (q x m, >= 0) its standard error entry by entry. Directions with |lambda_i| <= 1e-12 max
// |lambda| (outside the range of G L: the law does not act there) are left out. Throws
// UsageError for shapes that disagree, NumericalError for non-finite input or a G L without an
// eigenvector basis.
RobustFrequency CheckRobustConvergence(double frequency_hz,
                                       const Eigen::Ref<const Eigen::MatrixXcd>& G,
                                       const Eigen::Ref<const Eigen::MatrixXcd>& L,
                                       const Eigen::Ref<const Eigen::MatrixXcd>& G_measured,
                                       const Eigen::Ref<const Eigen::MatrixXd>& standard_error,
                                       double confidence = kRobustConfidenceFactor);

// "robust (measured error +3.1 % / -2.0 deg, +-1.2 %; tolerates +300 % or +-75.5 deg)"
std::string DescribeRobustDirection(const RobustDirection& d);

}  // namespace vibiso
