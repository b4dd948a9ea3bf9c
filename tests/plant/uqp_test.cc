#include "vibiso/plant/uqp.h"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <complex>
#include <vector>

#include "plant_test_util.h"
#include "test_util.h"
#include "vibiso/plant/frequency_response.h"

namespace vibiso {
namespace {

using cd = std::complex<double>;
using testing::MatrixNear;

// Matrix products of O(1e5) entries: rounding is ~1e-16 relative to the largest entry.
constexpr double kUqpAssemblyTol = 1e-10;
// Eigenvalues of a 38 x 38 non-symmetric A vs a symmetric-definite solver: ~1e-9 relative.
constexpr double kUqpEigTol = 1e-7;
// Steady state via an LU solve of A (cond ~1e8 from the 4.5 Hz vs 40 Hz spread): 1e-6 relative.
constexpr double kStaticTol = 1e-6;

std::vector<double> Sorted(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v;
}

TEST(Uqp, HasSixPiezoInputsSixGeophoneOutputsAndOneShakerSource) {
  const PlantModel m = MakeUqp();
  EXPECT_EQ(m.plant.inputs(), 6);
  EXPECT_EQ(m.plant.outputs(), 6);
  EXPECT_EQ(m.plant.states(), 38);
  EXPECT_EQ(m.Bw.cols(), 1);
  EXPECT_EQ(m.disturbance_units[0], "N");
  EXPECT_EQ(m.plant.input_units[0], "V");
  EXPECT_EQ(m.plant.output_units[0], "V");
  EXPECT_EQ(m.plant.state_names.size(), 38u);
  EXPECT_EQ(m.default_fs, 2000.0);
}

TEST(Uqp, ActuatorLimitComesFromTheStroke) {
  const PlantModel m = MakeUqp();
  // +-10 V of command spans the 50 um stroke at 2.5 um/V.
  EXPECT_DOUBLE_EQ(m.actuator_limit, 10.0);
  UqpParams p;
  p.piezo_stroke = 20e-6;
  EXPECT_DOUBLE_EQ(MakeUqp(p).actuator_limit, 4.0);
}

TEST(Uqp, StrutsFormThreeOrthogonalPairsOfEqualLength) {
  const UqpStructure s = MakeUqpStructure();
  for (int i = 0; i < 6; ++i) {
    int parallel = 0, orthogonal = 0;
    for (int j = 0; j < 6; ++j) {
      if (j == i) continue;
      const double dot = s.J.row(i).head<3>().dot(s.J.row(j).head<3>());
      if (std::abs(std::abs(dot) - 1) < kUqpAssemblyTol) ++parallel;
      if (std::abs(dot) < kUqpAssemblyTol) ++orthogonal;
    }
    EXPECT_EQ(parallel, 1) << "strut " << i;
    EXPECT_EQ(orthogonal, 4) << "strut " << i;
  }
}

TEST(Uqp, StiffnessMatricesAreSymmetricPositiveDefinite) {
  const UqpStructure s = MakeUqpStructure();
  for (const Eigen::MatrixXd* k : {&s.K_payload, &s.K, &s.M}) {
    EXPECT_TRUE(MatrixNear(*k, k->transpose(), kUqpAssemblyTol * k->cwiseAbs().maxCoeff()));
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(*k);
    EXPECT_GT(es.eigenvalues().minCoeff(), 0.0);
  }
}

TEST(Uqp, CubicConfigurationDecouplesTranslationFromRotation) {
  UqpParams p;
  const UqpStructure s = MakeUqpStructure(p);
  const double k = p.strut_stiffness, L = p.cube_edge;
  // Derived in docs/plants.md: K_p = k J^T J = diag(2k, 2k, 2k, k L^2/2, k L^2/2, 2 k L^2).
  Eigen::VectorXd expected(6);
  expected << 2 * k, 2 * k, 2 * k, k * L * L / 2, k * L * L / 2, 2 * k * L * L;
  EXPECT_TRUE(MatrixNear(s.K_payload, Eigen::MatrixXd(expected.asDiagonal()), kUqpAssemblyTol * k));
}

TEST(Uqp, UndampedEigenfrequenciesEqualTheGeneralizedEigenproblem) {
  UqpParams p;
  p.strut_damping = 0;
  p.bus_mount_damping = 0;
  p.shaker_damping = 0;
  const UqpStructure s = MakeUqpStructure(p);
  const Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> ges(s.K, s.M);
  std::vector<double> expected;
  for (Eigen::Index i = 0; i < ges.eigenvalues().size(); ++i) {
    expected.push_back(std::sqrt(ges.eigenvalues()(i)));
  }
  const Eigen::VectorXcd eig = MakeUqp(p).plant.A.eigenvalues();
  std::vector<double> undamped;
  for (Eigen::Index i = 0; i < eig.size(); ++i) {
    // Mechanical modes sit on the axis; the geophones' own poles (zeta 0.34) do not.
    if (eig(i).imag() > 0 && std::abs(eig(i).real()) < kUqpEigTol * std::abs(eig(i))) {
      undamped.push_back(eig(i).imag());
    }
  }
  ASSERT_EQ(undamped.size(), expected.size());
  undamped = Sorted(undamped);
  expected = Sorted(expected);
  for (size_t i = 0; i < expected.size(); ++i) {
    EXPECT_NEAR(undamped[i], expected[i], kUqpEigTol * expected[i]) << "mode " << i;
  }
}

TEST(Uqp, PayloadSuspensionModesAreInTheTensOfHz) {
  const UqpStructure s = MakeUqpStructure();
  const Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> ges(s.K_payload,
                                                                      s.M.topLeftCorner(6, 6));
  for (Eigen::Index i = 0; i < 6; ++i) {
    const double f = std::sqrt(ges.eigenvalues()(i)) / (2 * M_PI);
    EXPECT_GT(f, 10.0);
    EXPECT_LT(f, 100.0);
  }
}

TEST(Uqp, AllPolesAreStableAndLightlyDamped) {
  const Eigen::VectorXcd eig = MakeUqp().plant.A.eigenvalues();
  for (Eigen::Index i = 0; i < eig.size(); ++i) {
    EXPECT_LT(eig(i).real(), 0.0);
    const double zeta = -eig(i).real() / std::abs(eig(i));
    EXPECT_LT(zeta, 0.35);  // geophones 0.34, shaker 0.2, structure a few %
  }
}

TEST(Uqp, GeophonesHaveZeroDcGain) {
  const PlantModel m = MakeUqp();
  const Eigen::MatrixXcd g0 = FrequencyResponse(m.plant, 0.0);
  const Eigen::MatrixXcd g30 = FrequencyResponse(m.plant, 30.0);
  EXPECT_LT(g0.cwiseAbs().maxCoeff(), 1e-12 * g30.cwiseAbs().maxCoeff());
}

TEST(Uqp, GeophoneOutputIsFilteredStrutVelocity) {
  // Independent of the state-space assembly: from the mechanical impedance
  // Z = K + j w C - w^2 M, strut velocities v = j w J q, geophone y = S s^2/(s^2 + ...) v.
  UqpParams p;
  const UqpStructure s = MakeUqpStructure(p);
  const PlantModel m = MakeUqp(p);
  const double wg = 2 * M_PI * p.geophone_frequency;
  testing::ExpectResponseFromImpedance(
      m.plant, s, {2.0, 20.0, 41.0, 150.0}, kStaticTol, [&](double w, const Eigen::MatrixXcd& Z) {
        const cd jw(0, w);
        const Eigen::MatrixXcd q = Z.partialPivLu().solve(s.F_u.cast<cd>());
        const cd filter = p.geophone_sensitivity * jw * jw /
                          (jw * jw + 2 * p.geophone_damping * wg * jw + wg * wg);
        return Eigen::MatrixXcd(filter * jw * s.J.cast<cd>() * q.topRows(6));
      });
}

TEST(Uqp, StaticCommandDisplacesPayloadByKInverseJTransposeKDelta) {
  UqpParams p;
  const UqpStructure s = MakeUqpStructure(p);
  const PlantModel m = MakeUqp(p);
  Eigen::VectorXd u(6);
  u << 1.0, -2.0, 0.5, 3.0, 0.0, -1.0;  // V
  const Eigen::VectorXd x = -m.plant.A.partialPivLu().solve(m.plant.B * u);
  const Eigen::VectorXd delta = p.piezo_gain * u;
  const Eigen::VectorXd expected =
      s.K_payload.ldlt().solve(s.J.transpose() * (p.strut_stiffness * delta));
  // The actuators are internal forces: the bus and the shaker stay put.
  EXPECT_TRUE(MatrixNear(x.head(6), expected, kStaticTol * expected.cwiseAbs().maxCoeff()));
  EXPECT_LT(x.segment(6, 7).cwiseAbs().maxCoeff(), kStaticTol * expected.cwiseAbs().maxCoeff());
  EXPECT_EQ(m.plant.state_names[0], "payload_x");
  EXPECT_EQ(m.plant.state_names[6], "bus_x");
}

TEST(Uqp, ShakerDisturbanceReachesEverySensor) {
  const PlantModel m = MakeUqp();
  const Eigen::MatrixXcd g = FrequencyResponse(testing::DisturbancePath(m), 40.0);
  for (int i = 0; i < 6; ++i) EXPECT_GT(std::abs(g(i, 0)), 1e-4) << "geophone " << i;  // V/N
}

TEST(Uqp, ReportsEveryParameter) {
  const PlantModel m = MakeUqp();
  EXPECT_EQ(m.parameters.size(), 22u);
  EXPECT_EQ(m.parameters.at("payload_mass"), 15.0);
  EXPECT_EQ(m.parameters.at("geophone_sensitivity"), 32.0);
}

}  // namespace
}  // namespace vibiso
