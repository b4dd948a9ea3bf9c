#include "vibiso/control/lq/lqff_implementation.h"

#include <Eigen/Eigenvalues>
#include <string>

#include "vibiso/core/checks.h"
#include "vibiso/core/error.h"
#include "vibiso/core/format.h"
#include "vibiso/core/state_space.h"
#include "vibiso/plant/c2d.h"

namespace vibiso {

SampledLqffModel SampleLqffModel(const Eigen::Ref<const Eigen::MatrixXd>& A,
                                 const Eigen::Ref<const Eigen::MatrixXd>& B,
                                 const Eigen::Ref<const Eigen::MatrixXd>& E, double dt) {
  const Eigen::Index n = A.rows();
  if (n < 1 || A.cols() != n)
    throw UsageError("SampleLqffModel: A must be square, is " + ShapeText(A));
  if (B.rows() != n || B.cols() < 1) {
    throw UsageError("SampleLqffModel: B must be " + std::to_string(n) + " x m, is " +
                     ShapeText(B));
  }
  if (E.rows() != n || E.cols() < 1) {
    throw UsageError("SampleLqffModel: E must be " + std::to_string(n) + " x d, is " +
                     ShapeText(E));
  }
  const Eigen::Index m = B.cols();
  const Eigen::Index d = E.cols();
  StateSpace continuous;
  continuous.A = A;
  continuous.B.resize(n, m + d);
  continuous.B << B, E;
  continuous.C = Eigen::MatrixXd::Identity(n, n);
  continuous.D = Eigen::MatrixXd::Zero(n, m + d);
  const StateSpace zoh = DiscretizeZoh(continuous, dt);
  SampledLqffModel s;
  s.dt = dt;
  s.Ad = zoh.A;
  s.Bd = zoh.B.leftCols(m);
  s.Ed = zoh.B.rightCols(d);
  return s;
}

Eigen::VectorXd FeedforwardOnDisturbance(const std::vector<Eigen::MatrixXd>& feedforward,
                                         const Eigen::Ref<const Eigen::MatrixXd>& E) {
  if (E.cols() != 1) {
    throw UsageError("FeedforwardOnDisturbance: E must be n x 1, is " + ShapeText(E));
  }
  Eigen::VectorXd g(static_cast<Eigen::Index>(feedforward.size()));
  for (size_t r = 0; r < feedforward.size(); ++r) {
    const Eigen::MatrixXd& Kf = feedforward[r];
    if (Kf.rows() != 1 || Kf.cols() != E.rows()) {
      throw UsageError("FeedforwardOnDisturbance: Kf_" + std::to_string(r) + " must be 1 x " +
                       std::to_string(E.rows()) + ", is " + ShapeText(Kf));
    }
    g(static_cast<Eigen::Index>(r)) = (Kf * E)(0, 0);
  }
  return g;
}

SampledLoop CheckSampledLoop(const Eigen::Ref<const Eigen::MatrixXd>& Ad,
                             const Eigen::Ref<const Eigen::MatrixXd>& Bd,
                             const Eigen::Ref<const Eigen::MatrixXd>& K, double fs) {
  const Eigen::Index n = Ad.rows();
  if (n < 1 || Ad.cols() != n || Bd.rows() != n || K.rows() != Bd.cols() || K.cols() != n) {
    throw UsageError("CheckSampledLoop: expected Ad n x n, Bd n x m and K m x n, got Ad " +
                     ShapeText(Ad) + ", Bd " + ShapeText(Bd) + ", K " + ShapeText(K));
  }
  SampledLoop loop;
  loop.poles = Eigen::EigenSolver<Eigen::MatrixXd>(Ad - Bd * K).eigenvalues();
  loop.spectral_radius = loop.poles.cwiseAbs().maxCoeff();
  if (!(loop.spectral_radius < 1.0)) {
    throw NumericalError("the continuous design sampled at " + ShortNumber(fs) +
                         " Hz is unstable (largest |z| = " + ShortNumber(loop.spectral_radius) +
                         ")");
  }
  return loop;
}

}  // namespace vibiso
