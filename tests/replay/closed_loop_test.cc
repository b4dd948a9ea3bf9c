// RunClosedLoop: the plant step matches an independent simulation, limits do what they say,
// divergence is caught and never reaches the record as NaN.
#include "vibiso/replay/closed_loop.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "test_util.h"
#include "vibiso/core/error.h"
#include "vibiso/plant/simulate.h"

namespace vibiso {
namespace {

using testing::MatrixNear;

// The loop and the reference simulations do the same arithmetic in a different order.
constexpr double kSimulationTol = 1e-12;

// Plays back a fixed signal (or a scripted one) and records what it was told.
class ScriptedController : public FeedforwardController {
 public:
  ScriptedController(Eigen::MatrixXd commands, Eigen::Index q)
      : commands_(std::move(commands)),
        q_(q),
        seen_y_(commands_.rows(), q),
        seen_u_(commands_.rows(), commands_.cols()) {}
  std::string method() const override { return "scripted"; }
  Eigen::Index actuators() const override { return commands_.cols(); }
  Eigen::Index sensors() const override { return q_; }
  Eigen::Index references() const override { return 0; }
  void Command(const Eigen::Ref<const Eigen::VectorXd>&, Eigen::Ref<Eigen::VectorXd> u) override {
    u = commands_.row(k_).transpose();
  }
  void Observe(const Eigen::Ref<const Eigen::VectorXd>& y,
               const Eigen::Ref<const Eigen::VectorXd>& u) override {
    seen_y_.row(k_) = y.transpose();
    seen_u_.row(k_) = u.transpose();
    if (!frozen_) ++adapted_;
    ++k_;
  }
  void Freeze(bool frozen) override { frozen_ = frozen; }
  Eigen::Index CoefficientCount() const override { return 1; }
  void Coefficients(Eigen::Ref<Eigen::VectorXd> out) const override {
    out(0) = static_cast<double>(k_);
  }
  bool Healthy(std::string* why) const override {
    if (unhealthy_after_ >= 0 && k_ > unhealthy_after_) {
      if (why) *why = "scripted failure";
      return false;
    }
    return true;
  }
  std::string Describe() const override { return "scripted"; }

