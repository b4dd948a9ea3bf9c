#include "vibiso/ident/subspace.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "arx_test_util.h"
#include "test_util.h"
#include "vibiso/core/error.h"
#include "vibiso/ident/validation.h"
#include "vibiso/plant/c2d.h"
#include "vibiso/plant/random_mimo.h"
#include "vibiso/plant/simulate.h"

namespace vibiso {
namespace {

using testing::ExpectErrorNaming;
using testing::RandomNormal;

// Noise-free data: every regression of the algorithm is exact, and the only errors are rounding
// in the Gram (~eps N |z|^2) amplified by the conditioning of the projections (the lagged data
// of lightly damped plants are far from orthogonal). Measured: below 1e-10 for all sizes here.
// 1e-8 relative (the OKID tests' figure) is far above rounding and far below any modelling error
// (a wrong order or a basis mismatch between X_s and X_{s+1} gives O(1)).
constexpr double kSubspaceMarkovTol = 1e-8;
constexpr int kSubspaceMarkovCount = 20;

// Y_0 = D, Y_k = C A^(k-1) B, k < count, stacked q x (count m).
Eigen::MatrixXd SubspaceMarkov(const StateSpace& sys, int count) {
  const Eigen::Index q = sys.C.rows(), m = sys.B.cols();
  Eigen::MatrixXd out(q, count * m);
  out.leftCols(m) = sys.D;
  Eigen::MatrixXd ab = sys.B;
  for (int k = 1; k < count; ++k) {
    out.middleCols(k * m, m) = sys.C * ab;
    ab = sys.A * ab;
  }
  return out;
}

double RelativeMarkovDifference(const StateSpace& got, const StateSpace& want, int count) {
  const Eigen::MatrixXd w = SubspaceMarkov(want, count);
  return (SubspaceMarkov(got, count) - w).norm() / w.norm();
}

// A random stable plant (plant/random_mimo.h) at fs = 1 kHz, modes 20 .. 250 Hz, damping
// 5 .. 30 % (|z| 0.6 .. 0.99), discretised with ZOH.
StateSpace SubspaceRandomPlant(int n, int m, int q, bool feedthrough, std::uint64_t seed) {
  RandomMimoParams p;
  p.states = n;
  p.inputs = m;
  p.outputs = q;
  p.seed = seed;
  p.f_min = 20.0;
  p.f_max = 250.0;
  p.zeta_min = 0.05;
  p.zeta_max = 0.3;
  p.feedthrough = feedthrough ? 0.5 : 0.0;
  return DiscretizeZoh(MakeRandomMimo(p).plant, 1e-3);
}

struct SubspaceCase {
  int n, m, q;
  bool feedthrough;
  int block_rows;
};

TEST(Subspace, NoiseFreeRandomMimoMarkovParametersAndOrderAreExact) {
  const std::vector<SubspaceCase> cases = {
      {2, 1, 1, false, 6}, {4, 2, 1, true, 8},  {5, 1, 3, true, 5}, {6, 3, 2, false, 8},
      {8, 3, 3, true, 6},  {8, 2, 2, true, 10}, {7, 2, 3, false, 7}};
  std::mt19937_64 rng(11);
  for (const SubspaceCase& c : cases) {
    SCOPED_TRACE("n " + std::to_string(c.n) + " m " + std::to_string(c.m) + " q " +
                 std::to_string(c.q));
    const StateSpace truth = SubspaceRandomPlant(c.n, c.m, c.q, c.feedthrough, 100 + c.n);
    const Eigen::MatrixXd u = RandomNormal(3000, c.m, rng);
    const Eigen::MatrixXd y = SimulateDiscrete(truth, u);
    SubspaceOptions opt;
    opt.block_rows = c.block_rows;
    opt.estimate_feedthrough = c.feedthrough;
    const SubspaceResult r = IdentifySubspace(u, y, 1e-3, opt);
    EXPECT_EQ(r.order, c.n) << r.order_rule;
    EXPECT_LT(RelativeMarkovDifference(r.model, truth, kSubspaceMarkovCount), kSubspaceMarkovTol);
    EXPECT_EQ(r.model.dt, 1e-3);
    // The automatic order is what the singular values say: sigma_n above, sigma_{n+1} at rounding.
    EXPECT_LT(r.singular_values(c.n), 1e-8 * r.singular_values(c.n - 1));
    // Given the same order explicitly, the same model.
    opt.order = c.n;
    EXPECT_LT(RelativeMarkovDifference(IdentifySubspace(u, y, 1e-3, opt).model, truth,
                                       kSubspaceMarkovCount),
              kSubspaceMarkovTol);
  }
}

// Innovation-form data x(k+1) = A x + B u + K e, y = C x + D u + e with white e: the one-step
// predictor must be stable and beat the free run, the model's Markov parameters close.
TEST(Subspace, NoisyDataGiveAccurateModelAndAStablePredictor) {
  const StateSpace truth = SubspaceRandomPlant(4, 2, 2, false, 7);
  std::mt19937_64 rng(5);
  const Eigen::Index n_samples = 20000;
  const Eigen::MatrixXd u = RandomNormal(n_samples, 2, rng);
  const Eigen::MatrixXd clean = SimulateDiscrete(truth, u);
  const double noise = 0.05 * std::sqrt(clean.squaredNorm() / clean.size());
  // Coloured output noise through the plant's own dynamics: e enters the state with gain K.
  StateSpace innov = truth;
  innov.B = 0.3 * RandomNormal(4, 2, rng);
  innov.D = Eigen::MatrixXd::Identity(2, 2);
  // e is the innovation only when the true predictor A - K C is stable (minimum-phase noise):
  // halve K until its radius is at most halfway between A's and 1 (K -> 0 gives A's, so this ends).
  const double predictor_limit = 0.5 * (1.0 + truth.A.eigenvalues().cwiseAbs().maxCoeff());
  while ((innov.A - innov.B * innov.C).eigenvalues().cwiseAbs().maxCoeff() > predictor_limit) {
    innov.B *= 0.5;
  }
  const Eigen::MatrixXd e = noise * RandomNormal(n_samples, 2, rng);
  const Eigen::MatrixXd y = clean + SimulateDiscrete(innov, e);
  SubspaceOptions opt;
  opt.block_rows = 10;
  opt.estimate_feedthrough = false;
  opt.plant_order_bound = 6;
  opt.block_rows = 10;
  const SubspaceResult r = IdentifySubspace(u, y, 1e-3, opt);
  EXPECT_EQ(r.order, 4) << r.order_rule;
  EXPECT_LT(r.observer_spectral_radius, 1.0);
  opt.block_rows = 30;
  const SubspaceResult r30 = IdentifySubspace(u, y, 1e-3, opt);
  const Validation v = ValidateStateSpace(r.model, r.observer_gain, y, u, 25);
  const Validation v30 = ValidateStateSpace(r30.model, r30.observer_gain, y, u, 25);
  for (Eigen::Index c = 0; c < 2; ++c) {
    // Free run: the noise-free part explains all but the noise (5 % RMS, plus its colouring).
    EXPECT_GT(v.free_run_fit_pct(c), 85.0);
    // The predictor uses the measured outputs: it must beat the free run.
    EXPECT_GT(v.one_step_fit_pct(c), v.free_run_fit_pct(c));
    // Both gains of step 5 (Riccati on the finite-s Kalman states, and the Hannan-Rissanen gain
    // from an AR(s) prewhitening) are biased for small s on this plant's slow noise dynamics
    // (|z| up to 0.99): the residual is not white at s = 10, and the bias shrinks as s grows
    // (measured Q 154 / 179 at s = 10, prewhitened; 48 / 23 at s = 30, Riccati; 99 % point 44):
    // at least halved.
    EXPECT_LT(v30.whiteness.ljung_box(c), 0.5 * v.whiteness.ljung_box(c)) << "output " << c;
    // Innovation covariance: within 15 % of noise^2 (the remaining bias at s = 10, measured 9 %).
    EXPECT_NEAR(r.noise_covariance(c, c), noise * noise, 0.15 * noise * noise);
  }
  // Markov parameters (A, B, C, D do not depend on K): measured 1.7e-3 at noise 5 %, N = 2e4.
  EXPECT_LT(RelativeMarkovDifference(r.model, truth, kSubspaceMarkovCount), 1e-2);
}
TEST(SubspaceErrors, BadInputsNameTheCliOption) {
  std::mt19937_64 rng(3);
  const Eigen::MatrixXd u = RandomNormal(200, 2, rng), y = RandomNormal(200, 2, rng);
  SubspaceOptions opt;
  opt.block_rows = 21;  // needs 2 s (1 + m + q) = 210 samples
  ExpectErrorNaming([&] { IdentifySubspace(u, y, 1.0, opt); }, ErrorKind::kInput, "--block-rows");
  opt.block_rows = 1;
  ExpectErrorNaming([&] { IdentifySubspace(u, y, 1.0, opt); }, ErrorKind::kUsage, "--block-rows");
  opt.block_rows = 5;
  opt.order = 9;  // (5 - 1) x 2 = 8
  ExpectErrorNaming([&] { IdentifySubspace(u, y, 1.0, opt); }, ErrorKind::kUsage, "--model-order");
  opt.order = 0;
  Eigen::MatrixXd flat = u;
  flat.col(1).setConstant(2.5);
  ExpectErrorNaming([&] { IdentifySubspace(flat, y, 1.0, opt); }, ErrorKind::kInput,
                    "input column 1");
  Eigen::MatrixXd flat_y = y;
  flat_y.col(0).setZero();
  ExpectErrorNaming([&] { IdentifySubspace(u, flat_y, 1.0, opt); }, ErrorKind::kInput,
                    "output column 0");
  ExpectErrorNaming([&] { IdentifySubspace(u.leftCols(0), y, 1.0, opt); }, ErrorKind::kInput,
                    "input");
}

// ---- Measured data: DaISy dryer and CD-player arm against Octave control's moen4 ----

StateSpace ReadMoen4(const std::string& name) {
  return testing::ReadStateSpaceText(std::string(VIBISO_DATA_DIR) +
                                     "/../tests/ident/reference/okid_moen4_" + name + ".txt");
}

// okid_octave.m's output-error fit for moen4's A and C: "n m q", then B, D, x0 row-major.
StateSpace ReadMoen4OutputError(const std::string& name, const StateSpace& moen4) {
  const std::string path =
      std::string(VIBISO_DATA_DIR) + "/../tests/ident/reference/okid_moen4_oe_" + name + ".txt";
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << "cannot read " << path;
  std::string line;
  std::getline(in, line);
  int n = 0, m = 0, q = 0;
  in >> n >> m >> q;
  StateSpace sys = moen4;
  EXPECT_EQ(n, sys.A.rows());
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = 0; j < m; ++j) in >> sys.B(i, j);
  }
  for (Eigen::Index i = 0; i < q; ++i) {
    for (Eigen::Index j = 0; j < m; ++j) in >> sys.D(i, j);
  }
  EXPECT_TRUE(in.good()) << path;
  return sys;
}

