#include "vibiso/plant/hampton_lq.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <cmath>
#include <complex>
#include <random>
#include <string>
#include <vector>

#include "test_util.h"
#include "vibiso/plant/frequency_response.h"
#include "vibiso/plant/hampton.h"

namespace vibiso {
namespace {

using cd = std::complex<double>;
using testing::ExpectErrorNaming;
using testing::MatrixNear;

// Hand-derived entries: a few flops on O(1) numbers, so ~1e-15; 1e-12 leaves room.
constexpr double kEntryTol = 1e-12;
// Frequency responses: LU solves of sI - A whose condition reaches ~1e8 for the default
// two-mass models (k2/m1 = 2e7 next to c1/m1 = 2e-4); relative error ~1e-8 at worst.
constexpr double kResponseTol = 1e-7;
// PBH test: after row/column equilibration a controllable pencil has sigma_min / sigma_max far
// above this (>= 2e-3 here), an uncontrollable one at rounding level (~1e-16).
constexpr double kPbhRankTol = 1e-10;
// Cost invariance under the unit change: a handful of products of converted values.
constexpr double kCostTol = 1e-12;
// Accelerometer error well below resonance: |1 - H| <= 2 zeta f / f_a to first order; 2.5 leaves
// room for the second-order term up to f_a / 10.
constexpr double kAccelErrorFactor = 2.5;

const std::vector<double> kFrequencies = {0.003, 0.04945, 0.2, 1.0, 7.0, 30.0};  // Hz

// Simple parameters so hand-derived entries are exact decimals.
const ParamMap kSimple = {{"mass", 2.0}, {"stiffness", 8.0}, {"damping", 0.5}, {"alpha", 3.0}};

// Accelerometer m2 = 0.5 kg with k2 = 50 N/m (omega_a = 10 rad/s) and c2 = 2 (0.1) sqrt(25) = 1.
ParamMap SimpleAccel(int integral_state = 0) {
  ParamMap p = kSimple;
  p["accel_mass"] = 0.5;
  p["accel_frequency"] = 10.0 / (2 * M_PI);
  p["accel_damping"] = 0.1;
  p["integral_state"] = integral_state;
  return p;
}

// Plate m1 = 0.5 kg, experiment m2 = 2 kg on a cell k2 = 50 N/m, undamped.
ParamMap SimpleLoadCell(int integral_state = 0) {
  ParamMap p = kSimple;
  p["plate_mass"] = 0.5;
  p["cell_stiffness"] = 50.0;
  p["integral_state"] = integral_state;
  return p;
}

cd S(double f_hz) { return cd(0, 2 * M_PI * f_hz); }

// (sI - A)^-1 v.
Eigen::VectorXcd Resolvent(const Eigen::MatrixXd& A, const Eigen::MatrixXd& v, cd s) {
  const Eigen::Index n = A.rows();
  Eigen::MatrixXcd M = s * Eigen::MatrixXcd::Identity(n, n) - A.cast<cd>();
  return M.partialPivLu().solve(v.cast<cd>());
}

cd WallPoly(const HamptonLqModel& m, cd s) {
  return m.wall_polynomial(0) + m.wall_polynomial(1) * s + m.wall_polynomial(2) * s * s;
}

// Experiment absolute position per unit wall position, no control.
cd Transmissibility(const HamptonLqModel& m, cd s) {
  const cd xw = (m.position_row.cast<cd>() * Resolvent(m.A, m.E, s))(0);
  return xw * WallPoly(m, s) + m.position_wall;
}

// Experiment absolute acceleration per unit wall position, no control.
cd AccelerationPerWall(const HamptonLqModel& m, cd s) {
  const cd aw = (m.acceleration_row.cast<cd>() * Resolvent(m.A, m.E, s))(0);
  return (aw + m.acceleration_disturbance) * WallPoly(m, s);
}

cd PositionPerInput(const HamptonLqModel& m, cd s) {
  return (m.position_row.cast<cd>() * Resolvent(m.A, m.B, s))(0);
}

cd AccelerationPerInput(const HamptonLqModel& m, cd s) {
  return (m.acceleration_row.cast<cd>() * Resolvent(m.A, m.B, s))(0) + m.acceleration_input;
}

cd CurrentPerInput(const HamptonLqModel& m, cd s) {
  return (m.current_row.cast<cd>() * Resolvent(m.A, m.B, s))(0) + m.current_input;
}

bool Near(cd a, cd b, double tol) { return std::abs(a - b) <= tol * std::max(1.0, std::abs(b)); }

// sigma_min / sigma_max of [A - lambda I, B] after equilibrating its rows and columns (rank is
// invariant under both, the two-mass entries span 1e-4 .. 1e7).
double PbhConditioning(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, cd lambda) {
  const Eigen::Index n = A.rows();
  Eigen::MatrixXcd M(n, n + B.cols());
  M << A.cast<cd>() - lambda * Eigen::MatrixXcd::Identity(n, n), B.cast<cd>();
  for (int pass = 0; pass < 8; ++pass) {
    for (Eigen::Index i = 0; i < M.rows(); ++i) M.row(i) /= M.row(i).norm();
    for (Eigen::Index j = 0; j < M.cols(); ++j) {
      if (M.col(j).norm() > 0) M.col(j) /= M.col(j).norm();
    }
  }
  const Eigen::VectorXd sv = Eigen::JacobiSVD<Eigen::MatrixXcd>(M).singularValues();
  return sv(sv.size() - 1) / sv(0);
}

std::vector<HamptonLqModel> AllDefaultModels() {
  std::vector<HamptonLqModel> models;
  for (const auto& name : HamptonLqModelNames()) models.push_back(MakeHamptonLqModel(name));
  return models;
}

std::vector<HamptonLqModel> AllSimpleModels() {
  return {MakeHamptonLqModel("sdof", kSimple), MakeHamptonLqModel("sdof-relative", kSimple),
          MakeHamptonLqModel("sdof-accel", kSimple),
          MakeHamptonLqModel("two-mass-accel", SimpleAccel()),
          MakeHamptonLqModel("two-mass-loadcell", SimpleLoadCell())};
}

TEST(HamptonLqModels, NamesAreThePapersFiveModelsInOrder) {
  const std::vector<std::string> expected = {"sdof", "sdof-relative", "sdof-accel",
                                             "two-mass-accel", "two-mass-loadcell"};
  EXPECT_EQ(HamptonLqModelNames(), expected);
}

TEST(HamptonLqModels, DefaultsAreThePapersValuesInSi) {
  const HamptonLqModel m = MakeHamptonLqModel("sdof");
  EXPECT_NEAR(m.parameters.at("mass"), 45.359237, kEntryTol);
  EXPECT_NEAR(m.parameters.at("stiffness"), 0.3 * 4.4482216152605 / 0.3048, kEntryTol);
  EXPECT_NEAR(m.parameters.at("damping"), 0.000622 * 4.4482216152605 / 0.3048, kEntryTol);
  EXPECT_NEAR(m.parameters.at("alpha"), 5 * 4.4482216152605, kEntryTol);
  const HamptonTwoMassParams two_mass;  // the existing plant's accelerometer choices
  const HamptonLqModel a = MakeHamptonLqModel("two-mass-accel");
  EXPECT_EQ(a.parameters.at("accel_mass"), two_mass.accel_mass);
  EXPECT_EQ(a.parameters.at("accel_frequency"), two_mass.accel_frequency);
  EXPECT_EQ(a.parameters.at("accel_damping"), two_mass.accel_damping);
  EXPECT_EQ(a.parameters.at("integral_state"), 0.0);
}

TEST(HamptonLqModels, ParameterMapRoundTripsAsOverrides) {
  for (const auto& name : HamptonLqModelNames()) {
    const HamptonLqModel m = MakeHamptonLqModel(
        name, name.rfind("two-mass", 0) == 0 ? ParamMap{{"integral_state", 1}} : ParamMap{});
    const HamptonLqModel again = MakeHamptonLqModel(name, m.parameters);
    EXPECT_EQ(again.A, m.A) << name;
    EXPECT_EQ(again.B, m.B) << name;
    EXPECT_EQ(again.E, m.E) << name;
    EXPECT_EQ(again.parameters, m.parameters) << name;
  }
}

// The A and B both single-degree-of-freedom forms share for kSimple: m = 2, k = 8, c = 0.5,
// alpha = 3 give k/m = 4, c/m = 0.25, alpha/m = 1.5.
void ExpectSimpleSdofAAndB(const HamptonLqModel& m) {
  Eigen::Matrix2d A;
  A << 0, 1, -4, -0.25;
  EXPECT_TRUE(MatrixNear(m.A, A, kEntryTol));
  EXPECT_TRUE(MatrixNear(m.B, Eigen::Vector2d(0, -1.5), kEntryTol));
}

TEST(HamptonLqSdof, MatchesHandDerivedEquation3) {
  const HamptonLqModel m = MakeHamptonLqModel("sdof", kSimple);
  ExpectSimpleSdofAAndB(m);
  EXPECT_TRUE(MatrixNear(m.E, Eigen::Vector2d(0, 1), kEntryTol));
  EXPECT_TRUE(MatrixNear(m.wall_polynomial, Eigen::Vector3d(4, 0.25, 0), kEntryTol));
  EXPECT_TRUE(MatrixNear(m.acceleration_row, Eigen::RowVector2d(-4, -0.25), kEntryTol));
  EXPECT_NEAR(m.acceleration_input, -1.5, kEntryTol);
  EXPECT_EQ(m.acceleration_disturbance, 1.0);
  EXPECT_EQ(m.position_wall, 0.0);
  EXPECT_EQ(m.input_name, "i");
}

TEST(HamptonLqSdofRelative, MatchesHandDerivedRelativePositionVelocityDisturbanceForm) {
  // x1 = x - d, x2 = x': x1' = x2 - d', x2' = -4 x1 - 0.25 x2 - 1.5 u + 0.25 d'.
  const HamptonLqModel m = MakeHamptonLqModel("sdof-relative", kSimple);
  ExpectSimpleSdofAAndB(m);
  EXPECT_TRUE(MatrixNear(m.E, Eigen::Vector2d(-1, 0.25), kEntryTol));
  EXPECT_TRUE(MatrixNear(m.wall_polynomial, Eigen::Vector3d(0, 1, 0), kEntryTol));
  EXPECT_NEAR(m.acceleration_disturbance, 0.25, kEntryTol);
  EXPECT_EQ(m.position_wall, 1.0);
  EXPECT_EQ(m.disturbance_unit, "m/s");
}

TEST(HamptonLqSdofAccel, MatchesHandDerivedEquation6) {
  const HamptonLqModel m = MakeHamptonLqModel("sdof-accel", kSimple);
  Eigen::Matrix3d A;
  A << 0, 1, 0, -4, -0.25, -1.5, 0, 0, 0;
  EXPECT_TRUE(MatrixNear(m.A, A, kEntryTol));
  EXPECT_TRUE(MatrixNear(m.B, Eigen::Vector3d(0, 0, 1), kEntryTol));
  EXPECT_TRUE(MatrixNear(m.E, Eigen::Vector3d(0, -1, 0), kEntryTol));
  EXPECT_TRUE(MatrixNear(m.acceleration_row, Eigen::RowVector3d(-4, -0.25, -1.5), kEntryTol));
  EXPECT_TRUE(MatrixNear(m.current_row, Eigen::RowVector3d(0, 0, 1), kEntryTol));
  EXPECT_EQ(m.current_input, 0.0);
  EXPECT_EQ(m.input_name, "di/dt");
  EXPECT_EQ(m.input_unit, "A/s");
}

TEST(HamptonLqTwoMassAccel, MatchesHandDerivedEquation10a) {
  // m1 = 2, k1 = 8, c1 = 0.5, alpha = 3, m2 = 0.5, k2 = 50, c2 = 1.
  const HamptonLqModel m = MakeHamptonLqModel("two-mass-accel", SimpleAccel());
  Eigen::Matrix4d A;
  A << 0, 0, 1, 0,                   // x1' = x3
      0, 0, 0, 1,                    // x2' = x4
      -4, 25, -0.25, 0.5,            // x3' = x~1'' - d''
      4, -100 - 25, 0.25, -2 - 0.5;  // x4' = x~2'' - x~1''
  EXPECT_TRUE(MatrixNear(m.A, A, kEntryTol));
  EXPECT_TRUE(MatrixNear(m.B, Eigen::Vector4d(0, 0, -1.5, 1.5), kEntryTol));
  EXPECT_TRUE(MatrixNear(m.E, Eigen::Vector4d(0, 0, -1, 0), kEntryTol));
  EXPECT_TRUE(MatrixNear(m.acceleration_row, Eigen::RowVector4d(-4, 25, -0.25, 0.5), kEntryTol));
  EXPECT_NEAR(m.acceleration_input, -1.5, kEntryTol);
  EXPECT_TRUE(MatrixNear(m.position_row, Eigen::RowVector4d(1, 0, 0, 0), kEntryTol));
}

TEST(HamptonLqTwoMassAccel, PaperIntegralStatePrependsTheFirstRowOfEquation10a) {
  const HamptonLqModel with = MakeHamptonLqModel("two-mass-accel", SimpleAccel(1));
  const HamptonLqModel without = MakeHamptonLqModel("two-mass-accel", SimpleAccel(0));
  ASSERT_EQ(with.A.rows(), 5);
  Eigen::RowVectorXd row0(5);
  row0 << 0, 0, 1, 0, 0;  // x0' = x2
  EXPECT_TRUE(MatrixNear(with.A.row(0), row0, kEntryTol));
  EXPECT_TRUE(MatrixNear(with.A.col(0), Eigen::VectorXd::Zero(5), kEntryTol));
  EXPECT_TRUE(MatrixNear(with.A.bottomRightCorner(4, 4), without.A, kEntryTol));
  EXPECT_EQ(with.B(0), 0.0);
  EXPECT_EQ(with.E(0), 0.0);
  EXPECT_EQ(with.state_units[0], "m s");
}

TEST(HamptonLqTwoMassLoadCell, MatchesHandDerivedChainWithUmbilicalOnThePlate) {
  // Plate m1 = 0.5 on the umbilical k1 = 8, c1 = 0.5 and the actuator (alpha = 3); experiment
  // m2 = 2 on the cell k2 = 50, c2 = 0.
  const HamptonLqModel m = MakeHamptonLqModel("two-mass-loadcell", SimpleLoadCell());
  Eigen::Matrix4d A;
  A << 0, 0, 1, 0,          //
      0, 0, 0, 1,           //
      -16, 100, -1, 0,      // x~1'' = (-8 x1 + 50 x2 - 0.5 x3 - 3 u) / 0.5
      16, -25 - 100, 1, 0;  // x~2'' - x~1'', x~2'' = -50 x2 / 2
  EXPECT_TRUE(MatrixNear(m.A, A, kEntryTol));
  EXPECT_TRUE(MatrixNear(m.B, Eigen::Vector4d(0, 0, -6, 6), kEntryTol));
  EXPECT_TRUE(MatrixNear(m.E, Eigen::Vector4d(0, 0, -1, 0), kEntryTol));
  EXPECT_TRUE(MatrixNear(m.acceleration_row, Eigen::RowVector4d(0, -25, 0, 0), kEntryTol));
  EXPECT_EQ(m.acceleration_input, 0.0);
  EXPECT_TRUE(MatrixNear(m.position_row, Eigen::RowVector4d(1, 1, 0, 0), kEntryTol));
}

TEST(HamptonLqTwoMassLoadCell, CellDampingIsTheDampingRatioOfTheCellMode) {
  // With a vanishing umbilical the plate and experiment are free-free on the cell: one mode at
  // sqrt(k2 / mu), mu = m1 m2 / (m1 + m2), with the requested damping ratio.
  ParamMap p = SimpleLoadCell();
  p["stiffness"] = 1e-12;
  p["damping"] = 0;
  p["cell_damping"] = 0.05;
  const Eigen::VectorXcd eig = MakeHamptonLqModel("two-mass-loadcell", p).A.eigenvalues();
  const double mu = 0.5 * 2 / 2.5;
  int found = 0;
  for (Eigen::Index i = 0; i < eig.size(); ++i) {
    if (std::abs(eig(i)) < 1) continue;  // the rigid-body pair near 0
    EXPECT_NEAR(std::abs(eig(i)), std::sqrt(50 / mu), 1e-9);
    EXPECT_NEAR(-eig(i).real() / std::abs(eig(i)), 0.05, 1e-9);
    ++found;
  }
  EXPECT_EQ(found, 2);
}

TEST(HamptonLqTwoMass, PaperIntegralStateIsAnUncontrollableModeAtZero) {
  // w' = [1, 0, c2/k2, m2/k2, m2/k2] has w' A = 0 and w' B = 0: x0 + (c2/k2) x2 + (m2/k2)(x3 + x4)
  // is moved only by d'' (w' E = -m2/k2), whatever the control. Accel: m2 = 0.5, k2 = 50, c2 = 1;
  // load cell: m2 = 2, k2 = 50, c2 = 0.
  struct Case {
    HamptonLqModel model;
    double m2, k2, c2;
  };
  const std::vector<Case> cases = {
      {MakeHamptonLqModel("two-mass-accel", SimpleAccel(1)), 0.5, 50, 1},
      {MakeHamptonLqModel("two-mass-loadcell", SimpleLoadCell(1)), 2, 50, 0}};
  for (const auto& c : cases) {
    Eigen::RowVectorXd w(5);
    w << 1, 0, c.c2 / c.k2, c.m2 / c.k2, c.m2 / c.k2;
    EXPECT_TRUE(MatrixNear(w * c.model.A, Eigen::RowVectorXd::Zero(5), kEntryTol)) << c.model.name;
    EXPECT_NEAR((w * c.model.B)(0), 0.0, kEntryTol) << c.model.name;
    EXPECT_NEAR((w * c.model.E)(0), -c.m2 / c.k2, kEntryTol) << c.model.name;
    EXPECT_LT(PbhConditioning(c.model.A, c.model.B, 0.0), kPbhRankTol) << c.model.name;
  }
}

TEST(HamptonLqModels, EveryDefaultModelIsControllable) {
  // PBH at every eigenvalue (so stabilisable), for the defaults and with the umbilical damping
  // removed (every umbilical mode then marginal).
  for (const ParamMap& overrides : {ParamMap{}, ParamMap{{"damping", 0.0}}}) {
    for (const auto& name : HamptonLqModelNames()) {
      const HamptonLqModel m = MakeHamptonLqModel(name, overrides);
      const Eigen::VectorXcd eig = m.A.eigenvalues();
      for (Eigen::Index i = 0; i < eig.size(); ++i) {
        EXPECT_GT(PbhConditioning(m.A, m.B, eig(i)), kPbhRankTol)
            << name << " at eigenvalue " << eig(i);
      }
    }
  }
}

TEST(HamptonLqSdofAccel, ReproducesMakeHamptonSdofFromCurrentAndWallAcceleration) {
  // The existing plant: u = i, w = d'', outputs [x'', x - d]. Here u = di/dt, so per unit i the
  // responses are s times those per unit u.
  for (const ParamMap& p : {ParamMap{}, kSimple}) {
    const HamptonLqModel m = MakeHamptonLqModel("sdof-accel", p);
    const PlantModel sdof = MakeHamptonSdof(HamptonSdofParamsWithOverrides(p));
    StateSpace disturbance = sdof.plant;
    disturbance.B = sdof.Bw;
    disturbance.D = sdof.Dw;
    StateSpace lq;
    lq.A = m.A;
    lq.B.resize(3, 2);
    lq.B << m.B, m.E;
    lq.C.resize(2, 3);
    lq.C << m.acceleration_row, m.position_row;
    lq.D = Eigen::MatrixXd::Zero(2, 2);
    for (double f : kFrequencies) {
      const Eigen::MatrixXcd g_lq = FrequencyResponse(lq, f);
      const Eigen::MatrixXcd g_u = FrequencyResponse(sdof.plant, f);
      const Eigen::MatrixXcd g_w = FrequencyResponse(disturbance, f);
      for (int out = 0; out < 2; ++out) {
        EXPECT_TRUE(Near(g_lq(out, 0) * S(f), g_u(out, 0), kResponseTol)) << out << " " << f;
        EXPECT_TRUE(Near(g_lq(out, 1), g_w(out, 0), kResponseTol)) << out << " " << f;
      }
    }
  }
}

TEST(HamptonLqSdofAccel, W11OfEquation5bIsTheOuterProductOfTheAccelerationRow) {
  const HamptonLqModel m = MakeHamptonLqModel("sdof-accel", kSimple);
  HamptonLqWeights w;
  w.w11 = w.w22 = 0;
  w.rho = 1;
  const Eigen::MatrixXd W11 = HamptonLqStateWeight(m, w);
  // Eq. (5b) with k/m = 4, c/m = 0.25, alpha/m = 1.5.
  Eigen::Matrix3d expected;
  expected << 16, 1, 6, 1, 0.0625, 0.375, 6, 0.375, 2.25;
  EXPECT_TRUE(MatrixNear(W11, expected, kEntryTol));
  std::mt19937_64 rng(7);
  std::normal_distribution<double> normal;
  for (int trial = 0; trial < 5; ++trial) {
    const Eigen::Vector3d x(normal(rng), normal(rng), normal(rng));
    const double xdd = (m.acceleration_row * x)(0);
    EXPECT_NEAR(x.dot(W11 * x), xdd * xdd, kEntryTol * std::max(1.0, xdd * xdd));
  }
}

TEST(HamptonLqSdofAccel, Equation8bAddsTheRelativeStateWeights) {
  const HamptonLqModel m = MakeHamptonLqModel("sdof-accel", kSimple);
  HamptonLqWeights only_accel;
  only_accel.w11 = only_accel.w22 = 0;
  only_accel.rho = 1;
  HamptonLqWeights w;
  w.w11 = 3;
  w.w22 = 5;
  w.rho = 0.5;
  Eigen::Matrix3d W12 = Eigen::Matrix3d::Zero();
  W12(0, 0) = 3;
  W12(1, 1) = 5;
  EXPECT_TRUE(MatrixNear(HamptonLqStateWeight(m, w),
                         0.5 * HamptonLqStateWeight(m, only_accel) + W12, kEntryTol));
}

TEST(HamptonLqTwoMassAccel, ReadingApproximatesExperimentAccelerationWellBelowResonance) {
  // Calibrated reading -(k2/m2) x2 against x~1'', from the current and from the wall: exactly a
  // second-order low-pass omega_a^2 / (s^2 + 2 zeta omega_a s + omega_a^2), so within
  // 2 zeta f / f_a of 1 well below f_a = 100 Hz.
  const HamptonLqModel m = MakeHamptonLqModel("two-mass-accel");
  const double fa = 100, zeta = 0.7, wa = 2 * M_PI * fa;
  Eigen::RowVectorXd reading = Eigen::RowVectorXd::Zero(4);
  reading(1) = -wa * wa;
  for (double f : {0.2, 1.0, 5.0, 10.0}) {
    const cd s = S(f);
    const cd lowpass = wa * wa / (s * s + 2 * zeta * wa * s + wa * wa);
    const cd from_u = (reading.cast<cd>() * Resolvent(m.A, m.B, s))(0) / AccelerationPerInput(m, s);
    const cd from_d =
        (reading.cast<cd>() * Resolvent(m.A, m.E, s))(0) * s * s / AccelerationPerWall(m, s);
    EXPECT_TRUE(Near(from_u, lowpass, kResponseTol)) << f;
    EXPECT_TRUE(Near(from_d, lowpass, kResponseTol)) << f;
    EXPECT_LT(std::abs(from_u - 1.0), kAccelErrorFactor * zeta * f / fa) << f;
  }
}

TEST(HamptonLqTwoMassLoadCell, CellDeflectionIsProportionalToExperimentAcceleration) {
  // Undamped cell (the default): -(k2/m2) x2 is exactly s^2 times the experiment position.
  const HamptonLqModel m = MakeHamptonLqModel("two-mass-loadcell");
  const double g = m.parameters.at("cell_stiffness") / m.parameters.at("mass");
  Eigen::RowVectorXd reading = Eigen::RowVectorXd::Zero(4);
  reading(1) = -g;
  for (double f : kFrequencies) {
    const cd s = S(f);
    const cd from_u = (reading.cast<cd>() * Resolvent(m.A, m.B, s))(0);
    const cd from_d = (reading.cast<cd>() * Resolvent(m.A, m.E, s))(0) * s * s;
    EXPECT_TRUE(Near(from_u, s * s * PositionPerInput(m, s), kResponseTol)) << f;
    EXPECT_TRUE(Near(from_d, s * s * Transmissibility(m, s), kResponseTol)) << f;
  }
}

TEST(HamptonLqModels, SingleMassPassiveTransmissibilityIsTheSpringDamperIsolator) {
  for (const ParamMap& p : {ParamMap{}, kSimple}) {
    for (const std::string name : {"sdof", "sdof-relative", "sdof-accel"}) {
      const HamptonLqModel model = MakeHamptonLqModel(name, p);
      const double m = model.parameters.at("mass"), k = model.parameters.at("stiffness"),
                   c = model.parameters.at("damping");
      for (double f : kFrequencies) {
        const cd s = S(f);
        EXPECT_TRUE(
            Near(Transmissibility(model, s), (k + c * s) / (m * s * s + c * s + k), kResponseTol))
            << name << " " << f;
      }
    }
  }
}

TEST(HamptonLqModels, TwoMassPassiveTransmissibilityIsTheChainClosedForm) {
  // wall -Z1- m1 -Z2- m2: X1/D = Z1 / (m1 s^2 + Z1 + Z2 m2 s^2 / (m2 s^2 + Z2)),
  // X2/X1 = Z2 / (m2 s^2 + Z2). The experiment is m1 (accelerometer) or m2 (load cell).
  const double m1a = 2, m2a = 0.5, k2a = 50, c2a = 1;  // SimpleAccel
  const double m1l = 0.5, m2l = 2, k2l = 50, c2l = 0;  // SimpleLoadCell
  const double k1 = 8, c1 = 0.5;
  const HamptonLqModel accel = MakeHamptonLqModel("two-mass-accel", SimpleAccel());
  const HamptonLqModel cell = MakeHamptonLqModel("two-mass-loadcell", SimpleLoadCell());
  for (double f : kFrequencies) {
    const cd s = S(f), z1 = k1 + c1 * s;
    const cd za = k2a + c2a * s, zl = k2l + c2l * s;
    const cd x1a = z1 / (m1a * s * s + z1 + za * m2a * s * s / (m2a * s * s + za));
    const cd x1l = z1 / (m1l * s * s + z1 + zl * m2l * s * s / (m2l * s * s + zl));
    EXPECT_TRUE(Near(Transmissibility(accel, s), x1a, kResponseTol)) << f;
    EXPECT_TRUE(Near(Transmissibility(cell, s), x1l * zl / (m2l * s * s + zl), kResponseTol)) << f;
  }
}

TEST(HamptonLqModels, AccelerationOutputIsTheSecondDerivativeOfThePositionOutput) {
  for (const auto& models : {AllDefaultModels(), AllSimpleModels()}) {
    for (const auto& m : models) {
      for (double f : kFrequencies) {
        const cd s = S(f);
        EXPECT_TRUE(Near(AccelerationPerInput(m, s), s * s * PositionPerInput(m, s), kResponseTol))
            << m.name << " " << f;
        EXPECT_TRUE(Near(AccelerationPerWall(m, s), s * s * Transmissibility(m, s), kResponseTol))
            << m.name << " " << f;
      }
    }
  }
}

TEST(HamptonLqModels, EverySingleMassModelHasTheSameCurrentToPositionTransfer) {
  // Per unit current, with the wall still: x / i = -alpha / (m s^2 + c s + k).
  for (const std::string name : {"sdof", "sdof-relative", "sdof-accel"}) {
    const HamptonLqModel m = MakeHamptonLqModel(name, kSimple);
    for (double f : kFrequencies) {
      const cd s = S(f);
      const cd per_current = PositionPerInput(m, s) / CurrentPerInput(m, s);
      EXPECT_TRUE(Near(per_current, -3.0 / (2.0 * s * s + 0.5 * s + 8.0), kResponseTol))
          << name << " " << f;
    }
  }
}

TEST(HamptonLqModels, CurrentOutputIsTheInputOrItsIntegral) {
  for (const auto& m : AllDefaultModels()) {
    for (double f : kFrequencies) {
      const cd s = S(f);
      const cd expected = m.name == "sdof-accel" ? 1.0 / s : cd(1.0);
      EXPECT_TRUE(Near(CurrentPerInput(m, s), expected, kResponseTol)) << m.name << " " << f;
    }
  }
}

TEST(HamptonLqModels, NamesAndUnitsCoverEveryState) {
  for (const auto& m : AllDefaultModels()) {
    const size_t n = static_cast<size_t>(m.A.rows());
    EXPECT_EQ(m.state_names.size(), n) << m.name;
    EXPECT_EQ(m.state_units.size(), n) << m.name;
    EXPECT_FALSE(m.description.empty()) << m.name;
    EXPECT_FALSE(m.disturbance_name.empty()) << m.name;
    EXPECT_EQ(m.E.cols(), 1) << m.name;
    EXPECT_EQ(m.B.cols(), 1) << m.name;
  }
}

TEST(HamptonLqWeights, SingleMassScalarWeightsAreTheDiagonalOfEquation53) {
  HamptonLqWeights w;
  w.w11 = 2;
  w.w22 = 7;
  for (const std::string name : {"sdof", "sdof-relative"}) {
    const Eigen::MatrixXd W1 = HamptonLqStateWeight(MakeHamptonLqModel(name), w);
    EXPECT_TRUE(MatrixNear(W1, Eigen::Vector2d(2, 7).asDiagonal().toDenseMatrix(), 0.0)) << name;
  }
}

TEST(HamptonLqWeights, TwoMassWeightsRelativePositionVelocityAndTheSensorReading) {
  // x' W1 x = w11 x1^2 + w22 x3^2 + rho (k2/m2 x2)^2, with or without x0 in front.
  std::mt19937_64 rng(11);
  std::normal_distribution<double> normal;
  HamptonLqWeights w;
  w.w11 = 2;
  w.w22 = 3;
  w.rho = 0.25;
  for (int integral : {0, 1}) {
    const std::vector<std::pair<HamptonLqModel, double>> cases = {
        {MakeHamptonLqModel("two-mass-accel", SimpleAccel(integral)), 50 / 0.5},
        {MakeHamptonLqModel("two-mass-loadcell", SimpleLoadCell(integral)), 50 / 2.0}};
    for (const auto& [m, g] : cases) {
      const Eigen::MatrixXd W1 = HamptonLqStateWeight(m, w);
      const Eigen::Index o = integral;
      Eigen::VectorXd x(m.A.rows());
      for (Eigen::Index i = 0; i < x.size(); ++i) x(i) = normal(rng);
      const double expected =
          2 * x(o) * x(o) + 3 * x(o + 2) * x(o + 2) + 0.25 * (g * x(o + 1)) * (g * x(o + 1));
      EXPECT_NEAR(x.dot(W1 * x), expected, kEntryTol * expected) << m.name << " " << integral;
      EXPECT_TRUE(W1.isDiagonal(0.0)) << m.name;
    }
  }
}

TEST(HamptonLqWeights, DiagonalReplacesTheScalarPlacementAndRhoStillAdds) {
  const HamptonLqModel m = MakeHamptonLqModel("sdof-accel", kSimple);
  HamptonLqWeights w;
  w.w11 = 100;  // ignored: the diagonal replaces it
  w.diagonal = {1, 2, 3};
  EXPECT_TRUE(MatrixNear(HamptonLqStateWeight(m, w),
                         Eigen::Vector3d(1, 2, 3).asDiagonal().toDenseMatrix(), 0.0));
  w.rho = 2;
  HamptonLqWeights only_accel;
  only_accel.w11 = only_accel.w22 = 0;
  only_accel.rho = 2;
  EXPECT_TRUE(MatrixNear(
      HamptonLqStateWeight(m, w),
      Eigen::Vector3d(1, 2, 3).asDiagonal().toDenseMatrix() + HamptonLqStateWeight(m, only_accel),
      kEntryTol));
}

TEST(HamptonLqWeights, PaperUnitWeightsGiveTheSameCostForTheSamePhysicalState) {
  // The paper's model in ft, slug, lbf (mass in slugs, k in lbf/ft, ...) with the paper's weights
  // against the SI model with converted weights: x_si' W_si x_si = x_ft' W_ft x_ft.
  const double slug = kPoundForce / kFoot;  // kg per slug
  const ParamMap paper = {
      {"mass", 100 * kPoundMass / slug}, {"stiffness", 0.3}, {"damping", 0.000622}, {"alpha", 5.0}};
  HamptonLqWeights w;
  w.w11 = 10;
  w.w22 = 0.1;
  w.w3 = 0.01;
  std::mt19937_64 rng(3);
  std::normal_distribution<double> normal;
  for (const std::string name : {"sdof", "sdof-relative", "sdof-accel", "two-mass-accel"}) {
    ParamMap paper_params = paper;
    if (name == "two-mass-accel") paper_params["accel_mass"] = 0.05 / slug;
    const HamptonLqModel si = MakeHamptonLqModel(name);
    const HamptonLqModel ft = MakeHamptonLqModel(name, paper_params);
    HamptonLqWeights wr = w;
    wr.rho = (name == "sdof-accel" || name == "two-mass-accel") ? 3.0 : 0.0;
    const Eigen::MatrixXd W_si = HamptonLqStateWeight(si, HamptonLqWeightsFromPaperUnits(si, wr));
    const Eigen::MatrixXd W_ft = HamptonLqStateWeight(ft, wr);
    Eigen::VectorXd x_si(si.A.rows()), x_ft(si.A.rows());
    for (Eigen::Index i = 0; i < x_si.size(); ++i) {
      x_si(i) = normal(rng);
      x_ft(i) = si.state_units[static_cast<size_t>(i)] == "A" ? x_si(i) : x_si(i) / kFoot;
    }
    const double cost_ft = x_ft.dot(W_ft * x_ft);
    EXPECT_NEAR(x_si.dot(W_si * x_si), cost_ft, kCostTol * cost_ft) << name;
  }
}

TEST(HamptonLqWeights, PaperUnitConversionLeavesControlAndCurrentWeights) {
  const HamptonLqModel m = MakeHamptonLqModel("sdof-accel");
  HamptonLqWeights w;
  w.w3 = 0.1;
  w.diagonal = {1, 1, 4};
  const HamptonLqWeights si = HamptonLqWeightsFromPaperUnits(m, w);
  EXPECT_EQ(si.w3, 0.1);
  EXPECT_EQ(si.diagonal[2], 4.0);  // the current state, A in both systems
  EXPECT_NEAR(si.diagonal[0], 1 / (0.3048 * 0.3048), kEntryTol);
  EXPECT_NEAR(si.w11, 1 / (0.3048 * 0.3048), kEntryTol);
}

TEST(HamptonLqErrors, UnknownModelListsTheValidNames) {
  ExpectErrorNaming([] { MakeHamptonLqModel("sdof-acel"); }, ErrorKind::kUsage, "sdof-acel");
  ExpectErrorNaming([] { MakeHamptonLqModel("three-mass"); }, ErrorKind::kUsage,
                    "sdof, sdof-relative, sdof-accel, two-mass-accel, two-mass-loadcell");
}

TEST(HamptonLqErrors, UnknownParameterListsTheValidOnes) {
  ExpectErrorNaming(
      [] {
        MakeHamptonLqModel("sdof", {{"accel_mass", 1.0}});
      },
      ErrorKind::kUsage, "valid parameters: mass, stiffness, damping, alpha");
  ExpectErrorNaming(
      [] {
        MakeHamptonLqModel("two-mass-loadcell", {{"fs", 1000.0}});
      },
      ErrorKind::kUsage, "'fs'");
}

TEST(HamptonLqErrors, NonPhysicalParameterIsNamed) {
  struct Case {
    const char* model;
    const char* parameter;
    double value;
  };
  for (const Case& c :
       {Case{"sdof-accel", "mass", -1.0}, Case{"two-mass-accel", "accel_frequency", 0.0},
        Case{"two-mass-loadcell", "cell_damping", -0.1},
        Case{"two-mass-accel", "integral_state", 2.0}, Case{"sdof", "damping", NAN}}) {
    SCOPED_TRACE(std::string(c.model) + ": " + c.parameter);
    ExpectErrorNaming(
        [&] {
          MakeHamptonLqModel(c.model, {{c.parameter, c.value}});
        },
        ErrorKind::kUsage, c.parameter);
  }
}

TEST(HamptonLqErrors, RhoOnAModelWithoutAccelerationStateIsNamed) {
  HamptonLqWeights w;
  w.rho = 1;
  for (const std::string name : {"sdof", "sdof-relative"}) {
    ExpectErrorNaming([&] { HamptonLqStateWeight(MakeHamptonLqModel(name), w); }, ErrorKind::kUsage,
                      "rho");
  }
}

TEST(HamptonLqErrors, BadWeightsAreNamed) {
  const HamptonLqModel m = MakeHamptonLqModel("sdof-accel");
  HamptonLqWeights w;
  w.w22 = -1;
  ExpectErrorNaming([&] { HamptonLqStateWeight(m, w); }, ErrorKind::kUsage, "w22");
  w = {};
  w.w3 = 0;
  ExpectErrorNaming([&] { HamptonLqStateWeight(m, w); }, ErrorKind::kUsage, "w3");
  w = {};
  w.diagonal = {1, 2};
  ExpectErrorNaming([&] { HamptonLqStateWeight(m, w); }, ErrorKind::kUsage, "diagonal");
  ExpectErrorNaming([&] { HamptonLqWeightsFromPaperUnits(m, w); }, ErrorKind::kUsage, "diagonal");
  w.diagonal = {1, -2, 0};
  ExpectErrorNaming([&] { HamptonLqStateWeight(m, w); }, ErrorKind::kUsage, "diagonal[1]");
}

}  // namespace
}  // namespace vibiso
