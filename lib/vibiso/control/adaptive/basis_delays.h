// Basis delays of the adaptive basis method (Agrawal & Chen 2004, sec. 3.2.3, eqs. 19-20):
// u_f(k) = sum_i Psi_i eta(k - Delta_i), i = 1 .. N, N >= 2 f + 1 for f disturbance
// frequencies, with the guidelines
//
//   (20a) Delta_i >= 1                                  causality: eta(k) is not known at k
//   (20b) Delta_i != Delta_j          (i != j)          two equal shifts are one basis function
//   (20c) |Delta_i - Delta_j| != |Delta_k - Delta_l|    for distinct pairs {i,j} != {k,l}
//
// The paper prints (20c) as |Delta_i - Delta_j| != |Delta_j - Delta_k| "for all i, j, k". Taken
// literally (i != k) that only forbids three delays in arithmetic progression. We use the
// stronger reading, all pairwise differences distinct (the delays form a Golomb ruler, a Sidon
// set), because that is what the paper's reason — "prevents linear dependence of the basis
// functions for any given disturbance frequency" — needs: for a stationary eta with
// autocorrelation R, the Gram matrix of the basis has entries R(Delta_i - Delta_j), and two
// pairs with the same difference give the same entry for every signal; at a frequency with
// w d = pi (mod 2 pi) for that difference d both pairs become (anti)parallel together, and a
// set with repeated differences is a shifted copy of a smaller set in that part (eta(k-a),
// eta(k-a-d)) and (eta(k-b), eta(k-b-d)) are the same pair of signals shifted by b - a. The
// literal reading is the special case j = k of the stronger one, so a set that passes here
// passes the paper's too.
#pragma once

#include <string>
#include <vector>

namespace vibiso {

enum class BasisDelayGuideline {
  kNone,                 // all guidelines hold
  kEmpty,                // no delays given
  kCausal,               // (20a) a delay < 1
  kDistinct,             // (20b) two equal delays
  kDistinctDifferences,  // (20c) two pairs with the same difference
};

// "none", "empty", "eq. 20a (delay >= 1)", "eq. 20b (distinct delays)",
// "eq. 20c (distinct differences)".
std::string ToString(BasisDelayGuideline guideline);

struct BasisDelayCheck {
  BasisDelayGuideline failed = BasisDelayGuideline::kNone;
  // Zero-based indices into the delays of the offending entries: (20a) first = i; (20b) i, j;
  // (20c) the pairs (first, second) and (third, fourth). -1 where unused.
  int first = -1, second = -1, third = -1, fourth = -1;
  std::string message;  // one line for people ("" when ok), 1-based like the paper's Delta_i
  bool ok() const { return failed == BasisDelayGuideline::kNone; }
};

// Checks eq. (20) in the order a, b, c and reports the first failure found.
BasisDelayCheck CheckBasisDelays(const std::vector<int>& delays);

// N = 2 f + 1 (eq. 19's N >= 2 f + 1 at equality; f >= 0): two basis functions per frequency
// (a cosine/sine pair's worth of phase freedom) and one for a bias.
int DefaultBasisCount(int disturbance_frequencies);

// The greedy Golomb ruler 0, 1, 3, 7, 12, 20, 30, 44, 65, 80, ...: each mark the smallest
// integer whose differences with all earlier marks are new. count >= 1.
std::vector<int> GreedyGolombRuler(int count);

struct BasisDelayOptions {
  // Disturbance band centre, Hz (> 0), with fs_hz (> 0): the ruler's unit is scaled to
  // s = max(1, round(fs / (4 band_hz))) samples, a quarter period at the band centre, so the
  // two nearest basis functions are ~90 degrees apart there (a cosine/sine pair) rather than
  // nearly parallel (at 120 Hz and 2 kHz one sample is 22 degrees). A badly conditioned basis
  // needs large Psi to synthesise a given phase, and Psi multiplies the noise in eta too.
  // 0 = unit spacing (s = 1).
  double band_hz = 0.0;
  double fs_hz = 0.0;
  int offset = 1;  // Delta_1, >= 1 (eq. 20a): the shortest delay, 1 = the newest eta available
};

// Delta_i = offset + s g_i (g the greedy Golomb ruler, s from options): scaling and shifting
// keep the differences distinct, so the result passes CheckBasisDelays. Throws UsageError for
// count < 1 or bad options.
std::vector<int> GenerateBasisDelays(int count, const BasisDelayOptions& options);

}  // namespace vibiso
