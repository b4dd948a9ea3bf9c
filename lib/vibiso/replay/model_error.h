// The identified model's error on the excitation of a recorded log, and the band over which a
// replay on that log can be trusted.
//
// On a recorded log the replay's uncontrolled record is y0 = y - G u_log (uncontrolled_record.h).
// With the rig's true plant G_true, y = G_true u_log + d + n, so
//   y0 = d + n + e,     e = (G_true - G) u_log,
// where e, the model's error on the excitation, is no disturbance: it is there only because the
// record was excited, no controller can cancel it, and in the replay it stays in the controlled
// sensors too, pulling every broadband figure toward 0 dB (a 20-s UQP record identified with a
// 20th-order ARX has e at 14x the sensor noise, almost all of it below 50 Hz).
//
// e is the part of y0 coherent with u_log. Its power spectral density per sensor s is estimated
// from the Welch cross spectra of [u_log, y0] (dsp/welch.h, Blackman-Harris window so that a
// tone leaks nothing into the bins between the lines, 50 % overlap, K segments):
//   S_e,s(f) = S_{y_s u}(f) S_uu(f)^+ S_{u y_s}(f)          (unit^2 / Hz)
// with the pseudo-inverse over the eigen-directions of S_uu above rank_tolerance times its
// largest eigenvalue (r directions), which keeps the estimate right for excitations whose
// channels are shifted copies of one sequence (a rank-deficient S_uu within a segment). A bin
// counts only where the multiple coherence S_e,s / S_y0,s exceeds the level that pure noise
// reaches with probability `significance` (the estimate of r inputs over K independent segments
// is then Beta(r, K - r) distributed; NullCoherenceLevel): elsewhere (the disturbance's tone
// lines among them, where a tone's leakage would otherwise be counted) S_e,s = 0. The estimate is
// biased up by about r / K of the incoherent part at the bins that count.
//
// Band: the trusted band starts at the lowest frequency LO >= lo_min_hz such that the model
// error above it, summed over sensors, is at most max_share of the rest of the uncontrolled
// record there (outside the tone lobes): P_e[LO, HI] <= max_share (P_y0,nontone[LO, HI] -
// P_e[LO, HI]). With max_share = 0.1 a controller that reaches the floor is then mis-stated by
// at most 10 log10(1.1) = 0.4 dB by the model error left in the band.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace vibiso {

struct ModelErrorOptions {
  double psd_bin_hz = 1.0;       // target Welch bin width, Hz, > 0 (at least 16 averages kept)
  double significance = 0.01;    // coherence gate: chance that noise alone passes it, (0, 1)
  double rank_tolerance = 1e-6;  // pseudo-inverse threshold relative to S_uu's largest eigenvalue
  double max_share = 0.1;        // model error at most this share of the rest in the band
  bool IsValid(std::string* why) const;
};

struct ModelErrorSpectrum {
  Eigen::VectorXd frequency_hz;    // bins, 0 .. fs/2
  Eigen::MatrixXd error_psd;       // bins x q: S_e (0 where not significant), unit^2/Hz
  Eigen::MatrixXd record_psd;      // bins x q: S_y0
  std::vector<char> in_tone_lobe;  // bins: 1 within 5 bins of a tone (its main lobe and one more)
  double bin_hz = 0.0;
  Eigen::Index segments = 0;    // K
  int rank = 0;                 // largest r over the bins
  double coherence_gate = 0.0;  // the coherence level a bin must exceed
};

// y0: N x q uncontrolled record; u: N x m excitation (m = 0: only the record's PSD, no error
// estimate); tones: disturbance
// frequencies whose main lobes are flagged. InputError when the record is too short for 16
// averages of 32 samples; UsageError for bad options.
ModelErrorSpectrum EstimateModelErrorSpectrum(const Eigen::Ref<const Eigen::MatrixXd>& y0,
                                              const Eigen::Ref<const Eigen::MatrixXd>& u, double fs,
                                              const std::vector<double>& tones_hz,
                                              const ModelErrorOptions& options);

// The multiple-coherence level that an output with no coherence with r inputs exceeds with
// probability `significance` in a K-segment estimate: x with I_x(r, K - r) = 1 - significance
// (regularized incomplete beta). 1 when K <= r. For r = 1 it is 1 - significance^(1 / (K - 1)).
double NullCoherenceLevel(int inputs, Eigen::Index segments, double significance);

// Per-sensor power (unit^2) of a PSD (bins x q) over the bins with lo <= f <= hi, optionally
// skipping the tone lobes and scaling the rest up to the band's full bin count (the level of
// the record between its lines, carried under them).
Eigen::VectorXd BandPower(const ModelErrorSpectrum& s, const Eigen::MatrixXd& psd, double lo_hz,
                          double hi_hz, bool between_lines);

// The trusted band's lower edge (see above), >= lo_min_hz and < hi_hz; returns hi_hz when no
// edge below it satisfies the share (the model error dominates the whole band).
double TrustedBandLow(const ModelErrorSpectrum& s, double lo_min_hz, double hi_hz,
                      double max_share);

}  // namespace vibiso
