// StateSpace: a linear time-invariant model as a value type.
//
//   continuous (dt == 0):  x' = A x + B u,        y = C x + D u
//   discrete   (dt  > 0):  x(k+1) = A x(k) + B u(k),  y(k) = C x(k) + D u(k),  t = k dt
//
// n states, m inputs, q outputs. Names and units of the inputs and outputs travel with the model
// so a plant written to a file can be read by a person. The maths on it (c2d, simulation,
// frequency response) lives in plant/.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace vibiso {

struct StateSpace {
  Eigen::MatrixXd A, B, C, D;
  double dt = 0.0;  // sample time, s; 0 = continuous time

  std::vector<std::string> input_names, input_units;    // m each
  std::vector<std::string> output_names, output_units;  // q each
  std::vector<std::string> state_names;                 // n, may be empty

  Eigen::Index states() const { return A.rows(); }
  Eigen::Index inputs() const { return B.cols(); }
  Eigen::Index outputs() const { return C.rows(); }
  bool continuous() const { return dt == 0.0; }

  // Dimensions agree (A n x n, B n x m, C q x n, D q x m), dt >= 0 and finite, every entry finite,
  // name/unit lists empty or of the right length. On failure sets *why, starting with `what`.
  bool IsValid(const std::string& what, std::string* why) const;
  void Validate(const std::string& what) const;  // throws InputError
};

}  // namespace vibiso
