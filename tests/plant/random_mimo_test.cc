#include "vibiso/plant/random_mimo.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>

#include "test_util.h"
#include "vibiso/core/error.h"

namespace vibiso {
namespace {

using testing::ExpectErrorNaming;

// Eigenvalues of a similarity-transformed modal matrix (cond(T) <= 4) are recovered to ~1e-12
// relative; 1e-9 leaves room and is far below the width of any parameter range tested.
constexpr double kModalEigTol = 1e-9;

TEST(RandomMimo, IsDeterministicForASeed) {
  RandomMimoParams p;
  p.seed = 123;
  const PlantModel a = MakeRandomMimo(p);
  const PlantModel b = MakeRandomMimo(p);
  EXPECT_EQ(a.plant.A, b.plant.A);
  EXPECT_EQ(a.plant.B, b.plant.B);
  EXPECT_EQ(a.plant.C, b.plant.C);
  EXPECT_EQ(a.Bw, b.Bw);
}

TEST(RandomMimo, DifferentSeedsGiveDifferentPlants) {
  RandomMimoParams p;
  p.seed = 1;
  const PlantModel a = MakeRandomMimo(p);
  p.seed = 2;
  const PlantModel b = MakeRandomMimo(p);
  EXPECT_NE(a.plant.A, b.plant.A);
}

TEST(RandomMimo, HasRequestedSizes) {
  RandomMimoParams p;
  p.states = 11;
  p.inputs = 4;
  p.outputs = 3;
  p.disturbances = 2;
  const PlantModel m = MakeRandomMimo(p);
  m.plant.Validate("random-mimo");
  EXPECT_EQ(m.plant.states(), 11);
  EXPECT_EQ(m.plant.inputs(), 4);
  EXPECT_EQ(m.plant.outputs(), 3);
  EXPECT_EQ(m.Bw.rows(), 11);
  EXPECT_EQ(m.Bw.cols(), 2);
  EXPECT_EQ(m.Dw.rows(), 3);
  EXPECT_EQ(m.Dw.cols(), 2);
  EXPECT_EQ(m.disturbance_names.size(), 2u);
  EXPECT_TRUE(m.plant.continuous());
  EXPECT_EQ(m.plant.D, Eigen::MatrixXd::Zero(3, 4));
}

TEST(RandomMimo, ModesLieInTheDocumentedRanges) {
  RandomMimoParams p;
  p.states = 21;
  p.f_min = 20;
  p.f_max = 80;
  p.zeta_min = 0.02;
  p.zeta_max = 0.05;
  for (std::uint64_t seed : {1u, 2u, 3u, 4u}) {
    p.seed = seed;
    const Eigen::VectorXcd eig = MakeRandomMimo(p).plant.A.eigenvalues();
    int real_poles = 0;
    for (Eigen::Index i = 0; i < eig.size(); ++i) {
      const double wn = std::abs(eig(i));
      const double f = wn / (2 * M_PI);
      EXPECT_GE(f, p.f_min * (1 - kModalEigTol));
      EXPECT_LE(f, p.f_max * (1 + kModalEigTol));
      EXPECT_LT(eig(i).real(), 0.0);
      if (std::abs(eig(i).imag()) < kModalEigTol * wn) {
        ++real_poles;
        continue;
      }
      const double zeta = -eig(i).real() / wn;
      EXPECT_GE(zeta, p.zeta_min - kModalEigTol);
      EXPECT_LE(zeta, p.zeta_max + kModalEigTol);
    }
    EXPECT_EQ(real_poles, 1);
  }
}

TEST(RandomMimo, RejectsInvertedFrequencyRange) {
  RandomMimoParams p;
  p.f_min = 100;
  p.f_max = 10;
  EXPECT_THROW(MakeRandomMimo(p), Error);
}

TEST(RandomMimo, RejectsZeroStates) {
  RandomMimoParams p;
  p.states = 0;
  ExpectErrorNaming([&] { MakeRandomMimo(p); }, ErrorKind::kUsage, "states");
}

TEST(RandomMimo, OverridesAreAppliedByName) {
  const RandomMimoParams p = RandomMimoParamsWithOverrides({{"states", 5}, {"seed", 9}});
  EXPECT_EQ(p.states, 5);
  EXPECT_EQ(p.seed, 9u);
  EXPECT_THROW(RandomMimoParamsWithOverrides({{"states", 2.5}}), Error);
}

TEST(RandomMimo, ReportsEveryParameter) {
  const PlantModel m = MakeRandomMimo();
  for (const char* name : {"states", "inputs", "outputs", "disturbances", "seed", "f_min", "f_max",
                           "zeta_min", "zeta_max", "feedthrough", "fs"}) {
    EXPECT_EQ(m.parameters.count(name), 1u) << name;
  }
  EXPECT_EQ(m.parameters.at("states"), 8);
  EXPECT_EQ(m.default_fs, 1000.0);
}

}  // namespace
}  // namespace vibiso