// Both methods take A and C from the same MOESP step (SVD of the projection Y_f Pi_{Uf-perp}
// W_p and the shift invariance of Gamma_s); SLICOT forms it from an LQ factor of the data, this
// library from the Gram, whose rounding is ~eps cond(data)^2 (input condition 7e4 on the CD arm:
// 5e-7 relative in the projection). Measured: eigenvalues agree to 2e-14 (dryer) and 1.4e-7 (CD
// arm), the output-error Markov parameters to 4e-15 and 8e-8. Tolerances: 1e-6 absolute on the
// eigenvalues (|lambda| < 1, smallest gap 0.06 in both cases) and 1e-5 relative on the Markov
// parameters (they carry the conditioning of the output-error regressor, cond 1e2 .. 1e3).
constexpr double kMoen4EigTol = 1e-6;
constexpr double kMoen4OeMarkovTol = 1e-5;
// moen4 estimates B and D from the N4SID state relation (SLICOT IB01BD), this library by
// output-error least squares, which by construction minimises the free-run error over B, D and
// x(0) for the shared A, C: its free-run fit cannot be lower than moen4's except through the
// validation's own x(0) (fitted on the first 10 n samples only): 0.1 % slack.
constexpr double kMoen4FitSlack = 0.1;

struct Moen4Comparison {
  double markov_difference = 0.0;  // relative Frobenius, first kSubspaceMarkovCount, vs moen4
  Eigen::VectorXd fit, moen4_fit;  // free-run fit, %
};

