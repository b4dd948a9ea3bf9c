// Signals: a block of uniformly sampled channels, samples x channels, with names and units.
//
// data(k, c) is channel c at time k / fs seconds (k = 0 .. N-1). Column-major Eigen storage, so
// one channel is contiguous. Every channel has a unique, non-empty name and a unit string
// (SI where the quantity has one: "V", "m/s", "N", "m"; "1" for dimensionless; "" = unknown).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace vibiso {

struct Signals {
  Eigen::MatrixXd data;             // N x channels
  double fs = 0.0;                  // sample rate, Hz, > 0
  std::vector<std::string> names;   // one per column, unique, non-empty
  std::vector<std::string> units;   // one per column

  Eigen::Index samples() const { return data.rows(); }
  Eigen::Index channels() const { return data.cols(); }
  bool empty() const { return data.size() == 0; }
  double duration() const { return fs > 0 ? static_cast<double>(data.rows()) / fs : 0.0; }

  // Checks the contract above and that every value is finite. On failure returns false and
  // sets *why to a message that begins with `what` (e.g. "log.h5:/y") and names the offending
  // channel or sample.
  bool IsValid(const std::string& what, std::string* why) const;
  // Throws InputError with the IsValid message.
  void Validate(const std::string& what) const;

  // Per-channel root mean square (0 for an empty block).
  Eigen::VectorXd Rms() const;
};

// Default channel names prefix1, prefix2, ... (1-based, as users count sensors).
std::vector<std::string> NumberedNames(const std::string& prefix, int count);

}  // namespace vibiso
