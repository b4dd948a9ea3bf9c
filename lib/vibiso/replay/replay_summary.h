// The outcome of one closed-loop replay (what `vibiso replay` prints, returns as JSON and stores
// in the replay file, files/replay_file.h): status, the controller, the actuator limits applied,
// the attenuation report (replay/metrics.h) and, for batch methods, the per-repetition figures
// and per-direction decay (replay/repetition_metrics.h).
#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "vibiso/replay/closed_loop.h"
#include "vibiso/replay/metrics.h"
#include "vibiso/replay/repetition_metrics.h"

namespace vibiso {

struct ReplaySummary {
  std::string method, plant_source, output, status;  // status "ok" | "diverged"
  double fs = 0.0;
  Eigen::Index samples = 0;
  std::string controller;  // Describe()
  std::string divergence;  // when diverged
  double diverged_at_s = 0.0;
  std::vector<std::string> notes;  // for people, one line each
  Eigen::VectorXd saturation;      // m, |u| limit as applied, actuator unit (0 = none)
  Eigen::VectorXd rate_limit;      // m, |du/dt| limit as applied, actuator unit / s (0 = none)
  AttenuationReport metrics;
  // The options the loop ran and the metrics were computed with (their field lists).
  ClosedLoopOptions loop_options;
  AttenuationOptions metrics_options;
  // Batch methods (fdcb, adjoint): per-repetition figures and, per predicted frequency, the
  // measured decay along the predicted directions beside the prediction.
  std::optional<RepetitionMetrics> repetitions;
  std::vector<DirectionDecay> directions;
  std::string BriefReport() const;
  nlohmann::json ToJson() const;
};

}  // namespace vibiso