Moen4Comparison CompareWithMoen4(const std::string& name, const Eigen::MatrixXd& u,
                                 const Eigen::MatrixXd& y, int order) {
  const StateSpace moen4 = ReadMoen4(name);
  const StateSpace moen4_oe = ReadMoen4OutputError(name, moen4);
  SubspaceOptions opt;
  opt.block_rows = 15;  // okid_octave.m's s
  opt.order = order;
  const SubspaceResult r = IdentifySubspace(u, y, 1.0, opt);
  EXPECT_EQ(r.order, order);

  const Eigen::VectorXcd want = moen4.A.eigenvalues(), got = r.model.A.eigenvalues();
  std::vector<bool> used(order, false);
  double worst = 0.0;
  for (int i = 0; i < order; ++i) {  // nearest match
    int best = -1;
    for (int j = 0; j < order; ++j) {
      if (!used[j] && (best < 0 || std::abs(got(j) - want(i)) < std::abs(got(best) - want(i)))) {
        best = j;
      }
    }
    used[best] = true;
    worst = std::max(worst, std::abs(got(best) - want(i)));
  }
  EXPECT_LT(worst, kMoen4EigTol);
  const double oe_difference = RelativeMarkovDifference(r.model, moen4_oe, kSubspaceMarkovCount);
  EXPECT_LT(oe_difference, kMoen4OeMarkovTol);

  Moen4Comparison c;
  c.markov_difference = RelativeMarkovDifference(r.model, moen4, kSubspaceMarkovCount);
  const Eigen::MatrixXd no_gain(0, 0);
  c.fit = ValidateStateSpace(r.model, no_gain, y, u).free_run_fit_pct;
  c.moen4_fit = ValidateStateSpace(moen4, no_gain, y, u).free_run_fit_pct;
  const Validation with_gain = ValidateStateSpace(r.model, r.observer_gain, y, u);
  for (Eigen::Index k = 0; k < y.cols(); ++k) {
    EXPECT_GT(c.fit(k), c.moen4_fit(k) - kMoen4FitSlack) << "output " << k;
    // The Kalman predictor uses the measured outputs: it must beat the free run (measured
    // 95.4 % against 89.1 % on the dryer, 85.9 / 87.8 % against 75.6 / 81.5 % on the CD arm).
    EXPECT_GT(with_gain.one_step_fit_pct(k), c.fit(k)) << "output " << k;
  }
  std::cout << name << ": eigenvalues within " << worst << ", output-error Markov difference "
            << oe_difference << ", Markov difference to moen4 " << c.markov_difference
            << ", free-run fit " << c.fit.transpose() << " %, moen4 " << c.moen4_fit.transpose()
            << " %\n";
  return c;
}

