// Feedforward files: what is written is what is read, and the controller made from the file
// behaves bit for bit like the one made from the design.
#include "vibiso/files/feedforward_file.h"

#include <gtest/gtest.h>

#include <limits>
#include <random>
#include <utility>
#include <variant>

#include "test_util.h"
#include "vibiso/core/error.h"
#include "vibiso/files/hdf5_util.h"

namespace vibiso {
namespace {

using testing::ExpectErrorNaming;
using testing::MatrixNear;

// HDF5 stores float64 exactly; the controllers then run the same arithmetic.
constexpr double kFfExact = 0.0;

Eigen::MatrixXd Random(Eigen::Index r, Eigen::Index c, std::uint64_t seed, double scale) {
  std::mt19937_64 g(seed);
  // N(0, scale^2) draws are scale times the standard normal ones, bit for bit.
  return scale * testing::RandomNormal(r, c, g);
}

FeedforwardDesign BaseDesign(FeedforwardMethod method) {
  FeedforwardDesign d;
  d.fs = 1000.0;
  d.actuator_names = {"u1", "u2"};
  d.actuator_units = {"V", "V"};
  d.sensor_names = {"y1", "y2", "y3"};
  d.sensor_units = {"m/s", "m/s", "m/s"};
  d.model_method = "clearbox";
  if (method == FeedforwardMethod::kFrequencyDomainClearBox) {
    // Non-square (3 x 2): the svd law; every option away from its default, so a dropped field
    // changes the commands (50 + 40 samples a repetition: five updates within Drive's 300).
    FrequencyDomainClearBoxDesign& m = d.method_design.emplace<FrequencyDomainClearBoxDesign>();
    FrequencyDomainClearBoxOptions& o = m.options;
    o.frequencies_hz = {50.0, 125.0};
    o.batch = 40;
    o.settle = 10;
    o.learning.law = LearningLaw::kSvd;
    o.learning.gain = 0.7;
    o.learning.magnitude_floor = 0.05;
    o.allocation = CancellationAllocationRule::kQp;
    o.u_max = Eigen::Vector2d(0.4, 0.6);
    o.allocation_start = 2;
    for (int i = 0; i < 2; ++i) {
      Eigen::MatrixXcd g(3, 2);
      g.real() = Random(3, 2, 40 + i, 1.0);
      g.imag() = Random(3, 2, 50 + i, 1.0);
      m.plant_response.push_back(g);
      ConvergencePrediction p;
      p.frequency_hz = o.frequencies_hz[static_cast<size_t>(i)];
      p.iteration = AnalyseIteration(g, LearningGain(g, o.learning));
      d.predictions.push_back(p);
    }
    m.plant_response_source = "test";
    return d;
  }
  if (method == FeedforwardMethod::kLqff) {
    // One actuator (the current), two sensors, a random 3-state design; every recorded field set.
    d.actuator_names = {"i"};
    d.actuator_units = {"A"};
    d.sensor_names = {"a_e", "x_rel"};
    d.sensor_units = {"m/s^2", "m"};
    d.model_method = "hampton";
    LqffDesign& r = d.method_design.emplace<LqffDesign>();
    r.model = "sdof";
    r.model_description = "test";
    r.parameters = {{"m", 45.0}, {"k", 4.4}};
    r.state_names = {"x1", "x2", "x3"};
    r.state_units = {"m", "m/s", "A"};
    r.input_name = "i";
    r.input_unit = "A";
    r.disturbance_name = "a_w";
    r.disturbance_unit = "m/s^2";
    r.A = Random(3, 3, 60, 1.0);
    r.B = Random(3, 1, 61, 1.0);
    r.E = Random(3, 1, 62, 1.0);
    r.W1 = Eigen::Matrix3d::Identity();
    r.W3 = Eigen::MatrixXd::Constant(1, 1, 0.5);
    r.discrete_design = true;
    r.P = Random(3, 3, 63, 1.0);
    r.K = Random(1, 3, 64, 1.0);
    r.feedforward = {Random(1, 3, 65, 1.0), Random(1, 3, 66, 1.0)};
    r.poles = Eigen::Vector3cd({-1.0, 0.5}, {-1.0, -0.5}, {-2.0, 0.0});
    r.relative_residual = 1e-15;
    r.schur_relative_residual = 1e-13;
    r.newton_steps = 1;
    r.dc_gain_reduction = 0.25;
    r.bode_frequency_hz = Eigen::Vector2d(0.1, 1.0);
    r.bode_open_loop = Eigen::Vector2d(1.0, 2.0);
    r.bode_lqr = Eigen::Vector2d(0.1, 0.2);
    r.bode_lqr_ff = Eigen::Vector2d(0.01, 0.3);
    r.process_noise = 1e-6;
    r.input_noise = 2e-6;
    r.sensor_noise = Eigen::Vector2d(1e-5, 1e-7);
    LqffControllerData& c = r.controller;
    c.dt = 1.0 / d.fs;
    c.Ad = 0.3 * Random(3, 3, 67, 1.0);
    c.Bd = Random(3, 1, 68, 0.1);
    c.Ed = Random(3, 1, 69, 0.1);
    c.K = Random(1, 3, 70, 1.0);
    c.g = Random(2, 1, 71, 1.0);
    c.L = Random(3, 2, 72, 0.1);
    c.Cy = Random(2, 3, 73, 1.0);
    c.Dy = Random(2, 1, 74, 1.0);
    c.Fy = Random(2, 1, 75, 1.0);
    c.current_row = Random(1, 3, 76, 1.0);
    c.current_input = 0.7;
    return d;
  }
  if (method == FeedforwardMethod::kMeLms || method == FeedforwardMethod::kAdjoint) {
    FirModel fir;
    fir.dt = 1e-3;
    for (int j = 0; j < 8; ++j) fir.taps.push_back(Random(3, 2, 10 + j, 0.3));
    fir.truncation_error = Eigen::MatrixXd::Constant(3, 2, 0.01);
    if (method == FeedforwardMethod::kMeLms) {
      MeLmsDesign& m = d.method_design.emplace<MeLmsDesign>();
      m.plant_fir = fir;
      m.plant_fir_source = "test";
      m.reference_names = {"x1"};
      m.reference_units = {"N"};
      m.options.taps = 6;
      m.options.leakage = 1e-3;
      m.options.error_band_low_hz = 50.0;
      m.options.error_band_high_hz = 200.0;
      m.mu = 0.01;
      m.model_scale = -1.0;
      m.model_delay = 2;
      LmsStepBound b;
      b.lambda_max = 3.0;
      b.trace = 9.0;
      b.mu_max_eigen = 1.0 / 3.0;
      b.mu_max_trace = 1.0 / 9.0;
      b.samples_used = 100;
      m.bound = b;
      m.bound_log = "log.h5";
    } else {
      AdjointRcDesign& m = d.method_design.emplace<AdjointRcDesign>();
      m.plant_fir = fir;
      m.plant_fir_source = "test";
      m.model_scale = -1.0;
      m.model_delay = 2;
      m.options.period = 20;
      m.options.taps = 8;
      m.options.gain = 0.05;
      m.proposition1 = CheckProposition1(fir, m.options.gain, 65);
      AdjointConvergencePrediction a = PredictAdjointConvergence(fir, m.options.gain, 50.0);
      ConvergencePrediction p;
      p.frequency_hz = 50.0;
      p.iteration = a.iteration;
      p.plant_eigenvalues = a.plant_eigenvalues;
      d.predictions.push_back(p);
    }
  } else {
    ArxModel a;
    a.dt = 1e-3;
    for (int i = 0; i < 3; ++i) {
      a.alpha.push_back(Random(3, 3, 20 + i, 0.1));
      a.beta.push_back(Random(3, 2, 30 + i, 0.5));
    }
    // Every stored option away from its default, so a field the file drops changes the
    // controller's behaviour (the tracker updates twice within Drive's 0.3 s).
    if (method == FeedforwardMethod::kSineCosine) {
      SineCosineDesign& m = d.method_design.emplace<SineCosineDesign>();
      m.disturbance_free = a;
      SineCosineOptions& o = m.options;
      o.frequencies_hz = {50.0, 120.0};
      o.tones = 2;
      o.rls = {0.99, 0.0, 1e-3, 20.0};  // automatic P_0: automatic_gain is used
      o.tracker.update_interval_s = 0.1;
      o.tracker.window_s = 0.1;
      o.tracker.zero_padding = 2;
      o.tracker.min_hz = 20.0;
      o.tracker.max_hz = 300.0;
    } else {
      AdaptiveBasisDesign& m = d.method_design.emplace<AdaptiveBasisDesign>();
      m.disturbance_free = a;
      AdaptiveBasisOptions& o = m.options;
      o.delays = {1, 3, 7};
      o.count = 3;
      o.frequencies = 1;
      o.band_hz = 100.0;
      o.offset = 1;
      o.rls = {0.98, 0.2, 1e-4, 3.0};
    }
  }
  return d;
}

// `d` written to a scratch file by the real writer and read back.
FeedforwardDesign RoundTripped(const FeedforwardDesign& d) {
  testing::ScratchDir dir;
  const std::string path = (dir.path() / "ff.h5").string();
  WriteFeedforwardFile(d, path, Provenance{});
  return ReadFeedforwardFile(path);
}

// The method record of BaseDesign(method) as written (first) and as read back (second).
template <typename Record>
std::pair<Record, Record> RecordRoundTrip(FeedforwardMethod method) {
  const FeedforwardDesign d = BaseDesign(method);
  const FeedforwardDesign got = RoundTripped(d);
  EXPECT_TRUE(std::holds_alternative<Record>(got.method_design)) << "read back another method";
  return {std::get<Record>(d.method_design), std::get<Record>(got.method_design)};
}

// Runs a controller on a fixed pseudo-random record; returns the commands (N x m).
Eigen::MatrixXd Drive(FeedforwardController& c) {
  const Eigen::Index n = 300;
  const Eigen::MatrixXd y = Random(n, c.sensors(), 5, 1.0);
  const Eigen::MatrixXd x = Random(n, std::max<Eigen::Index>(c.references(), 1), 6, 1.0);
  Eigen::MatrixXd u(n, c.actuators());
  Eigen::VectorXd uk(c.actuators());
  for (Eigen::Index k = 0; k < n; ++k) {
    c.Command(x.row(k).head(c.references()).transpose(), uk);
    c.Observe(y.row(k).transpose(), uk);
    u.row(k) = uk.transpose();
  }
  return u;
}

class FeedforwardFileRoundTrip : public ::testing::TestWithParam<FeedforwardMethod> {};

TEST_P(FeedforwardFileRoundTrip, ReadBackControllerActsIdentically) {
  const FeedforwardDesign d = BaseDesign(GetParam());
  const FeedforwardDesign r = RoundTripped(d);
  EXPECT_EQ(r.method(), d.method());
  EXPECT_EQ(r.actuator_names, d.actuator_names);
  EXPECT_EQ(r.sensor_units, d.sensor_units);
  auto a = MakeController(d);
  auto b = MakeController(r);
  EXPECT_EQ(a->Describe(), b->Describe());
  EXPECT_TRUE(MatrixNear(Drive(*b), Drive(*a), kFfExact));
  ASSERT_EQ(r.predictions.size(), d.predictions.size());
  for (size_t i = 0; i < d.predictions.size(); ++i) {
    const IterationAnalysis &x = d.predictions[i].iteration, &y = r.predictions[i].iteration;
    EXPECT_EQ(r.predictions[i].frequency_hz, d.predictions[i].frequency_hz);
    EXPECT_TRUE(MatrixNear(y.contraction, x.contraction, kFfExact));
    EXPECT_TRUE(y.coordinates == x.coordinates);
    EXPECT_TRUE(y.eigenvalues == x.eigenvalues);
    EXPECT_TRUE(MatrixNear(r.predictions[i].plant_eigenvalues, d.predictions[i].plant_eigenvalues,
                           kFfExact));
  }
}

INSTANTIATE_TEST_SUITE_P(AllMethods, FeedforwardFileRoundTrip,
                         ::testing::Values(FeedforwardMethod::kMeLms,
                                           FeedforwardMethod::kSineCosine,
                                           FeedforwardMethod::kAdaptiveBasis,
                                           FeedforwardMethod::kFrequencyDomainClearBox,
                                           FeedforwardMethod::kAdjoint, FeedforwardMethod::kLqff));

TEST(FeedforwardFile, LmsDesignFiguresSurviveTheRoundTrip) {
  const auto [e, r] = RecordRoundTrip<MeLmsDesign>(FeedforwardMethod::kMeLms);
  ASSERT_TRUE(r.bound.has_value());
  EXPECT_EQ(r.bound->lambda_max, 3.0);
  EXPECT_EQ(r.bound_log, "log.h5");
  EXPECT_EQ(r.mu, 0.01);
  EXPECT_EQ(r.model_scale, -1.0);
  EXPECT_EQ(r.model_delay, 2);
  EXPECT_EQ(r.options.error_band_high_hz, 200.0);
  EXPECT_TRUE(MatrixNear(r.plant_fir.taps[7], e.plant_fir.taps[7], kFfExact));
}

// /melms/mu is the resolved step; the option mu (0 = from the bound) is /melms/mu_option.
TEST(FeedforwardFile, LmsOptionMuIsStoredApartFromTheResolvedStep) {
  FeedforwardDesign d = BaseDesign(FeedforwardMethod::kMeLms);
  std::get<MeLmsDesign>(d.method_design).options.mu = 0.02;
  testing::ScratchDir dir;
  const std::string path = (dir.path() / "ff.h5").string();
  WriteFeedforwardFile(d, path, Provenance{});
  {
    h5::File f(path, h5::File::Mode::kRead);
    const h5::Group g = f.OpenGroup("melms");
    EXPECT_EQ(g.GetDouble("mu"), 0.01);
    EXPECT_EQ(g.GetDouble("mu_option"), 0.02);
  }
  const FeedforwardDesign got = ReadFeedforwardFile(path);
  const auto& r = std::get<MeLmsDesign>(got.method_design);
  EXPECT_EQ(r.mu, 0.01);
  EXPECT_EQ(r.options.mu, 0.02);
}

// A plant model with no gain has no Proposition 1 bound: gain_bound = +inf must read back.
TEST(FeedforwardFile, AnInfiniteProposition1BoundSurvivesTheRoundTrip) {
  FeedforwardDesign d = BaseDesign(FeedforwardMethod::kAdjoint);
  auto& m = std::get<AdjointRcDesign>(d.method_design);
  ASSERT_TRUE(m.proposition1.has_value());
  m.proposition1->sup_gain_squared = 0.0;
  m.proposition1->gain_bound = std::numeric_limits<double>::infinity();
  const FeedforwardDesign got = RoundTripped(d);
  const auto& r = std::get<AdjointRcDesign>(got.method_design);
  ASSERT_TRUE(r.proposition1.has_value());
  EXPECT_EQ(r.proposition1->gain_bound, std::numeric_limits<double>::infinity());
  EXPECT_EQ(r.proposition1->satisfied, m.proposition1->satisfied);
}

// The plant model part the melms and adjoint groups share: source, deliberate model error, taps.
TEST(FeedforwardFile, AdjointPlantModelSurvivesTheRoundTrip) {
  const auto [e, r] = RecordRoundTrip<AdjointRcDesign>(FeedforwardMethod::kAdjoint);
  EXPECT_EQ(r.plant_fir_source, e.plant_fir_source);
  EXPECT_EQ(r.model_scale, e.model_scale);
  EXPECT_EQ(r.model_delay, e.model_delay);
  ASSERT_EQ(r.plant_fir.length(), e.plant_fir.length());
  for (Eigen::Index k = 0; k < e.plant_fir.length(); ++k) {
    EXPECT_TRUE(MatrixNear(r.plant_fir.taps[static_cast<size_t>(k)],
                           e.plant_fir.taps[static_cast<size_t>(k)], kFfExact));
  }
}

TEST(FeedforwardFile, LqffDesignRecordSurvivesTheRoundTrip) {
  const auto [e, r] = RecordRoundTrip<LqffDesign>(FeedforwardMethod::kLqff);
  EXPECT_EQ(r.model, e.model);
  EXPECT_EQ(r.parameters, e.parameters);
  EXPECT_EQ(r.state_names, e.state_names);
  EXPECT_EQ(r.state_units, e.state_units);
  EXPECT_EQ(r.disturbance_unit, e.disturbance_unit);
  EXPECT_TRUE(MatrixNear(r.A, e.A, kFfExact));
  EXPECT_TRUE(MatrixNear(r.W3, e.W3, kFfExact));
  EXPECT_EQ(r.discrete_design, e.discrete_design);
  EXPECT_TRUE(MatrixNear(r.P, e.P, kFfExact));
  ASSERT_EQ(r.feedforward.size(), e.feedforward.size());
  EXPECT_TRUE(MatrixNear(r.feedforward[1], e.feedforward[1], kFfExact));
  EXPECT_TRUE(r.poles == e.poles);
  EXPECT_EQ(r.newton_steps, e.newton_steps);
  EXPECT_EQ(r.dc_gain_reduction, e.dc_gain_reduction);
  EXPECT_TRUE(MatrixNear(r.bode_lqr_ff, e.bode_lqr_ff, kFfExact));
  EXPECT_TRUE(MatrixNear(r.sensor_noise, e.sensor_noise, kFfExact));
  EXPECT_EQ(r.input_noise, e.input_noise);
  EXPECT_EQ(r.controller.current_input, e.controller.current_input);
  EXPECT_EQ(r.controller.current_state, e.controller.current_state);
}

TEST(FeedforwardFile, LqffImplementationAtAnotherRateIsRefused) {
  testing::ScratchDir dir;
  const std::string path = (dir.path() / "ff.h5").string();
  FeedforwardDesign d = BaseDesign(FeedforwardMethod::kLqff);
  std::get<LqffDesign>(d.method_design).controller.dt = 2.0 / d.fs;
  WriteFeedforwardFile(d, path, Provenance{});
  ExpectErrorNaming([&] { ReadFeedforwardFile(path); }, ErrorKind::kInput,
                    "disagrees with the file's sample_rate_hz");
}

TEST(FeedforwardFile, AModelFileIsRefusedNamingItsSchema) {
  testing::ScratchDir dir;
  const std::string path = (dir.path() / "not-ff.h5").string();
  {
    h5::File f(path, h5::File::Mode::kCreate);
    h5::WriteHeader(f, "vibiso.model", 1, Provenance{});
    f.Close();
  }
  ExpectErrorNaming([&] { ReadFeedforwardFile(path); }, ErrorKind::kInput, "vibiso.model");
}

TEST(FeedforwardMethodName, UnknownNameListsTheMethods) {
  try {
    FeedforwardMethodFromString("fxlms", "--method");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()),
              "--method: expected melms, sincos, basis, fdcb, adjoint or lqff, got 'fxlms'");
  }
}

}  // namespace
}  // namespace vibiso
