// Helpers for the clear-box controller tests: a small exact ARX plant, its frequency response,
// and a closed loop run sample by sample in the order of control/controller.h.
#pragma once

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <Eigen/LU>
#include <complex>
#include <vector>

#include "vibiso/control/controller.h"
#include "vibiso/ident/arx.h"

namespace vibiso::testing {

// A stable 2 x 2 ARX plant of order 2 with a well-conditioned, coupled input matrix.
inline ArxModel TwoByTwoPlant(double fs) {
  ArxModel model;
  model.dt = 1.0 / fs;
  Eigen::MatrixXd a1(2, 2), a2(2, 2), b1(2, 2), b2(2, 2);
  a1 << 0.6, 0.1, -0.05, 0.4;
  a2 << -0.2, 0.0, 0.02, -0.1;
  b1 << 1.0, 0.4, 0.2, 0.8;
  b2 << 0.3, -0.1, 0.1, 0.2;
  model.alpha = {a1, a2};
  model.beta = {b1, b2};
  return model;
}

// A stable SISO ARX plant of order 2.
inline ArxModel SisoPlant(double fs) {
  ArxModel model;
  model.dt = 1.0 / fs;
  model.alpha = {Eigen::MatrixXd::Constant(1, 1, 0.5), Eigen::MatrixXd::Constant(1, 1, -0.2)};
  model.beta = {Eigen::MatrixXd::Constant(1, 1, 1.0), Eigen::MatrixXd::Constant(1, 1, 0.5)};
  return model;
}

// Abar(z) = I - sum alpha_i z^-i and Bbar(z) = sum beta_i z^-i at z = e^{i w}.
inline Eigen::MatrixXcd ArxA(const ArxModel& m, double w) {
  Eigen::MatrixXcd a = Eigen::MatrixXcd::Identity(m.outputs(), m.outputs());
  for (int i = 0; i < m.order(); ++i) {
    a -= m.alpha[i].cast<std::complex<double>>() * std::polar(1.0, -w * (i + 1));
  }
  return a;
}
inline Eigen::MatrixXcd ArxB(const ArxModel& m, double w) {
  Eigen::MatrixXcd b = Eigen::MatrixXcd::Zero(m.outputs(), m.inputs());
  for (int i = 0; i < m.order(); ++i) {
    b += m.beta[i].cast<std::complex<double>>() * std::polar(1.0, -w * (i + 1));
  }
  return b;
}

// The sensor disturbance phasors of the 2 x 2 tone tests: 1 at 0.3 rad and 0.5 at -1 rad.
inline Eigen::VectorXcd TwoByTwoDisturbancePhasor() {
  Eigen::VectorXcd D(2);
  D << std::polar(1.0, 0.3), std::polar(0.5, -1.0);
  return D;
}

// The input phasor that cancels a disturbance of phasor D at w rad/sample on y = Abar^-1 Bbar u
// + d: U = -Bbar(w)^-1 Abar(w) D.
inline Eigen::VectorXcd CancellingPhasor(const ArxModel& m, double w, const Eigen::VectorXcd& D) {
  return -ArxB(m, w).lu().solve(ArxA(m, w) * D);
}

// y(k) = [ARX response to u from rest](k) + d(k), with u(k) = controller.Command(k), for
// k = 0 .. N-1 (d is N x q). Returns y; *u_out (if set) gets u.
inline Eigen::MatrixXd RunArxLoop(const ArxModel& plant, const Eigen::MatrixXd& d,
                                  FeedforwardController& controller,
                                  Eigen::MatrixXd* u_out = nullptr) {
  const Eigen::Index n = d.rows(), q = plant.outputs(), m = plant.inputs();
  const int p = plant.order();
  Eigen::MatrixXd yp = Eigen::MatrixXd::Zero(n, q), u = Eigen::MatrixXd::Zero(n, m), y(n, q);
  Eigen::VectorXd x(0), uk(m), yk(q);
  for (Eigen::Index k = 0; k < n; ++k) {
    controller.Command(x, uk);
    u.row(k) = uk.transpose();
    Eigen::VectorXd v = Eigen::VectorXd::Zero(q);
    for (int i = 1; i <= p && i <= k; ++i) {
      v += plant.alpha[i - 1] * yp.row(k - i).transpose() +
           plant.beta[i - 1] * u.row(k - i).transpose();
    }
    yp.row(k) = v.transpose();
    yk = v + d.row(k).transpose();
    y.row(k) = yk.transpose();
    controller.Observe(yk, uk);
  }
  if (u_out != nullptr) *u_out = u;
  return y;
}

// d_c(k) = Re(D_c e^{i phase(k)}) for a phase sequence (N).
inline Eigen::MatrixXd ToneFromPhase(const Eigen::VectorXd& phase,
                                     const Eigen::VectorXcd& amplitude) {
  Eigen::MatrixXd d(phase.size(), amplitude.size());
  for (Eigen::Index k = 0; k < phase.size(); ++k) {
    for (Eigen::Index c = 0; c < amplitude.size(); ++c) {
      d(k, c) = std::real(amplitude(c) * std::polar(1.0, phase(k)));
    }
  }
  return d;
}

inline double RmsRows(const Eigen::MatrixXd& y, Eigen::Index first, Eigen::Index count) {
  return std::sqrt(y.middleRows(first, count).squaredNorm() /
                   static_cast<double>(count * y.cols()));
}

// The controller's coefficients (FeedforwardController::Coefficients) as a vector.
inline Eigen::VectorXd CoefficientsOf(const FeedforwardController& c) {
  Eigen::VectorXd w(c.CoefficientCount());
  c.Coefficients(w);
  return w;
}

// A converged tone canceller: the command phasor `got` it synthesises is the cancelling one,
// `expected`, within `tol` relative, and the error `y` of its 4000-sample run is below `tol` RMS
// over the last 500 samples.
inline void ExpectCancelledTone(const Eigen::VectorXcd& got, const Eigen::VectorXcd& expected,
                                const Eigen::MatrixXd& y, double tol) {
  EXPECT_LE((got - expected).norm(), tol * expected.norm()) << got.transpose();
  EXPECT_LE(RmsRows(y, 3500, 500), tol);
}

}  // namespace vibiso::testing
