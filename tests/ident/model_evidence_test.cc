// The evidence identify keeps for the report (ident/model_evidence.h): the measured H1 is
// EstimateFrf's, the free run is the Validation's, and the model file keeps both.
#include "vibiso/ident/model_evidence.h"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>

#include "test_util.h"
#include "vibiso/dsp/fir.h"
#include "vibiso/dsp/frf.h"
#include "vibiso/files/model_file.h"
#include "vibiso/files/scenario_file.h"
#include "vibiso/ident/arx.h"
#include "vibiso/ident/identify.h"
#include "vibiso/plant/frequency_response.h"
#include "vibiso/scenario/simulate_scenario.h"

namespace vibiso {
namespace {

// The file stores |H| and arg H as float64: polar() back to H loses at most a few ulps of |H|.
constexpr double kPolarRoundTripRelTol = 1e-13;

const Log& EvidenceLog() {
  static const Log log = SimulateScenario(ResolveBuiltinScenario("random-mimo-small", {}));
  return log;
}

// Order 8 on the first 1.5 s of the 2 s record (white excitation on both inputs, so H1 is
// defined at every bin), validated on the last 0.5 s (short enough to be stored whole).
const IdentifyResult& EvidenceResult() {
  static const IdentifyResult r = [] {
    IdentifyOptions o;
    o.order = 8;
    o.estimate = "0:1.5";
    o.validate_on = "1.5:";
    return Identify(EvidenceLog(), o);
  }();
  return r;
}

// The log's y over [first, first + count) with identify's trend removed (mean: the offset).
Eigen::MatrixXd DetrendedY(const IdentifyResult& r, Eigen::Index first, Eigen::Index count) {
  Eigen::MatrixXd y = EvidenceLog().y.data.middleRows(first, count);
  y.rowwise() -= r.preprocessing.y_trend.offset.transpose();
  return y;
}

TEST(ModelEvidence, FreeRunIsTheValidationsAndGivesItsFit) {
  const IdentifyResult& r = EvidenceResult();
  ASSERT_TRUE(r.evidence.has_value());
  const FreeRunEvidence& e = r.evidence->free_run;
  const Validation& v = r.clearbox->validation;
  const Eigen::Index p = r.clearbox->corrupted.model.order();
  EXPECT_EQ(e.stride, 1);
  EXPECT_EQ(e.first_sample, r.preprocessing.validate_first + p);
  ASSERT_EQ(e.measured.rows(), r.preprocessing.validate_count - p);
  // The measured trace is the detrended record itself.
  EXPECT_EQ(e.measured, DetrendedY(r, e.first_sample, e.measured.rows()));
  EXPECT_DOUBLE_EQ(e.t_s(0), static_cast<double>(e.first_sample) / r.fs);
  // Recomputing the fit from the stored traces gives the validation's free-run fit.
  const Eigen::VectorXd fit = FitPercent(e.measured, e.predicted);
  ASSERT_EQ(fit.size(), v.free_run_fit_pct.size());
  for (Eigen::Index c = 0; c < fit.size(); ++c) {
    EXPECT_DOUBLE_EQ(fit(c), v.free_run_fit_pct(c)) << c;
    EXPECT_DOUBLE_EQ(e.fit_pct(c), v.free_run_fit_pct(c)) << c;
  }
  // The 50 Hz tone and the noise are not driven by u, so a free run explains only part of y; it
  // must still beat the mean on data the model never saw (measured: 47 % and more).
  EXPECT_EQ(e.diverged_at, -1);
  EXPECT_GT(fit.minCoeff(), 0.0);
}

TEST(ModelEvidence, FrfIsTheH1OfTheEstimationPartBesideBothArxModels) {
  const IdentifyResult& r = EvidenceResult();
  ASSERT_TRUE(r.evidence->frf.has_value());
  const FrfEvidence& e = *r.evidence->frf;
  Eigen::MatrixXd u = EvidenceLog().u.data.middleRows(0, r.preprocessing.estimate_count);
  u.rowwise() -= r.preprocessing.u_trend.offset.transpose();
  const FrfEstimate h1 =
      EstimateFrf(DetrendedY(r, 0, r.preprocessing.estimate_count), u, r.fs, WelchOptions{});
  const Eigen::Index m = h1.inputs();
  ASSERT_LE(e.frequency_hz.size(), kMaxEvidenceBins);
  ASSERT_EQ(e.model_names, (std::vector<std::string>{"corrupted ARX", "disturbance-free ARX"}));
  int compared = 0;
  for (Eigen::Index row = 0; row < e.frequency_hz.size(); ++row) {
    const Eigen::Index bin = row * e.bin_stride;
    ASSERT_EQ(e.frequency_hz(row), h1.frequency_hz(bin));
    const Eigen::MatrixXcd g =
        ArxFrequencyResponse(r.clearbox->corrupted.model, e.frequency_hz(row));
    for (Eigen::Index i = 0; i < h1.outputs(); ++i) {
      EXPECT_EQ(e.coherence(row, i), h1.coherence(bin, i));
      for (Eigen::Index j = 0; j < m; ++j) {
        const std::complex<double> h = h1.response[static_cast<size_t>(bin)](i, j);
        if (std::isnan(h.real())) continue;
        EXPECT_EQ(e.measured(row, i * m + j), h);
        EXPECT_EQ(e.model[0](row, i * m + j), g(i, j));
        ++compared;
      }
    }
  }
  // Every bin of a white excitation is excited: H1 is defined at all of them.
  EXPECT_EQ(compared, e.frequency_hz.size() * h1.outputs() * m);
}

TEST(ModelEvidence, WhitenessKeepsTheAutocorrelationItsCountsCameFrom) {
  const IdentifyResult& r = EvidenceResult();
  const Whiteness& w = r.clearbox->validation.whiteness;
  const WhitenessEvidence& e = r.evidence->whiteness;
  ASSERT_EQ(e.autocorrelation.rows(), w.lags);
  EXPECT_EQ(e.lag(0), 1.0);
  EXPECT_EQ(e.lag(w.lags - 1), w.lags);
  EXPECT_EQ(e.band, w.band);
  for (Eigen::Index c = 0; c < e.autocorrelation.cols(); ++c) {
    EXPECT_EQ(e.autocorrelation.col(c).cwiseAbs().maxCoeff(), w.max_abs(c));
    EXPECT_EQ((e.autocorrelation.col(c).array().abs() > w.band).count(), w.outside(c));
  }
}

TEST(ModelEvidence, LongFreeRunsAreThinnedToEveryStrideThSample) {
  const Eigen::Index n = 10001, first = 100;
  Validation v;
  v.first_sample = first + 2;
  v.free_run = Eigen::MatrixXd::Random(n - 2, 2);
  v.free_run_fit_pct = Eigen::VectorXd::Zero(2);
  const Eigen::MatrixXd y = Eigen::MatrixXd::Random(n, 2);
  const FreeRunEvidence e = FreeRunEvidenceOf(v, y, first, 1000.0);
  EXPECT_EQ(e.stride, 3);  // ceil(9999 / 4000)
  ASSERT_EQ(e.t_s.size(), 3333);
  ASSERT_LE(e.t_s.size(), kMaxEvidenceSamples);
  for (Eigen::Index j : {Eigen::Index{0}, Eigen::Index{1}, Eigen::Index{3332}}) {
    EXPECT_EQ(e.predicted.row(j), v.free_run.row(3 * j));
    EXPECT_EQ(e.measured.row(j), y.row(2 + 3 * j));
    EXPECT_DOUBLE_EQ(e.t_s(j), (first + 2 + 3.0 * j) / 1000.0);
  }
}

TEST(ModelEvidence, OkidAndFrfModelsAreDrawnByTheirOwnResponse) {
  IdentifyOptions o;
  o.method = IdentifyMethod::kOkid;
  o.plant_order_bound = 4;
  o.model_order = 4;
  const IdentifyResult okid = Identify(EvidenceLog(), o);
  ASSERT_TRUE(okid.evidence && okid.evidence->frf);
  const FrfEvidence& e = *okid.evidence->frf;
  ASSERT_EQ(e.model_names, std::vector<std::string>{"state space"});
  const Eigen::Index row = e.frequency_hz.size() / 3, m = okid.input_names.size();
  const Eigen::MatrixXcd g = FrequencyResponse(okid.okid->okid.model, e.frequency_hz(row));
  EXPECT_EQ(e.model[0](row, 1 * m + 0), g(1, 0));

  o.method = IdentifyMethod::kFrf;
  const IdentifyResult frf = Identify(EvidenceLog(), o);
  ASSERT_TRUE(frf.evidence && frf.evidence->frf);
  const FrfEvidence& f = *frf.evidence->frf;
  ASSERT_EQ(f.model_names, std::vector<std::string>{"FIR"});
  EXPECT_EQ(f.model[0](row, 0), FirFrequencyResponse(frf.frf->fir, f.frequency_hz(row))(0, 0));
  // The FIR's free run starts at the validation part's first sample.
  EXPECT_EQ(frf.evidence->free_run.first_sample, frf.preprocessing.validate_first);
}

TEST(ModelEvidence, OutputOnlyLogsHaveNoFrfButAFreeRunAndWhiteness) {
  Log log;
  log.y = EvidenceLog().y;
  log.u = EvidenceLog().u;
  log.u.data.resize(log.y.samples(), 0);
  log.u.names.clear();
  log.u.units.clear();
  IdentifyOptions o;
  o.order = 8;
  const IdentifyResult r = Identify(log, o);
  ASSERT_TRUE(r.evidence.has_value());
  EXPECT_FALSE(r.evidence->frf.has_value());
  EXPECT_EQ(r.evidence->free_run.measured.cols(), log.y.channels());
  EXPECT_EQ(r.evidence->whiteness.autocorrelation.rows(), o.whiteness_lags);
}

TEST(ModelEvidence, ModelFileRoundTripsTheEvidence) {
  const IdentifyResult& r = EvidenceResult();
  testing::ScratchDir dir;
  const std::string path = dir.File("model.h5");
  WriteModelFile(r, path, Provenance{});
  const ModelFile mf = ReadModelFile(path);
  ASSERT_TRUE(mf.evidence.has_value());
  const ModelEvidence& a = *r.evidence;
  const ModelEvidence& b = *mf.evidence;
  ASSERT_TRUE(b.frf.has_value());
  EXPECT_EQ(b.frf->frequency_hz, a.frf->frequency_hz);
  ASSERT_EQ(b.frf->coherence.rows(), a.frf->coherence.rows());
  for (Eigen::Index i = 0; i < a.frf->coherence.size(); ++i) {
    const double x = b.frf->coherence(i), y = a.frf->coherence(i);
    EXPECT_TRUE(x == y || (std::isnan(x) && std::isnan(y))) << i;
  }
  EXPECT_EQ(b.frf->model_names, a.frf->model_names);
  EXPECT_EQ(b.frf->bin_stride, a.frf->bin_stride);
  auto close = [](const Eigen::MatrixXcd& x, const Eigen::MatrixXcd& y) {
    for (Eigen::Index i = 0; i < x.size(); ++i) {
      if (std::isnan(y(i).real())) {
        if (!std::isnan(x(i).real())) return false;
      } else if (std::abs(x(i) - y(i)) > kPolarRoundTripRelTol * std::abs(y(i))) {
        return false;
      }
    }
    return x.size() == y.size();
  };
  EXPECT_TRUE(close(b.frf->measured, a.frf->measured));
  ASSERT_EQ(b.frf->model.size(), 2u);
  EXPECT_TRUE(close(b.frf->model[1], a.frf->model[1]));
  EXPECT_EQ(b.free_run.t_s, a.free_run.t_s);
  EXPECT_EQ(b.free_run.measured, a.free_run.measured);
  EXPECT_EQ(b.free_run.predicted, a.free_run.predicted);
  EXPECT_EQ(b.free_run.fit_pct, a.free_run.fit_pct);
  EXPECT_EQ(b.free_run.first_sample, a.free_run.first_sample);
  EXPECT_EQ(b.free_run.diverged_at, -1);
  EXPECT_EQ(b.whiteness.autocorrelation, a.whiteness.autocorrelation);
  EXPECT_EQ(b.whiteness.band, a.whiteness.band);
  // The file's free run still gives the validation's fit.
  const Eigen::VectorXd fit = FitPercent(b.free_run.measured, b.free_run.predicted);
  for (Eigen::Index c = 0; c < fit.size(); ++c)
    EXPECT_DOUBLE_EQ(fit(c), r.clearbox->validation.free_run_fit_pct(c));
}

}  // namespace
}  // namespace vibiso
