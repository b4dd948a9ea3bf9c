#include "vibiso/plant/naval_mount.h"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <cmath>

#include "plant_test_util.h"
#include "test_util.h"
#include "vibiso/plant/c2d.h"
#include "vibiso/plant/frequency_response.h"

namespace vibiso {
namespace {

using cd = std::complex<double>;
using testing::MatrixNear;

// Eigenvalues of a 12 x 12 A vs the symmetric-definite generalized solver.
constexpr double kNavalEigTol = 1e-9;
constexpr double kNavalAssemblyTol = 1e-10;
// Table 1 of Hatonen et al. 2007, sorted descending (the paper prints l_5 = 0.004 before l_6 =
// 0.098). The defaults were fitted to it (tests/plant/naval_mount_fit.cc) for the continuous and
// the ZOH plant at once: each eigenvalue is within 1 % of the paper's after rounding the fitted
// parameters to 4 digits. The requirement is 5 % each; the hand-tuned plant of earlier
// sessions was 12-35 % off and fails this.
constexpr double kTable1RelTol = 0.05;
constexpr double kTable1[] = {607.455, 56.669, 3.351, 0.600, 0.098, 0.004};  // sorted

Eigen::VectorXd GGStarEigenvalues(const StateSpace& sys, double f) {
  const Eigen::MatrixXcd g = FrequencyResponse(sys, f);
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXcd> es(g * g.adjoint());
  return es.eigenvalues().reverse();  // descending
}

double Decades(const Eigen::VectorXd& e) { return std::log10(e(0) / e(e.size() - 1)); }

TEST(NavalMount, IsSixBySixWithMachineryDisturbance) {
  const PlantModel m = MakeNavalMount();
  EXPECT_EQ(m.plant.inputs(), 6);
  EXPECT_EQ(m.plant.outputs(), 6);
  EXPECT_EQ(m.plant.states(), 24);
  EXPECT_EQ(m.Bw.cols(), 3);
  EXPECT_DOUBLE_EQ(m.actuator_limit, 1.5);  // 30 N rated / 20 N/V
}

TEST(NavalMount, FundamentalResonanceIsAt60Hz) {
  const NavalMountStructure s = MakeNavalMountStructure();
  const Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> ges(s.K, s.M);
  EXPECT_NEAR(std::sqrt(ges.eigenvalues().minCoeff()) / (2 * M_PI), 60.0, kNavalEigTol * 60);
  // Stiffness-proportional damping keeps |lambda| = w_n; zeta = eta / 2 at 60 Hz.
  const Eigen::VectorXcd eig = MakeNavalMount().plant.A.eigenvalues();
  Eigen::Index lowest = 0;
  eig.cwiseAbs().minCoeff(&lowest);
  EXPECT_NEAR(std::abs(eig(lowest)) / (2 * M_PI), 60.0, kNavalEigTol * 60);
  EXPECT_NEAR(-eig(lowest).real() / std::abs(eig(lowest)), NavalMountParams{}.mount_loss_factor / 2,
              kNavalEigTol);
}

TEST(NavalMount, OtherModesLieAboveTheFundamental) {
  const NavalMountStructure s = MakeNavalMountStructure();
  const Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> ges(s.K, s.M);
  const Eigen::VectorXd f = ges.eigenvalues().cwiseSqrt() / (2 * M_PI);
  for (Eigen::Index i = 1; i < 6; ++i) EXPECT_GT(f(i), 65.0) << "mode " << i;
}

TEST(NavalMount, MassAndStiffnessAreSymmetricPositiveDefinite) {
  const NavalMountStructure s = MakeNavalMountStructure();
  for (const Eigen::MatrixXd* k : {&s.K, &s.M}) {
    EXPECT_TRUE(MatrixNear(*k, k->transpose(), kNavalAssemblyTol * k->cwiseAbs().maxCoeff()));
    EXPECT_GT(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(*k).eigenvalues().minCoeff(), 0.0);
  }
}

TEST(NavalMount, GGStarAt60HzSpansMoreThanFourDecadesContinuous) {
  const Eigen::VectorXd e = GGStarEigenvalues(MakeNavalMount().plant, 60.0);
  EXPECT_GE(Decades(e), 4.0);
}

TEST(NavalMount, GGStarAt60HzSpansMoreThanFourDecadesDiscrete) {
  const PlantModel m = MakeNavalMount();
  const Eigen::VectorXd e = GGStarEigenvalues(DiscretizeZoh(m.plant, 1.0 / m.default_fs), 60.0);
  EXPECT_GE(Decades(e), 4.0);
}

TEST(NavalMount, GGStarAt60HzMatchesPaperTable1WithinFivePercentEach) {
  const Eigen::VectorXd e = GGStarEigenvalues(MakeNavalMount().plant, 60.0);
  for (int i = 0; i < 6; ++i) {
    EXPECT_NEAR(e(i) / kTable1[i], 1.0, kTable1RelTol)
        << "eigenvalue " << i + 1 << ": " << e(i) << " vs " << kTable1[i];
  }
}

TEST(NavalMount, GGStarAt60HzOfTheSampledPlantMatchesPaperTable1WithinFivePercentEach) {
  // What synthesize and replay see: the plant sampled (ZOH) at its 2400 Hz default rate.
  const PlantModel m = MakeNavalMount();
  const Eigen::VectorXd e = GGStarEigenvalues(DiscretizeZoh(m.plant, 1.0 / m.default_fs), 60.0);
  for (int i = 0; i < 6; ++i) {
    EXPECT_NEAR(e(i) / kTable1[i], 1.0, kTable1RelTol)
        << "eigenvalue " << i + 1 << ": " << e(i) << " vs " << kTable1[i];
  }
}

TEST(NavalMount, FittedParametersArePhysical) {
  // The fit moved within physical bounds; check the result still describes a flat raft on a
  // compact mount: positive inertias obeying the triangle inequality, the largest about z, a loss
  // factor of a rubber, stingers attached under a 1.0 x 0.7 m raft.
  const NavalMountParams p;
  EXPECT_GT(p.raft_ixx, 0.0);
  EXPECT_LT(p.raft_izz, p.raft_ixx + p.raft_iyy);
  EXPECT_GE(p.raft_izz, std::max(p.raft_ixx, p.raft_iyy));
  EXPECT_GT(p.mount_loss_factor, 0.05);
  EXPECT_LT(p.mount_loss_factor, 0.3);
  // The stingers' raft ends lie under the 1.0 x 0.7 m raft.
  EXPECT_LT(p.footprint_stretch * p.top_radius, 0.5);
  EXPECT_LT(p.top_radius, 0.35);
  const NavalMountStructure s = MakeNavalMountStructure(p);
  EXPECT_GT(s.vertical_stiffness, 0.0);
  EXPECT_GT(s.C.diagonal().minCoeff(), 0.0);
}

TEST(NavalMount, SteeperLegsImproveConditioning) {
  // The physical cause of the spread: shallow stingers have little vertical/rocking authority.
  NavalMountParams steep;
  steep.leg_elevation = 60.0;
  EXPECT_LT(Decades(GGStarEigenvalues(MakeNavalMount(steep).plant, 60.0)),
            Decades(GGStarEigenvalues(MakeNavalMount().plant, 60.0)) - 0.5);
}

TEST(NavalMount, StingersRiseAtTheLegElevation) {
  NavalMountParams p;
  const NavalMountStructure s = MakeNavalMountStructure(p);
  for (int i = 0; i < 6; ++i) {
    EXPECT_NEAR(s.J.row(i).head<3>().norm(), 1.0, kNavalAssemblyTol);
    EXPECT_NEAR(s.J(i, 2), std::sin(p.leg_elevation * M_PI / 180), kNavalAssemblyTol);
  }
  EXPECT_GT(Eigen::FullPivLU<Eigen::MatrixXd>(s.J).rank(), 5);  // controls all six DOF
}

TEST(NavalMount, AccelerometersReadZeroAtDcAndThePlantIsStrictlyProper) {
  const PlantModel m = MakeNavalMount();
  EXPECT_LT(FrequencyResponse(m.plant, 0.0).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_EQ(m.plant.D, Eigen::MatrixXd::Zero(6, 6));
  EXPECT_EQ(m.Dw, Eigen::MatrixXd::Zero(6, 3));
}

TEST(NavalMount, ResponseMatchesMechanicalImpedanceThroughTheFilter) {
  // Independent of the state-space assembly: G = H_aa(jw) (-w^2) S_a g_f J Z(jw)^-1 J^T.
  NavalMountParams p;
  const PlantModel m = MakeNavalMount(p);
  const NavalMountStructure s = MakeNavalMountStructure(p);
  const double wc = 2 * M_PI * p.antialias_frequency;
  testing::ExpectResponseFromImpedance(
      m.plant, s, {10.0, 60.0, 200.0, 900.0}, 1e-9, [&](double w, const Eigen::MatrixXcd& Z) {
        const cd jw(0, w);
        const cd h = wc * wc / (jw * jw + std::sqrt(2.0) * wc * jw + wc * wc);
        return Eigen::MatrixXcd(h * (-w * w) * p.accelerometer_sensitivity *
                                p.shaker_force_constant * s.J.cast<cd>() *
                                Z.partialPivLu().solve(s.J.transpose().cast<cd>()));
      });
}

TEST(NavalMount, DefaultRateHasWholeSamplesPer60HzPeriod) {
  const double fs = MakeNavalMount().default_fs;
  EXPECT_EQ(fs, 2400.0);
  EXPECT_EQ(std::fmod(fs, 60.0), 0.0);
}

TEST(NavalMount, MachineryDisturbanceReachesEverySensor) {
  const PlantModel m = MakeNavalMount();
  const Eigen::MatrixXcd g = FrequencyResponse(testing::DisturbancePath(m), 60.0);
  for (int i = 0; i < 6; ++i) EXPECT_GT(g.row(i).cwiseAbs().maxCoeff(), 1e-3) << i;  // V/N
}

}  // namespace
}  // namespace vibiso