  Eigen::MatrixXd commands_;
  Eigen::Index q_;
  Eigen::MatrixXd seen_y_, seen_u_;
  Eigen::Index k_ = 0, adapted_ = 0, unhealthy_after_ = -1;
  bool frozen_ = false;
};

StateSpace TwoByTwoPlant() {
  StateSpace s;
  s.A.resize(3, 3);
  s.A << 0.9, 0.1, 0.0, -0.2, 0.7, 0.05, 0.0, 0.1, 0.5;
  s.B.resize(3, 2);
  s.B << 1.0, 0.0, 0.5, 0.3, 0.0, 1.0;
  s.C.resize(2, 3);
  s.C << 1.0, 0.0, 0.2, 0.0, 1.0, -0.4;
  s.D = Eigen::MatrixXd::Zero(2, 2);
  s.D(1, 0) = 0.1;
  s.dt = 1e-3;
  return s;
}

// y(k) = u(k-1): one state, x(k+1) = u(k), y = x.
StateSpace OneSampleDelay(double dt) {
  StateSpace s;
  s.A = Eigen::MatrixXd::Zero(1, 1);
  s.B = s.C = Eigen::MatrixXd::Ones(1, 1);
  s.D = Eigen::MatrixXd::Zero(1, 1);
  s.dt = dt;
  return s;
}

// A replay plant whose model is OneSampleDelay(dt).
ReplayPlant DelayPlant(double dt) {
  ReplayPlant p;
  p.model = OneSampleDelay(dt);
  return p;
}

Eigen::MatrixXd RandomMatrix(Eigen::Index rows, Eigen::Index cols, std::uint64_t seed) {
  std::mt19937_64 gen(seed);
  return testing::RandomNormal(rows, cols, gen);
}

TEST(RunClosedLoop, StateSpacePlantAddsItsResponseToTheUncontrolledRecord) {
  const StateSpace plant = TwoByTwoPlant();
  const Eigen::MatrixXd u = RandomMatrix(500, 2, 1);
  const Eigen::MatrixXd y0 = RandomMatrix(500, 2, 2);
  ScriptedController c(u, 2);
  ReplayPlant p;
  p.model = plant;
  const ClosedLoopResult r = RunClosedLoop(p, y0, Eigen::MatrixXd(), 1000.0, c);
  const Eigen::MatrixXd expected = SimulateDiscrete(plant, u) + y0;
  EXPECT_TRUE(MatrixNear(r.y, expected, kSimulationTol));
  EXPECT_TRUE(MatrixNear(c.seen_y_, expected, kSimulationTol));
  EXPECT_TRUE(MatrixNear(r.u, u, 0.0));
  EXPECT_FALSE(r.diverged);
}

TEST(RunClosedLoop, FirPlantMatchesSimulateFir) {
  FirModel fir;
  fir.dt = 1e-3;
  for (int j = 0; j < 7; ++j) fir.taps.push_back(RandomMatrix(2, 3, 10 + j));
  const Eigen::MatrixXd u = RandomMatrix(300, 3, 3);
  const Eigen::MatrixXd y0 = Eigen::MatrixXd::Zero(300, 2);
  ScriptedController c(u, 2);
  ReplayPlant p;
  p.model = fir;
  const ClosedLoopResult r = RunClosedLoop(p, y0, Eigen::MatrixXd(), 1000.0, c);
  EXPECT_TRUE(MatrixNear(r.y, SimulateFir(fir, u), kSimulationTol));
}

TEST(RunClosedLoop, SaturationClipsAndCountsTheClippedSamples) {
  Eigen::MatrixXd u(4, 2);
  u << 0.5, -3.0, 2.0, 0.1, -2.5, 0.2, 1.0, 0.0;
  ScriptedController c(u, 2);
  ReplayPlant p;
  p.model = TwoByTwoPlant();
  ClosedLoopOptions o;
  o.limits.saturation = Eigen::Vector2d(1.0, 0.0);  // actuator 2 unlimited
  const ClosedLoopResult r =
      RunClosedLoop(p, Eigen::MatrixXd::Zero(4, 2), Eigen::MatrixXd(), 1000.0, c, o);
  Eigen::MatrixXd expected = u;
  expected(1, 0) = 1.0;
  expected(2, 0) = -1.0;
  EXPECT_TRUE(MatrixNear(r.u, expected, 0.0));
  EXPECT_TRUE(MatrixNear(r.u_command, u, 0.0));
  EXPECT_TRUE(MatrixNear(c.seen_u_, expected, 0.0));  // adaptation sees what was applied
  EXPECT_DOUBLE_EQ(r.saturated_fraction(0), 0.5);
  EXPECT_DOUBLE_EQ(r.saturated_fraction(1), 0.0);
}

TEST(RunClosedLoop, RateLimitBoundsTheStepBetweenSamples) {
  Eigen::MatrixXd u = Eigen::MatrixXd::Constant(5, 1, 1.0);
  ScriptedController c(u, 1);
  StateSpace s;
  s.A = Eigen::MatrixXd::Constant(1, 1, 0.5);
  s.B = s.C = Eigen::MatrixXd::Ones(1, 1);
  s.D = Eigen::MatrixXd::Zero(1, 1);
  s.dt = 0.01;
  ReplayPlant p;
  p.model = s;
  ClosedLoopOptions o;
  o.limits.rate = Eigen::VectorXd::Constant(1, 30.0);  // 0.3 per sample at 100 Hz
  const ClosedLoopResult r =
      RunClosedLoop(p, Eigen::MatrixXd::Zero(5, 1), Eigen::MatrixXd(), 100.0, c, o);
  Eigen::VectorXd expected(5);
  expected << 0.3, 0.6, 0.9, 1.0, 1.0;
  EXPECT_TRUE(MatrixNear(r.u.col(0), expected, 1e-15));
  EXPECT_DOUBLE_EQ(r.saturated_fraction(0), 0.6);
}

TEST(RunClosedLoop, GrowingErrorIsReportedAsDivergenceAndTheCommandZeroed) {
  const Eigen::Index n = 2000;
  Eigen::MatrixXd u(n, 1);
  for (Eigen::Index k = 0; k < n; ++k) u(k, 0) = std::pow(1.01, static_cast<double>(k));
  ScriptedController c(u, 1);
  const ReplayPlant p = DelayPlant(1e-3);
  const Eigen::MatrixXd y0 = Eigen::MatrixXd::Constant(n, 1, 1.0);
  const ClosedLoopResult r = RunClosedLoop(p, y0, Eigen::MatrixXd(), 1000.0, c);
  ASSERT_TRUE(r.diverged);
  // 1.01^k crosses 10 (20 dB over y0 = 1 in mean square) near k = 231; the block test fires at
  // the end of the first 100-sample block whose mean square exceeds 100.
  EXPECT_GT(r.diverged_at_s, 0.2);
  EXPECT_LT(r.diverged_at_s, 0.5);
  EXPECT_NE(r.divergence.find("dB above the uncontrolled level"), std::string::npos);
  EXPECT_TRUE(r.y.allFinite());
  const Eigen::Index tripped = static_cast<Eigen::Index>(std::llround(r.diverged_at_s * 1000.0));
  EXPECT_TRUE(r.u.bottomRows(n - tripped).isZero(0.0));
  EXPECT_TRUE(c.frozen_);
}

TEST(RunClosedLoop, NonFiniteCommandNeverReachesTheRecord) {
  Eigen::MatrixXd u = Eigen::MatrixXd::Ones(50, 1);
  u(20, 0) = std::numeric_limits<double>::quiet_NaN();
  ScriptedController c(u, 1);
  const ReplayPlant p = DelayPlant(1e-3);
  const ClosedLoopResult r =
      RunClosedLoop(p, Eigen::MatrixXd::Ones(50, 1), Eigen::MatrixXd(), 1000.0, c);
  ASSERT_TRUE(r.diverged);
  EXPECT_DOUBLE_EQ(r.diverged_at_s, 0.02);
  EXPECT_TRUE(r.u.allFinite() && r.u_command.allFinite() && r.y.allFinite());
  EXPECT_TRUE(r.coefficients.allFinite());
  EXPECT_EQ(r.snapshot_time_s.size(), r.coefficients.rows());
}

TEST(RunClosedLoop, UnhealthyControllerIsReportedWithItsReason) {
  ScriptedController c(Eigen::MatrixXd::Zero(400, 1), 1);
  c.unhealthy_after_ = 150;
  const ReplayPlant p = DelayPlant(1e-3);
  const ClosedLoopResult r =
      RunClosedLoop(p, Eigen::MatrixXd::Ones(400, 1), Eigen::MatrixXd(), 1000.0, c);
  ASSERT_TRUE(r.diverged);
  EXPECT_DOUBLE_EQ(r.diverged_at_s, 0.2);  // found at the end of the second 0.1 s block
  EXPECT_NE(r.divergence.find("scripted failure"), std::string::npos);
}

TEST(RunClosedLoop, AdaptationWaitsForTheStartTime) {
  ScriptedController c(Eigen::MatrixXd::Zero(100, 1), 1);
  const ReplayPlant p = DelayPlant(0.01);
  ClosedLoopOptions o;
  o.adapt_start_s = 0.3;
  RunClosedLoop(p, Eigen::MatrixXd::Zero(100, 1), Eigen::MatrixXd(), 100.0, c, o);
  EXPECT_EQ(c.adapted_, 70);
}

TEST(RunClosedLoop, SnapshotsFollowTheInterval) {
  ScriptedController c(Eigen::MatrixXd::Zero(1000, 1), 1);
  const ReplayPlant p = DelayPlant(1e-3);
  ClosedLoopOptions o;
  o.snapshot_interval_s = 0.25;
  const ClosedLoopResult r =
      RunClosedLoop(p, Eigen::MatrixXd::Zero(1000, 1), Eigen::MatrixXd(), 1000.0, c, o);
  ASSERT_EQ(r.snapshot_time_s.size(), 4);
  EXPECT_DOUBLE_EQ(r.snapshot_time_s(3), 0.75);
  EXPECT_DOUBLE_EQ(r.coefficients(3, 0), 751.0);  // after sample 750's Observe
}

TEST(RunClosedLoop, ShapeMismatchNamesBothSides) {
  ScriptedController c(Eigen::MatrixXd::Zero(10, 2), 2);
  ReplayPlant p;
  p.model = TwoByTwoPlant();
  try {
    RunClosedLoop(p, Eigen::MatrixXd::Zero(10, 3), Eigen::MatrixXd(), 1000.0, c);
    FAIL() << "expected an InputError";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kInput);
    EXPECT_NE(std::string(e.what()).find("2 outputs but the uncontrolled record has 3"),
              std::string::npos);
  }
}

TEST(RunClosedLoop, NegativeSaturationIsAUsageError) {
  ScriptedController c(Eigen::MatrixXd::Zero(10, 2), 2);
  ReplayPlant p;
  p.model = TwoByTwoPlant();
  ClosedLoopOptions o;
  o.limits.saturation = Eigen::Vector2d(1.0, -1.0);
  EXPECT_THROW(RunClosedLoop(p, Eigen::MatrixXd::Zero(10, 2), Eigen::MatrixXd(), 1000.0, c, o),
               Error);
}

}  // namespace
}  // namespace vibiso
