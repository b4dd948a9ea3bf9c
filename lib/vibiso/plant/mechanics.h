// Internal to plant/: small helpers shared by the physical plants (rigid-body kinematics and
// second-order to first-order state-space conversion).
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cassert>

#include "vibiso/plant/plant_model.h"

namespace vibiso::plant_internal {

// Row r with r . [t; theta] = displacement along unit vector e of the body point p (relative to
// the body's reference point) for small translation t and rotation theta: [e; p x e].
inline Eigen::Matrix<double, 6, 1> PointAlong(const Eigen::Vector3d& e, const Eigen::Vector3d& p) {
  Eigen::Matrix<double, 6, 1> r;
  r << e, p.cross(e);
  return r;
}

// Mechanical system M q'' + C q' + K q = F_u u + F_w w written with x = [q; q']:
//   A = [[0, I], [-M^-1 K, -M^-1 C]],  B = [0; M^-1 F_u],  Bw = [0; M^-1 F_w].
// M must be symmetric positive definite (asserted through the Cholesky factorisation).
struct FirstOrder {
  Eigen::MatrixXd A, B, Bw;
};

inline FirstOrder ToFirstOrder(const Eigen::MatrixXd& M, const Eigen::MatrixXd& K,
                               const Eigen::MatrixXd& C, const Eigen::MatrixXd& Fu,
                               const Eigen::MatrixXd& Fw) {
  const Eigen::Index n = M.rows();
  const Eigen::LLT<Eigen::MatrixXd> llt(M);
  assert(llt.info() == Eigen::Success);
  FirstOrder f;
  f.A = Eigen::MatrixXd::Zero(2 * n, 2 * n);
  f.A.topRightCorner(n, n).setIdentity();
  f.A.bottomLeftCorner(n, n) = -llt.solve(K);
  f.A.bottomRightCorner(n, n) = -llt.solve(C);
  f.B = Eigen::MatrixXd::Zero(2 * n, Fu.cols());
  f.B.bottomRows(n) = llt.solve(Fu);
  f.Bw = Eigen::MatrixXd::Zero(2 * n, Fw.cols());
  f.Bw.bottomRows(n) = llt.solve(Fw);
  return f;
}

// A plant of the mechanical system `mech` followed by `sensor_states` sensor states, with
// `outputs` outputs: A, B and Bw hold `mech` in their top rows and are zero below; C, D and Dw are
// zero, for the caller to fill in with the sensors' dynamics.
inline PlantModel WithSensorStates(const FirstOrder& mech, Eigen::Index sensor_states,
                                   Eigen::Index outputs) {
  const Eigen::Index n_mech = mech.A.rows(), n = n_mech + sensor_states;
  PlantModel model;
  StateSpace& ss = model.plant;
  ss.A = Eigen::MatrixXd::Zero(n, n);
  ss.A.topLeftCorner(n_mech, n_mech) = mech.A;
  ss.B = Eigen::MatrixXd::Zero(n, mech.B.cols());
  ss.B.topRows(n_mech) = mech.B;
  model.Bw = Eigen::MatrixXd::Zero(n, mech.Bw.cols());
  model.Bw.topRows(n_mech) = mech.Bw;
  ss.C = Eigen::MatrixXd::Zero(outputs, n);
  ss.D = Eigen::MatrixXd::Zero(outputs, mech.B.cols());
  model.Dw = Eigen::MatrixXd::Zero(outputs, mech.Bw.cols());
  return model;
}

}  // namespace vibiso::plant_internal
