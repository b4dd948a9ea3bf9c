// The uncontrolled record of a replay (replay/uncontrolled_record.h): the plant response against
// closed forms for both plant kinds, y - G u recovering the disturbance it was built from, and a
// simulated log's truth taken as disturbance plus noise.
#include "vibiso/replay/uncontrolled_record.h"

#include <gtest/gtest.h>

#include <random>

#include "test_util.h"
#include "vibiso/core/error.h"

namespace vibiso {
namespace {

using testing::MatrixNear;
using testing::RandomNormal;

// Sums of a few O(1) products per sample.
constexpr double kRoundingTol = 1e-13;

Signals Block(const Eigen::MatrixXd& data) {
  Signals s;
  s.data = data;
  s.fs = 100.0;
  for (Eigen::Index j = 0; j < data.cols(); ++j) {
    s.names.push_back("c" + std::to_string(j));
    s.units.push_back("V");
  }
  return s;
}

// y(k) = 0.5 u(k - 1) - 0.25 u(k - 2) (1 x 1), as a FIR and as a two-state shift register.
ReplayPlant Fir() {
  ReplayPlant p;
  FirModel f;
  f.dt = 0.01;
  f.taps = {Eigen::MatrixXd::Zero(1, 1), Eigen::MatrixXd::Constant(1, 1, 0.5),
            Eigen::MatrixXd::Constant(1, 1, -0.25)};
  p.model = f;
  p.source = "fir";
  return p;
}
ReplayPlant ShiftRegister() {
  ReplayPlant p;
  StateSpace ss;
  ss.dt = 0.01;
  ss.A = Eigen::Matrix2d{{0.0, 0.0}, {1.0, 0.0}};  // x1(k+1) = u(k), x2(k+1) = x1(k)
  ss.B = Eigen::Vector2d(1.0, 0.0);
  ss.C = Eigen::RowVector2d(0.5, -0.25);
  ss.D = Eigen::MatrixXd::Zero(1, 1);
  p.model = ss;
  p.source = "state space";
  return p;
}

TEST(PlantResponse, FollowsTheImpulseResponseForBothPlantKinds) {
  Eigen::MatrixXd u = Eigen::MatrixXd::Zero(6, 1);
  u(1, 0) = 2.0;  // impulse at k = 1: y(2) = 1, y(3) = -0.5, zero elsewhere (from rest)
  Eigen::MatrixXd expected = Eigen::MatrixXd::Zero(6, 1);
  expected(2, 0) = 1.0;
  expected(3, 0) = -0.5;
  EXPECT_TRUE(MatrixNear(PlantResponse(Fir(), u), expected, kRoundingTol));
  EXPECT_TRUE(MatrixNear(PlantResponse(ShiftRegister(), u), expected, kRoundingTol));
}

TEST(PlantResponse, FirAndStateSpaceOfOneImpulseResponseAgree) {
  std::mt19937_64 rng(11);
  const Eigen::MatrixXd u = RandomNormal(200, 1, rng);
  EXPECT_TRUE(MatrixNear(PlantResponse(Fir(), u), PlantResponse(ShiftRegister(), u), kRoundingTol));
}

TEST(UncontrolledFromRecording, RecoversTheDisturbanceOfYEqualsGuPlusY0) {
  std::mt19937_64 rng(12);
  const Eigen::MatrixXd u = RandomNormal(300, 1, rng);
  const Eigen::MatrixXd y0 = RandomNormal(300, 1, rng);
  for (const ReplayPlant& g : {Fir(), ShiftRegister()}) {
    SCOPED_TRACE(g.source);
    const Eigen::MatrixXd y = PlantResponse(g, u) + y0;
    EXPECT_TRUE(MatrixNear(UncontrolledFromRecording(Block(y), Block(u), g), y0, kRoundingTol));
  }
}

TEST(UncontrolledFromRecording, IsTheRecordItselfWithoutARecordedInput) {
  std::mt19937_64 rng(13);
  const Eigen::MatrixXd y = RandomNormal(50, 2, rng);
  Signals none;
  none.fs = 100.0;
  none.data.resize(50, 0);
  EXPECT_EQ(UncontrolledFromRecording(Block(y), none, Fir()), y);
}

TEST(UncontrolledFromRecording, RefusesAPlantWhoseOutputsDoNotFitTheSensors) {
  std::mt19937_64 rng(14);
  testing::ExpectErrorNaming(
      [&] {
        UncontrolledFromRecording(Block(RandomNormal(40, 2, rng)), Block(RandomNormal(40, 1, rng)),
                                  Fir());
      },
      ErrorKind::kInput, "y is 40 x 2");
}

TEST(UncontrolledFromTruth, IsTheDisturbancePlusTheSensorNoise) {
  std::mt19937_64 rng(15);
  LogTruth t;
  t.disturbance = Block(RandomNormal(80, 2, rng));
  const UncontrolledRecord clean = UncontrolledFromTruth(t);
  EXPECT_EQ(clean.y0, t.disturbance.data);
  EXPECT_EQ(clean.noise.size(), 0);

  t.sensor_noise = Block(RandomNormal(80, 2, rng));
  const UncontrolledRecord noisy = UncontrolledFromTruth(t);
  EXPECT_EQ(noisy.noise, t.sensor_noise.data);
  EXPECT_TRUE(MatrixNear(noisy.y0, (t.disturbance.data + t.sensor_noise.data).eval(), 0.0));

  t.sensor_noise = Block(RandomNormal(79, 2, rng));
  testing::ExpectErrorNaming([&] { UncontrolledFromTruth(t); }, ErrorKind::kInput,
                             "sensor_noise is 79 x 2");
}

}  // namespace
}  // namespace vibiso
