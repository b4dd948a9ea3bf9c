// What a user needs to judge an identified model without the log (docs/hdf5-schema.md,
// "/evidence"; docs/report.md shows it): the measured frequency response with its coherence
// beside the model's own, the measured output beside the model's free run on the validation part,
// and the autocorrelation of the one-step residual against its 99 % band.
//
//   frf        H1 estimate (dsp/frf.h, Welch defaults) of the estimation part, with the multiple
//              coherence, and the model's frequency response at the same frequencies: clearbox
//              the corrupted ARX G(z) = A(z)^-1 B(z) (eq. 9) and the disturbance-free one (eq. 15);
//              okid C (zI - A)^-1 B + D; frf the FIR sum_j G_j z^-j. Logs with inputs only.
//              At most kMaxEvidenceBins frequencies: every s-th Welch bin (s the smallest that
//              fits), so a stored bin is exactly the estimate's at that frequency.
//   free_run   the validation part's measured y and the free-run prediction the Validation
//              (ident/validation.h) computed, every s-th sample so that at most
//              kMaxEvidenceSamples remain (s = 1, all samples, for short parts).
//   whiteness  r_c(tau), tau = 1 .. lags, of the one-step residual on the validation part and the
//              band +- 2.576 / sqrt(N) (Whiteness in validation.h).
//
// Sizes: a 6 x 6 plant gives 36 pairs x 1025 bins x (measured + 2 models) complex values and
// 2 x 6 x 4000 samples, about 2.2 MB as float64.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "vibiso/core/log.h"
#include "vibiso/ident/validation.h"

namespace vibiso {

inline constexpr Eigen::Index kMaxEvidenceBins = 1025;
inline constexpr Eigen::Index kMaxEvidenceSamples = 4000;

// Complex responses as F x (q m) matrices, column i m + j = output i from input j (the model
// file's channel-pair order).
struct FrfEvidence {
  Eigen::VectorXd frequency_hz;                   // F, Hz
  Eigen::Index bin_stride = 1;                    // row r is Welch bin r * bin_stride
  Eigen::Index segment_length = 0, segments = 0;  // of the Welch estimate
  Eigen::MatrixXcd measured;                      // F x q m, H1
  Eigen::MatrixXd coherence;                      // F x q, [0, 1], NaN where undefined
  // The model's response, one entry per model ("corrupted ARX", ...); NaN at a frequency where
  // the model has a pole on the unit circle.
  std::vector<std::string> model_names;
  std::vector<Eigen::MatrixXcd> model;  // F x q m each
};

struct FreeRunEvidence {
  Eigen::Index first_sample = 0;        // record sample of row 0
  Eigen::Index stride = 1;              // row j is record sample first_sample + j stride
  Eigen::VectorXd t_s;                  // (first_sample + j stride) / fs, s from the record's start
  Eigen::MatrixXd measured, predicted;  // rows x q; predicted NaN after a divergence
  Eigen::VectorXd fit_pct;              // q: the Validation's free-run fit (over every sample)
  Eigen::Index diverged_at = -1;        // record sample, -1 = bounded (Validation)
};

struct WhitenessEvidence {
  Eigen::VectorXd lag;              // 1 .. lags
  Eigen::MatrixXd autocorrelation;  // lags x q
  double band = 0.0;                // 2.576 / sqrt(N)
};

struct ModelEvidence {
  std::optional<FrfEvidence> frf;  // absent for output-only logs or too short an estimation part
  FreeRunEvidence free_run;
  WhitenessEvidence whiteness;
};

// The H1 estimate of (y, u) at fs with default WelchOptions, thinned to kMaxEvidenceBins.
// Throws what EstimateFrf throws (InputError for too few samples, m == 0).
FrfEvidence MeasuredFrfEvidence(const Eigen::Ref<const Eigen::MatrixXd>& y,
                                const Eigen::Ref<const Eigen::MatrixXd>& u, double fs);

// `response(f)` (q x m) at every frequency of `evidence`, stored as the model `name`. A response
// that throws NumericalError (a pole on the unit circle at f) gives NaN there.
void AddModelResponse(const std::string& name,
                      const std::function<Eigen::MatrixXcd(double)>& response,
                      FrfEvidence* evidence);

// The free run of `v` on the validation part whose measured output is y (its rows are record
// samples part_first ..; v's first_sample and free_run_diverged_at already in record samples,
// as Identify stores them), thinned to kMaxEvidenceSamples rows; and the whiteness of v.
FreeRunEvidence FreeRunEvidenceOf(const Validation& v, const Eigen::Ref<const Eigen::MatrixXd>& y,
                                  Eigen::Index part_first, double fs);
WhitenessEvidence WhitenessEvidenceOf(const Whiteness& w);

struct IdentifyResult;
// All of the above for an identified result: the FRF of `estimation` (when it has inputs and
// enough samples; otherwise none, with a note in result->notes) against the result's model, and
// the free run and whiteness of the stored validation on `validation` (the validation part,
// starting at record sample result->preprocessing.validate_first).
ModelEvidence ComputeModelEvidence(const Log& estimation, const Log& validation,
                                   IdentifyResult* result);

}  // namespace vibiso
