#include "vibiso/ident/order_selection.h"

#include <gtest/gtest.h>

#include <random>

#include "arx_test_util.h"
#include "test_util.h"
#include "vibiso/core/error.h"
#include "vibiso/files/model_file.h"
#include "vibiso/ident/identify.h"

namespace vibiso {
namespace {

using testing::ExpectErrorNaming;

// A random stable ARX of order p0 (q = 2 outputs, m = 2 inputs, spectral radius 0.9) driven by
// white noise, with white equation noise at `snr_db` below the output: the model structure is
// right at p0, so the free run on the validation part peaks there and AIC refuses more.
Log ArxLog(int p0, double snr_db, std::mt19937_64& rng, ArxModel* truth) {
  *truth = testing::RandomStableArx(p0, 2, 2, 0.9, rng);
  const Eigen::Index n = 3000;
  Log log;
  log.u.data = testing::RandomNormal(n, 2, rng);
  Eigen::MatrixXd y = Eigen::MatrixXd::Zero(n, 2);
  for (Eigen::Index k = p0; k < n; ++k) {
    for (int i = 0; i < p0; ++i) {
      y.row(k) += (truth->alpha[i] * y.row(k - 1 - i).transpose() +
                   truth->beta[i] * log.u.data.row(k - 1 - i).transpose())
                      .transpose();
    }
  }
  // The noise enters the recursion, so it is generated again with e added at every step.
  const Eigen::VectorXd spread =
      ((y.rowwise() - y.colwise().mean()).colwise().norm() / std::sqrt(static_cast<double>(n)))
          .transpose();
  const double ratio = std::pow(10.0, -snr_db / 20.0);
  const Eigen::MatrixXd e = testing::RandomNormal(n, 2, rng);
  y.setZero();
  for (Eigen::Index k = p0; k < n; ++k) {
    for (int i = 0; i < p0; ++i) {
      y.row(k) += (truth->alpha[i] * y.row(k - 1 - i).transpose() +
                   truth->beta[i] * log.u.data.row(k - 1 - i).transpose())
                      .transpose();
    }
    y.row(k) += ratio * e.row(k).cwiseProduct(spread.transpose());
  }
  log.y.data = y;
  log.u.fs = log.y.fs = 1000.0;
  log.u.names = {"u1", "u2"};
  log.y.names = {"y1", "y2"};
  log.u.units = log.y.units = {"V", "V"};
  return log;
}

TEST(OrderAuto, RecoversTheTrueArxOrderAtSeveralSnrs) {
  std::mt19937_64 rng(2026);
  for (double snr : {40.0, 20.0}) {
    for (int p0 : {2, 3, 5}) {
      ArxModel truth;
      const Log log = ArxLog(p0, snr, rng, &truth);
      IdentifyOptions o;
      o.automatic_order = true;
      o.max_order = 10;
      o.refine_tones = false;
      const IdentifyResult r = Identify(log, o);
      ASSERT_TRUE(r.order_selection);
      EXPECT_EQ(r.order_selection->chosen, p0) << "SNR " << snr << " dB";
      EXPECT_EQ(r.clearbox->corrupted.model.order(), p0);
      EXPECT_EQ(r.order_selection->candidates.size(), 10u);
      // Below the true order the free run is clearly worse: that is what rules those orders out.
      for (const OrderCandidate& c : r.order_selection->candidates) {
        if (c.order < p0)
          EXPECT_LT(c.score_pct, r.order_selection->candidates[p0 - 1].score_pct - 1.0);
      }
    }
  }
}

// --order auto up to max_order on ArxLog(p0, 40 dB) from `seed`.
IdentifyResult AutoOrderOnArxLog(unsigned seed, int p0, int max_order) {
  std::mt19937_64 rng(seed);
  ArxModel truth;
  const Log log = ArxLog(p0, 40.0, rng, &truth);
  IdentifyOptions o;
  o.automatic_order = true;
  o.max_order = max_order;
  return Identify(log, o);
}

TEST(OrderAuto, ValidatesOnTheLastThirdByDefault) {
  const IdentifyResult r = AutoOrderOnArxLog(7, 2, 4);
  EXPECT_EQ(r.preprocessing.estimate_first, 0);
  EXPECT_EQ(r.preprocessing.estimate_count, 2000);
  EXPECT_EQ(r.preprocessing.validate_first, 2000);
  EXPECT_EQ(r.preprocessing.validate_count, 1000);
  EXPECT_FALSE(r.options.automatic_order);  // resolved: the options as used hold the order
  EXPECT_EQ(r.options.order, r.order_selection->chosen);
  const nlohmann::json j = r.ToJson();
  EXPECT_EQ(j["order_selection"]["chosen"], r.order_selection->chosen);
  EXPECT_EQ(j["order_selection"]["candidates"].size(), 4u);
}

TEST(OrderAuto, TooShortARecordIsAUsageErrorNamingTheOption) {
  std::mt19937_64 rng(8);
  ArxModel truth;
  Log log = ArxLog(2, 40.0, rng, &truth);
  log.u.data.conservativeResize(30, Eigen::NoChange);
  log.y.data.conservativeResize(30, Eigen::NoChange);
  IdentifyOptions o;
  o.automatic_order = true;
  ExpectErrorNaming([&] { Identify(log, o); }, ErrorKind::kUsage, "--order auto", "too short");
  o.method = IdentifyMethod::kFrf;
  std::string why;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("--order auto"), std::string::npos) << why;
}

TEST(InputDelayAuto, RecoversTheTrueDelay) {
  // The ARX of ArxLog with its first two betas zeroed: y(k) starts to depend on u(k - 3).
  std::mt19937_64 rng(10);
  ArxModel truth = testing::RandomStableArx(4, 2, 2, 0.9, rng);
  truth.beta[0].setZero();
  truth.beta[1].setZero();
  Log log;
  const Eigen::Index n = 2000;
  log.u.data = testing::RandomNormal(n, 2, rng);
  log.y.data = SimulateArx(truth, log.u.data) + 1e-3 * testing::RandomNormal(n, 2, rng);
  log.u.fs = log.y.fs = 1000.0;
  log.u.names = {"u1", "u2"};
  log.y.names = {"y1", "y2"};
  log.u.units = log.y.units = {"V", "V"};
  IdentifyOptions o;
  o.order = 4;
  o.input_order = 2;
  o.automatic_delay = true;
  const IdentifyResult r = Identify(log, o);
  EXPECT_EQ(r.options.input_delay, 3);
  EXPECT_EQ(r.ToJson()["clearbox"]["input_delay"], 3);
  // The delay applies to the clear box only.
  o.method = IdentifyMethod::kOkid;
  std::string why;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("--input-delay"), std::string::npos) << why;
}

