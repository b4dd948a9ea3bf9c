// Replay files (schema "vibiso.replay", docs/hdf5-schema.md section 5): the record of one
// closed-loop replay, for people (h5py, MATLAB) and for `vibiso report`.
//
//   /y             N x q  controlled sensors            (series attributes as in a log)
//   /u             N x m  actuator commands as applied (after saturation / rate limits)
//   /u_command     N x m  as commanded by the controller
//   /uncontrolled  N x q  the sensors without control (y0 of replay/closed_loop.h)
//   /x             N x r  the reference the controller used (melms only)
//   /controller    time_s (S), coefficients (S x n), tracked (S x t): snapshots
//   /metrics       the attenuation report as JSON text (attribute json), the power envelopes
//                  (envelope_time_s, envelope_before, envelope_after) and per-sensor figures
// Root attributes: method, plant, status ("ok" | "diverged"), divergence, diverged_at_s,
// controller (its description), notes, sample_rate_hz, n_samples, and the shared provenance.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "vibiso/core/log.h"
#include "vibiso/files/feedforward_file.h"
#include "vibiso/replay/closed_loop.h"
#include "vibiso/replay/replay_summary.h"

namespace vibiso {

struct ReplayRecord {
  const Log* log = nullptr;
  const FeedforwardDesign* design = nullptr;
  const ClosedLoopResult* loop = nullptr;
  const Eigen::MatrixXd* uncontrolled = nullptr;
  const ReplaySummary* summary = nullptr;
};

// Writes atomically; `protect` lists inputs that must not be overwritten (OutputError).
void WriteReplayFile(const ReplayRecord& record, const std::string& path,
                     const Provenance& provenance, const std::vector<std::string>& protect = {});

}  // namespace vibiso
