// PlantModel: a built-in continuous-time plant with its disturbance path, as a simulated
// isolation platform. Actuators u (m) and disturbance sources w (d) drive the same state:
//
//   x' = A x + B u + Bw w,     y = C x + D u + Dw w
//
// `plant` holds A, B, C, D with names/units; Bw, Dw say how the disturbance sources (a shaker's
// force on the bus, base acceleration, machinery force) enter. Each built-in plant documents its
// equations, parameters and their provenance in docs/plants.md.
#pragma once

#include <Eigen/Core>
#include <map>
#include <string>
#include <vector>

#include "vibiso/core/state_space.h"

namespace vibiso {

struct PlantModel {
  std::string name;                 // e.g. "uqp"
  std::string description;          // one paragraph for people (goes into the log)
  StateSpace plant;                 // continuous (dt = 0), actuators -> sensors
  Eigen::MatrixXd Bw;               // n x d disturbance-source input matrix
  Eigen::MatrixXd Dw;               // q x d disturbance-source feedthrough
  std::vector<std::string> disturbance_names, disturbance_units;  // d each
  double default_fs = 1000.0;       // Hz, realistic for the hardware
  double actuator_limit = 0.0;      // |u| limit in the input unit, 0 = none (documented)
  std::map<std::string, double> parameters;  // every parameter used, with defaults applied
};

// Parameter overrides by name (e.g. {"payload_mass", 12.0}); unknown names are a UsageError
// that lists the valid ones.
using ParamMap = std::map<std::string, double>;

}  // namespace vibiso
