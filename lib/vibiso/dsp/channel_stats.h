// Per-channel statistics of a record and the data-quality warnings drawn from them: offsets large
// against the signal's variation, drift, and clipped runs. Recorded DAQ files routinely sit on a
// sensor or amplifier offset, drift with temperature and clip at the converter's range; each
// biases an identification or dominates an attenuation metric if nobody notices.
//
// For channel c over its N finite samples (k = sample index):
//   mean, min, max, std (about the mean, 1/N)
//   drift        b (N - 1), with b the least-squares slope per sample: the change the linear
//                trend makes over the record, channel units
//   residual_std the std about that line (the variation that is not drift)
//   clipped      samples in runs of at least kClipRun consecutive samples equal to the channel's
//                min or max: a converter at its range repeats its extreme code; a continuous
//                signal repeats its exact extreme value by chance almost never. Not counted for a
//                channel with at most kLevelSignal distinct values (a PRBS or step test signal
//                sits at its extremes by design)
// Warnings (DataQualityNotes), each one line naming the channel:
//   offset   |mean| > kOffsetRatio std and std > 0
//   drift    |drift| > kDriftRatio residual_std and residual_std > 0
//   clipped  clipped > 0
//   constant std == 0 (no variation: nothing can be identified from it)
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace vibiso {

// Consecutive equal extreme samples that count as clipping.
inline constexpr Eigen::Index kClipRun = 3;
// A channel with at most this many distinct values is a level signal (binary PRBS, multi-level
// steps): its repeated extremes are its design, not clipping. A converter of 12 bits or more
// shows far more levels on any signal a resonance or noise shapes.
inline constexpr Eigen::Index kLevelSignal = 16;
// |mean| above this many standard deviations is an offset worth a note: the record then sits
// mostly on one side of zero, and fits, ARX regressors and RMS metrics are dominated by it.
inline constexpr double kOffsetRatio = 1.0;
// A linear drift larger over the record than this many residual standard deviations is a note:
// it is then the largest "signal" a low-order model tries to explain.
inline constexpr double kDriftRatio = 1.0;

struct ChannelStats {
  Eigen::Index samples = 0;  // finite samples the figures are over
  double mean = 0.0, min = 0.0, max = 0.0, std = 0.0;
  double drift = 0.0;          // channel units over the record
  double residual_std = 0.0;   // about the linear trend
  Eigen::Index clipped = 0;    // samples in clipped runs
  bool levels_signal = false;  // at most kLevelSignal distinct values (clipping not assessed)
};

// The statistics in one pass over a record given in row blocks (a log read in HDF5 chunks), so
// a record need not be held whole. Non-finite samples are skipped (and counted).
class ChannelStatsAccumulator {
 public:
  explicit ChannelStatsAccumulator(Eigen::Index channels);
  // The next rows of the record (rows x channels).
  void Add(const Eigen::Ref<const Eigen::MatrixXd>& block);
  // One entry per channel; a channel without finite samples gets zeros.
  std::vector<ChannelStats> Finish() const;

 private:
  struct Channel {
    Eigen::Index n = 0;         // finite samples so far
    double x0 = 0.0;            // the first finite sample: sums are of x - x0 (no cancellation)
    double s1 = 0.0, s2 = 0.0;  // sum (x - x0), sum (x - x0)^2
    double sk = 0.0, skk = 0.0, skx = 0.0;  // sum k, sum k^2, sum k (x - x0), k = sample index
    double min = 0.0, max = 0.0;
    Eigen::Index run_max = 0, run_min = 0;          // current run at the running max / min
    Eigen::Index clipped_max = 0, clipped_min = 0;  // samples in finished runs there
    std::vector<double> levels;                     // distinct values, up to kLevelSignal + 1
  };
  Eigen::Index k_ = 0;  // record sample index of the next row
  std::vector<Channel> channels_;
};

// One entry per column of x (N x c); N = 0 gives zeros. N = 1 has no drift.
std::vector<ChannelStats> ComputeChannelStats(const Eigen::Ref<const Eigen::MatrixXd>& x);

// The warnings above for every channel (names and units parallel to stats), each "<name>: ..."
// with the figures and, where one exists, the option that deals with it. The hints are appended
// to the offset and drift notes (e.g. "; removed (--detrend mean)" or "; --detrend linear removes
// it"); "" = none.
std::vector<std::string> DataQualityNotes(const std::vector<std::string>& names,
                                          const std::vector<std::string>& units,
                                          const std::vector<ChannelStats>& stats,
                                          const std::string& offset_hint,
                                          const std::string& drift_hint);

}  // namespace vibiso
