// `vibiso lines` as one library entry point: read a log, optionally band-pass and envelope each
// selected sensor (dsp/envelope.h), search it for periodic lines, classify lines and resonances
// and group harmonic families (ident/lines.h). Writes no file: the summary is the result.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "vibiso/ident/lines.h"

namespace vibiso {

struct LinesRequest {
  std::string log;                    // LOG.h5
  std::vector<std::string> channels;  // --channels: y channel names or 1-based numbers; empty = all
  std::optional<std::pair<double, double>> envelope;  // --envelope LO:HI, Hz
  std::optional<int> max_lines;                       // --max-lines K
  std::optional<double> threshold_db;                 // --threshold-db DB
  std::optional<int> segment_length;                  // --segment-length L
  bool progress = true;
};

struct LinesSummary {
  struct Channel {
    std::string name, unit;
    LineSearchResult result;
  };
  std::string log;
  double fs_hz = 0.0;
  Eigen::Index samples = 0;
  std::optional<std::pair<double, double>> envelope;
  LineSearchOptions options;
  std::vector<Channel> channels;

  std::string BriefReport() const;  // one table of peaks per channel, then the families
  // {"log", "sample_rate_hz", "samples", "envelope": {"lo_hz", "hi_hz"} | null, "threshold_db",
  //  "window", "channels": [{"name", "unit", "segment_length", "segments", "resolution_hz",
  //  "window_width_hz", "floor_halfwidth_bins"}], "lines": [...], "families": [...]}; docs/cli.md.
  nlohmann::json ToJson() const;
};

// Throws UsageError (a bad flag value, an --envelope band outside (0, fs/2), an unknown
// --channels entry), InputError (the log).
LinesSummary RunLines(const LinesRequest& request);

}  // namespace vibiso
