// The uncontrolled record y0 a replay runs against (replay/closed_loop.h: y = G u + y0), and the
// plant response G u it needs for a recorded log.
//
//   simulated log:  y0 = truth.disturbance + truth.sensor_noise   (exact: the log's own parts)
//   recorded log:   y0 = y - G u_log   with G the identified plant, from rest at k = 0 (an
//                   approximation: y0 then holds what the model G gets wrong)
//
// Units: the sensors' (y, y0) and the actuators' (u); N samples at the log's rate.
#pragma once

#include <Eigen/Core>

#include "vibiso/core/log.h"
#include "vibiso/replay/closed_loop.h"

namespace vibiso {

struct UncontrolledRecord {
  Eigen::MatrixXd y0;     // N x q
  Eigen::MatrixXd noise;  // N x q: the sensor noise inside y0, or 0 x 0 when the log has none
};

// From a simulated log's truth. InputError when the noise does not have the disturbance's shape.
UncontrolledRecord UncontrolledFromTruth(const LogTruth& truth);

// y - G u for a recorded log: y N x q, u N x m (m = 0: no recorded input, y0 = y). Throws as
// PlantResponse, and InputError when G u and y differ in shape.
Eigen::MatrixXd UncontrolledFromRecording(const Signals& y, const Signals& u,
                                          const ReplayPlant& plant);

// G u from rest (u = 0 before k = 0): the discrete state space (plant/simulate.h) or the FIR
// (dsp/fir.h) of `plant`, exactly one of which is set (closed_loop.h). u N x m; returns N x q.
// InputError from the simulators when u does not fit the plant.
Eigen::MatrixXd PlantResponse(const ReplayPlant& plant, const Eigen::MatrixXd& u);

}  // namespace vibiso