TEST(ChooseOrder, PrefersTheSimplestModelWithinATieAndNeverAnUnstableOne) {
  OrderSelection s;
  s.what = "ARX order p";
  auto add = [&s](int order, double fit, double aic, double radius) {
    OrderCandidate c;
    c.order = order;
    c.free_run_fit_pct = Eigen::VectorXd::Constant(2, fit);
    c.one_step_fit_pct = Eigen::VectorXd::Constant(2, 99.0);
    c.aic = aic;
    c.spectral_radius = radius;
    s.candidates.push_back(c);
  };
  add(1, 50.0, -100.0, 0.5);
  add(2, 80.0, -300.0, 0.8);
  add(3, 80.6, -290.0, 0.8);   // within the tie, higher AIC
  add(4, 95.0, -400.0, 1.02);  // the best fit, but unstable
  ChooseOrder(&s);
  EXPECT_EQ(s.chosen, 2);
  EXPECT_TRUE(s.candidates[1].chosen);
  EXPECT_FALSE(s.candidates[3].eligible);
  // Nothing eligible: a NumericalError saying why each order was refused.
  OrderSelection none;
  none.what = "ARX order p";
  OrderCandidate c;
  c.order = 1;
  c.spectral_radius = 1.5;
  c.free_run_fit_pct = Eigen::VectorXd::Constant(1, 10.0);
  none.candidates.push_back(c);
  c.order = 2;
  c.failure = "singular";
  none.candidates.push_back(c);
  ExpectErrorNaming([&] { ChooseOrder(&none); }, ErrorKind::kNumerical, "1: unstable",
                    "2: singular");
}

TEST(Aic, MatchesItsDefinition) {
  // N_e sum ln sigma^2 + 2 d.
  const Eigen::Vector2d rms(0.5, 2.0);
  EXPECT_NEAR(Aic(rms, 100, 7), 100 * (std::log(0.25) + std::log(4.0)) + 14.0, 1e-12);
  EXPECT_TRUE(std::isnan(Aic(Eigen::Vector2d(0.0, 1.0), 100, 7)));
  // The residual RMS implied by a fit: 60 % of a unit-std channel leaves 0.4.
  Eigen::MatrixXd y(4, 1);
  y << 1, -1, 1, -1;
  EXPECT_NEAR(ResidualRmsFromFit(Eigen::VectorXd::Constant(1, 60.0), y)(0), 0.4, 1e-12);
}

TEST(ModelFile, KeepsTheFitVersusOrderTable) {
  const IdentifyResult r = AutoOrderOnArxLog(9, 3, 5);
  testing::ScratchDir dir;
  const std::string path = dir.File("model.h5");
  WriteModelFile(r, path, Provenance{});
  const ModelFile mf = ReadModelFile(path);
  ASSERT_TRUE(mf.order_selection);
  EXPECT_EQ(mf.order_selection->chosen, r.order_selection->chosen);
  ASSERT_EQ(mf.order_selection->candidates.size(), 5u);
  for (size_t i = 0; i < 5; ++i) {
    const OrderCandidate& a = mf.order_selection->candidates[i];
    const OrderCandidate& b = r.order_selection->candidates[i];
    EXPECT_EQ(a.order, b.order);
    EXPECT_EQ(a.free_run_fit_pct(0), b.free_run_fit_pct.mean());
    EXPECT_EQ(a.aic, b.aic);
    EXPECT_EQ(a.chosen, b.chosen);
  }
  EXPECT_EQ(mf.plant_spectral_radius, r.plant_spectral_radius);
}

}  // namespace
}  // namespace vibiso
