// MIMO frequency-response estimate H1 with multiple coherence (Bendat & Piersol's H1 estimator,
// extended to m inputs), from Welch spectra (dsp/welch.h).
//
// With S_uu(f) (m x m), S_uy(f) (m x q) and S_yy(f) (q x q) the Welch spectral matrices of the
// inputs u and outputs y (S_ab = E[conj(a) b] as in welch.h), the H1 estimate minimises the
// output noise power and, for m independent (not fully correlated) excitations, is
//   H(f)^T = S_uu(f)^-1 S_uy(f)        (y(f) = H(f) u(f), H q x m)
// since S_uy = E[conj(U) Y^T] = S_uu H^T when y = H u + noise uncorrelated with u.
// The multiple coherence of output i says how much of its power is linearly explained by all the
// inputs together:
//   gamma_i^2(f) = S_uy(:, i)^H S_uu^-1 S_uy(:, i) / S_yy(i, i)   in [0, 1].
// 1 for noise-free linear data; lower where noise, nonlinearity or an unmeasured disturbance
// (the periodic disturbances vibiso looks for) dominates. The precise formula and its derivation
// are in docs/algorithms.md, "FRF estimate and FIR model".
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "vibiso/dsp/welch.h"

namespace vibiso {

struct FrfEstimate {
  Eigen::VectorXd frequency_hz;            // F = L/2 + 1 values, 0 .. fs/2
  std::vector<Eigen::MatrixXcd> response;  // F matrices, q x m: y(f) = response[j] u(f)
  Eigen::MatrixXd coherence;               // F x q multiple coherence, [0, 1]
  // F: reciprocal condition number (LLT 1-norm estimate) of the input coherence matrix
  // C = D S_uu D, D = diag(S_uu)^-1/2 (unit diagonal, so independent of the inputs' units):
  // 1 for uncorrelated inputs, small where they are (nearly) correlated, and H is unreliable
  // there. Exactly 0 where S_uu is treated as singular: rcond < 1e-12, or an input unexcited
  // (S_aa(f) <= 1e-12 max_{f>0} S_aa, e.g. 0 Hz with remove_mean and the rectangular window, or an
  // all-zero input).
  Eigen::VectorXd input_rcond;
  Eigen::Index segment_length = 0, segments = 0;
  double fs = 0.0;

  Eigen::Index outputs() const { return response.empty() ? 0 : response[0].rows(); }
  Eigen::Index inputs() const { return response.empty() ? 0 : response[0].cols(); }
};

// H1 estimate from y (N x q) and u (N x m), both sampled at fs > 0 Hz. Throws InputError for
// shapes that disagree, m == 0 or q == 0, too few samples (N < L, or fewer Welch segments than
// inputs: S_uu would be singular everywhere) or non-finite values, UsageError for bad options.
// Frequencies where S_uu is singular (see input_rcond) get H = NaN and coherence NaN, flagged by
// input_rcond == 0; nothing is thrown for them. Coherence is also NaN for an output with
// S_yy(f) = 0 (no power to explain). The coherence estimate is biased upwards when there are few
// averages: for an output unrelated to the inputs its expected value is m / K with K independent
// segments (Goodman 1963), and with K = m it is identically 1.
//
// Cost: the Welch spectra of the m + q channels (welch.h), plus an m x m Cholesky per bin.
FrfEstimate EstimateFrf(const Eigen::Ref<const Eigen::MatrixXd>& y,
                        const Eigen::Ref<const Eigen::MatrixXd>& u, double fs,
                        const WelchOptions& options);

}  // namespace vibiso
