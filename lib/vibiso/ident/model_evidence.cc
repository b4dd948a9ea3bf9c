#include "vibiso/ident/model_evidence.h"

#include <algorithm>
#include <limits>

#include "vibiso/core/checks.h"
#include "vibiso/core/error.h"
#include "vibiso/dsp/fir.h"
#include "vibiso/dsp/frf.h"
#include "vibiso/ident/arx.h"
#include "vibiso/ident/identify.h"
#include "vibiso/plant/frequency_response.h"

namespace vibiso {
namespace {

constexpr double kEvidenceNaN = std::numeric_limits<double>::quiet_NaN();

// The smallest stride s with ceil(n / s) <= limit.
Eigen::Index StrideFor(Eigen::Index n, Eigen::Index limit) {
  return std::max<Eigen::Index>(1, (n + limit - 1) / limit);
}

// q x m response flattened output-major into row r of out.
void PutPairs(const Eigen::MatrixXcd& h, Eigen::Index r, Eigen::MatrixXcd* out) {
  const Eigen::Index m = h.cols();
  for (Eigen::Index i = 0; i < h.rows(); ++i)
    for (Eigen::Index j = 0; j < m; ++j) (*out)(r, i * m + j) = h(i, j);
}

}  // namespace

FrfEvidence MeasuredFrfEvidence(const Eigen::Ref<const Eigen::MatrixXd>& y,
                                const Eigen::Ref<const Eigen::MatrixXd>& u, double fs) {
  const FrfEstimate e = EstimateFrf(y, u, fs, WelchOptions{});
  const Eigen::Index bins = e.frequency_hz.size(), q = e.outputs(), m = e.inputs();
  FrfEvidence ev;
  ev.bin_stride = StrideFor(bins, kMaxEvidenceBins);
  ev.segment_length = e.segment_length;
  ev.segments = e.segments;
  const Eigen::Index kept = (bins + ev.bin_stride - 1) / ev.bin_stride;
  ev.frequency_hz.resize(kept);
  ev.measured.resize(kept, q * m);
  ev.coherence.resize(kept, q);
  for (Eigen::Index r = 0; r < kept; ++r) {
    const Eigen::Index b = r * ev.bin_stride;
    ev.frequency_hz(r) = e.frequency_hz(b);
    PutPairs(e.response[static_cast<size_t>(b)], r, &ev.measured);
    ev.coherence.row(r) = e.coherence.row(b);
  }
  return ev;
}

void AddModelResponse(const std::string& name,
                      const std::function<Eigen::MatrixXcd(double)>& response,
                      FrfEvidence* evidence) {
  Eigen::MatrixXcd h(evidence->frequency_hz.size(), evidence->measured.cols());
  for (Eigen::Index r = 0; r < h.rows(); ++r) {
    try {
      PutPairs(response(evidence->frequency_hz(r)), r, &h);
    } catch (const Error& e) {
      if (e.kind() != ErrorKind::kNumerical) throw;
      // A pole on the unit circle at this frequency (an undamped disturbance mode of the
      // corrupted ARX): no finite response to draw.
      h.row(r).setConstant({kEvidenceNaN, kEvidenceNaN});
    }
  }
  evidence->model_names.push_back(name);
  evidence->model.push_back(std::move(h));
}

FreeRunEvidence FreeRunEvidenceOf(const Validation& v, const Eigen::Ref<const Eigen::MatrixXd>& y,
                                  Eigen::Index part_first, double fs) {
  FreeRunEvidence ev;
  const Eigen::Index offset = v.first_sample - part_first;  // first predicted row of y
  const Eigen::Index n = v.free_run.rows();
  if (offset < 0 || offset + n != y.rows() || v.free_run.cols() != y.cols()) {
    throw InputError("FreeRunEvidenceOf: the free run (" +
                     ShapeText(v.free_run.rows(), v.free_run.cols()) + " from record sample " +
                     std::to_string(v.first_sample) + ") does not cover the validation part (" +
                     ShapeText(y.rows(), y.cols()) + " from record sample " +
                     std::to_string(part_first) + ")");
  }
  ev.first_sample = v.first_sample;
  ev.stride = StrideFor(n, kMaxEvidenceSamples);
  const Eigen::Index kept = (n + ev.stride - 1) / ev.stride;
  ev.t_s.resize(kept);
  ev.measured.resize(kept, y.cols());
  ev.predicted.resize(kept, y.cols());
  for (Eigen::Index j = 0; j < kept; ++j) {
    const Eigen::Index k = j * ev.stride;
    ev.t_s(j) = static_cast<double>(v.first_sample + k) / fs;
    ev.measured.row(j) = y.row(offset + k);
    ev.predicted.row(j) = v.free_run.row(k);
  }
  ev.fit_pct = v.free_run_fit_pct;
  ev.diverged_at = v.free_run_diverged_at;
  return ev;
}

WhitenessEvidence WhitenessEvidenceOf(const Whiteness& w) {
  WhitenessEvidence ev;
  ev.lag = Eigen::VectorXd::LinSpaced(w.lags, 1.0, static_cast<double>(w.lags));
  ev.autocorrelation = w.autocorrelation;
  ev.band = w.band;
  return ev;
}

ModelEvidence ComputeModelEvidence(const Log& estimation, const Log& validation,
                                   IdentifyResult* r) {
  ModelEvidence ev;
  if (estimation.u.channels() > 0) {
    try {
      FrfEvidence frf = MeasuredFrfEvidence(estimation.y.data, estimation.u.data, r->fs);
      if (r->clearbox) {
        const ArxModel& corrupted = r->clearbox->corrupted.model;
        const ArxModel& free = r->clearbox->disturbance_free.model;
        AddModelResponse(
            "corrupted ARX", [&](double f) { return ArxFrequencyResponse(corrupted, f); }, &frf);
        AddModelResponse(
            "disturbance-free ARX", [&](double f) { return ArxFrequencyResponse(free, f); }, &frf);
      } else if (r->okid) {
        const StateSpace& ss = r->okid->okid.model;
        AddModelResponse(
            "state space", [&](double f) { return FrequencyResponse(ss, f); }, &frf);
      } else if (r->subspace) {
        const StateSpace& ss = r->subspace->subspace.model;
        AddModelResponse(
            "state space", [&](double f) { return FrequencyResponse(ss, f); }, &frf);
      } else if (r->frf) {
        const FirModel& fir = r->frf->fir;
        AddModelResponse(
            "FIR", [&](double f) { return FirFrequencyResponse(fir, f); }, &frf);
      }
      ev.frf = std::move(frf);
    } catch (const Error& e) {
      if (e.kind() != ErrorKind::kInput) throw;
      r->notes.push_back(std::string("no measured FRF in the model file's evidence: ") + e.what());
    }
  }
  const Validation* v = r->clearbox   ? &r->clearbox->validation
                        : r->okid     ? &r->okid->validation
                        : r->subspace ? &r->subspace->validation
                                      : &r->frf->validation;
  ev.free_run = FreeRunEvidenceOf(*v, validation.y.data, r->preprocessing.validate_first, r->fs);
  ev.whiteness = WhitenessEvidenceOf(v->whiteness);
  return ev;
}

}  // namespace vibiso
