// Clipped samples of a recorded log, and the uncontrolled record filled across them.
//
// A sensor that hit its converter's range repeats its extreme code (dsp/channel_stats.h: runs of
// at least kClipRun equal samples at the channel's min or max, not for a level signal); once an
// extreme holds such a run it is a rail and every sample at it is clipped, a peak that touched
// it for one or two samples included. There the
// recorded y, and so y0 = y - G u, is wrong by the clipped amount, up to half the signal's
// amplitude; in a replay that error is no disturbance a controller could cancel and it stays in
// the controlled sensors, so a few dozen clipped peaks of a tone 50 dB above the noise can cost
// a broadband figure 10 dB.
//
// Filling a run [k0, k1) of channel c: a least-squares fit over the unclipped samples of
// [k0 - W, k1 + W) of
//   y0(k) ~ sum_t (a_t cos(2 pi f_t k / fs) + b_t sin(2 pi f_t k / fs)) + c0 + c1 t + c2 t^2,
// t = k - k0 (the disturbance's tones f_t, if any), evaluated on the run. W covers
// kFillPeriods periods of the lowest tone (kFillSamplesNoTone without tones) and at least
// kFillRunMultiple run lengths, so the fit has many more samples than parameters; a run whose
// window has too few unclipped samples is left as is and counted.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace vibiso {

struct ClippedRun {
  Eigen::Index channel = 0;
  Eigen::Index begin = 0, end = 0;  // samples [begin, end)
  bool at_max = true;
  bool filled = false;
};

// The clipped runs of every column of x (N x c), in channel then time order (runs of one or two
// samples at a rail included).
std::vector<ClippedRun> FindClippedRuns(const Eigen::Ref<const Eigen::MatrixXd>& x);

// Fills the runs in y0 (N x c, the same samples as the record the runs were found in); sets
// ClippedRun::filled. tones_hz may be empty; 0 < f < fs / 2 otherwise.
void FillClippedRuns(std::vector<ClippedRun>* runs, const std::vector<double>& tones_hz, double fs,
                     Eigen::Ref<Eigen::MatrixXd> y0);

}  // namespace vibiso