TEST(SubspaceReference, DryerAgreesWithOctaveMoen4) {
  const Eigen::MatrixXd d = testing::ReadDatColumns("daisy_dryer.dat", 2, /*centred=*/true);
  const Moen4Comparison c = CompareWithMoen4("dryer", d.leftCols(1), d.rightCols(1), 4);
  // On the dryer the two B, D estimators agree closely (white-ish input, open loop): measured
  // 6.8e-3 relative; 2e-2 leaves room for neither.
  EXPECT_LT(c.markov_difference, 2e-2);
}

TEST(SubspaceReference, CdPlayerArmAgreesWithOctaveMoen4) {
  const Eigen::MatrixXd d = testing::ReadDatColumns("daisy_cd_player_arm.dat", 4, /*centred=*/true);
  // The arm's inputs are coloured (closed loop): the N4SID state relation and the output-error
  // fit give different B, D (relative Markov difference ~3), and the output-error model
  // free-runs far better (75.6 / 81.5 % against 59.6 / 60.0 %, asserted in CompareWithMoen4).
  CompareWithMoen4("cd_player", d.leftCols(2), d.rightCols(2), 8);
  // Automatic order without a bound: a low order with a stable model, not the drop at the end
  // of the singular values (sigma_28 / sigma_29 of 30, where B and D are not determined).
  SubspaceOptions opt;
  const SubspaceResult r = IdentifySubspace(d.leftCols(2), d.rightCols(2), 1.0, opt);
  EXPECT_LE(r.order, 15) << r.order_rule;
  EXPECT_LT(r.model.A.eigenvalues().cwiseAbs().maxCoeff(), 1.0);
}

}  // namespace
}  // namespace vibiso
