// The digital implementation of an LQR + optimal preview design (Hampton et al. 1992) at a sample
// time dt: the design model sampled with a zero-order hold, the feedforward gains on the measured
// disturbance w, and the check that the LQR feedback stays stable when it runs at dt.
//
// Design model (eq. 12a with the forcing f = E w of a measured disturbance w):
//   x' = A x + B u + E w,
// sampled with u and w held over each sample (plant/c2d.h, DiscretizeZoh, one matrix
// exponential for [B E], so both see the same hold):
//   x(k+1) = Ad x(k) + Bd u(k) + Ed w(k),   Ad = e^{A dt},  [Bd Ed] = int_0^dt e^{A s} ds [B E].
//
// Units: whatever A, B, E carry (state unit, input unit, disturbance unit, s); dt in s, fs in Hz.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace vibiso {

struct SampledLqffModel {
  double dt = 0.0;     // s, > 0
  Eigen::MatrixXd Ad;  // n x n, e^{A dt}
  Eigen::MatrixXd Bd;  // n x m, the held input's effect over one sample
  Eigen::MatrixXd Ed;  // n x d, the held disturbance's effect over one sample
};

// A n x n, B n x m, E n x d (m, d >= 1), dt > 0 s and finite. UsageError for a bad dt or shapes
// that disagree (naming the matrix); NumericalError if the matrix exponential overflows.
SampledLqffModel SampleLqffModel(const Eigen::Ref<const Eigen::MatrixXd>& A,
                                 const Eigen::Ref<const Eigen::MatrixXd>& B,
                                 const Eigen::Ref<const Eigen::MatrixXd>& E, double dt);

// The preview gains on w and its derivatives, g_r = Kf_r E (eq. 35 with f = E w; eq. 41 for
// r = 0): u = -K x + sum_r g_r w^(r). feedforward: Kf_0 .. Kf_R, each 1 x n (input unit per state
// unit); E n x 1: the continuous disturbance input for a continuous design, the sampled Ed
// (f_k = Ed w(k), per sample) for a discrete one. Returns R + 1 entries (input unit per
// disturbance unit, times s^r for the term on w^(r)). UsageError for shapes that disagree.
Eigen::VectorXd FeedforwardOnDisturbance(const std::vector<Eigen::MatrixXd>& feedforward,
                                         const Eigen::Ref<const Eigen::MatrixXd>& E);

// The feedback u(k) = -K x(k) run on the sampled model: x(k+1) = (Ad - Bd K) x(k).
struct SampledLoop {
  Eigen::VectorXcd poles;      // n eigenvalues of Ad - Bd K (z-plane)
  double spectral_radius = 0;  // max |z|
};

// Ad n x n, Bd n x m, K m x n; fs > 0 Hz (for the message). A discrete design (DARE at this dt)
// is stable by construction; a continuous design (CARE, eq. 33) sampled too slowly may not be.
// NumericalError "the continuous design sampled at <fs> Hz is unstable (largest |z| = <r>)" unless
// every pole is strictly inside the unit circle; UsageError for shapes that disagree.
SampledLoop CheckSampledLoop(const Eigen::Ref<const Eigen::MatrixXd>& Ad,
                             const Eigen::Ref<const Eigen::MatrixXd>& Bd,
                             const Eigen::Ref<const Eigen::MatrixXd>& K, double fs);

}  // namespace vibiso
