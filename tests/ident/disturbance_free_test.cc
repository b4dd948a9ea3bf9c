#include "vibiso/ident/disturbance_free.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "arx_test_util.h"
#include "test_util.h"
#include "vibiso/core/error.h"
#include "vibiso/ident/arx.h"
#include "vibiso/ident/canonical.h"
#include "vibiso/ident/modes.h"

namespace vibiso {
namespace {

using testing::MatrixNear;
using testing::RandomNormal;
using testing::RandomStableArx;

// Exact corrupted model in, eigen-decomposition (cond(V) ~1e2..1e3) and the observability solve
// out: rounding amplified by the basis conditioning, observed ~1e-12.
constexpr double kExactTol = 1e-9;
// From noisy-free data through a fit with cond(Phi) ~1e7 (QR): coefficient errors ~1e-9
// relative propagate into the Markov parameters and eta.
constexpr double kFittedTol = 1e-5;

// Impulse responses h_1..h_count of an ARX model (h_j is q x m), stacked as count*q x m.
Eigen::MatrixXd Markov(const ArxModel& model, int count) {
  const Eigen::Index q = model.outputs(), m = model.inputs();
  Eigen::MatrixXd h(count * q, m);
  for (Eigen::Index j = 0; j < m; ++j) {
    Eigen::MatrixXd u = Eigen::MatrixXd::Zero(count + 1, m);
    u(0, j) = 1.0;
    const Eigen::MatrixXd y = SimulateArx(model, u);
    for (int k = 1; k <= count; ++k) h.block((k - 1) * q, j, q, 1) = y.row(k).transpose();
  }
  return h;
}

// Corrupted ARX = D(q) x plant, D = diag(1 - 2 cos(w_j) q^-1 + q^-2): the annihilator of a
// w_j-tone on output j multiplying both sides of (I - A(q)) y = B(q) u.
ArxModel Corrupt(const ArxModel& plant, const std::vector<double>& w) {
  const int p0 = plant.order();
  const Eigen::Index q = plant.outputs();
  std::vector<Eigen::MatrixXd> pa(p0 + 1), pb(p0 + 1), dpoly(3);
  pa[0] = Eigen::MatrixXd::Identity(q, q);
  pb[0] = Eigen::MatrixXd::Zero(q, plant.inputs());
  for (int i = 1; i <= p0; ++i) pa[i] = -plant.alpha[i - 1], pb[i] = plant.beta[i - 1];
  for (auto& x : dpoly) x = Eigen::MatrixXd::Zero(q, q);
  for (Eigen::Index j = 0; j < q; ++j) {
    dpoly[0](j, j) = 1.0, dpoly[1](j, j) = -2.0 * std::cos(w[j]), dpoly[2](j, j) = 1.0;
  }
  ArxModel c;
  c.dt = plant.dt;
  for (int k = 1; k <= p0 + 2; ++k) {
    Eigen::MatrixXd a = Eigen::MatrixXd::Zero(q, q), b = Eigen::MatrixXd::Zero(q, plant.inputs());
    for (int i = 0; i <= 2; ++i) {
      if (k - i < 0 || k - i > p0) continue;
      a += dpoly[i] * pa[k - i];
      b += dpoly[i] * pb[k - i];
    }
    c.alpha.push_back(-a);
    c.beta.push_back(b);
  }
  return c;
}

TEST(RemoveDisturbanceModes, KeepingEveryModeRoundTripsTheSisoArx) {
  std::mt19937_64 rng(41);
  const ArxModel model = RandomStableArx(5, 1, 2, 0.9, rng);
  const DisturbanceFreeModel df = RemoveDisturbanceModes(model, 1e-9);
  EXPECT_EQ(df.removed_modes, 0);
  for (int i = 0; i < 5; ++i) {
    EXPECT_TRUE(MatrixNear(df.model.alpha[i], model.alpha[i], kExactTol)) << i;
    EXPECT_TRUE(MatrixNear(df.model.beta[i], model.beta[i], kExactTol)) << i;
  }
}

TEST(RemoveDisturbanceModes, MimoResultReproducesPlantMarkovParameters) {
  std::mt19937_64 rng(42);
  const ArxModel plant = RandomStableArx(2, 2, 3, 0.8, rng);
  const ArxModel corrupted = Corrupt(plant, {0.3, 0.7});
  ASSERT_EQ(corrupted.order(), 4);
  const DisturbanceFreeModel df = RemoveDisturbanceModes(corrupted, 1e-6);
  EXPECT_EQ(df.removed_modes, 4);
  EXPECT_EQ(df.reduced.states(), 4);
  EXPECT_EQ(df.model.order(), 4);
  // Same input-output behaviour as the plant, for lags well beyond p ...
  EXPECT_TRUE(MatrixNear(Markov(df.model, 30), Markov(plant, 30), kExactTol));
  // ... but, unlike the corrupted model (same Markov parameters: the tone cancels), no undamped
  // pole left in its recursion.
  ModesOptions mo;
  mo.damping_threshold = 1e-6;
  int undamped_before = 0, undamped_after = 0;
  for (const Mode& m : DecomposeModes(ArxCanonical(corrupted), mo).modes)
    undamped_before += m.disturbance;
  for (const Mode& m : DecomposeModes(ArxCanonical(df.model), mo).modes)
    undamped_after += m.disturbance;
  EXPECT_EQ(undamped_before, 4);
  EXPECT_EQ(undamped_after, 0);
}

TEST(DisturbanceEffect, EqualsDisturbanceFilteredByDisturbanceFreeDenominator) {
  // SISO plant of order 4 plus an additive 60 Hz output tone, fitted from data (order 6, exact).
  std::mt19937_64 rng(43);
  const double fs = 2000.0;
  ArxModel plant = RandomStableArx(4, 1, 1, 0.97, rng);
  plant.dt = 1.0 / fs;
  const Eigen::Index n = 4000;
  const Eigen::MatrixXd u = RandomNormal(n, 1, rng);
  Eigen::MatrixXd dist(n, 1);
  for (Eigen::Index k = 0; k < n; ++k)
    dist(k, 0) = 1.5 * std::sin(2 * testing::kPi * 60.0 * k / fs + 0.4);
  const Eigen::MatrixXd y = SimulateArx(plant, u) + dist;
  ArxOptions opt;
  opt.order = 6;
  const ArxFit fit = FitArx(y, u, 1.0 / fs, opt);
  const DisturbanceFreeModel df = RemoveDisturbanceModes(fit.model, 1e-4);
  ASSERT_EQ(df.removed_modes, 2);
  EXPECT_TRUE(MatrixNear(Markov(df.model, 40), Markov(plant, 40), kFittedTol));
  // eta = (1 - sum alpha_bar_i q^-i) d, since alpha_bar and beta_bar annihilate the plant part.
  const Eigen::MatrixXd eta = DisturbanceEffect(df.model, y, u);
  Eigen::MatrixXd filtered = dist.bottomRows(n - 6);
  for (int i = 1; i <= 6; ++i)
    filtered -= df.model.alpha[i - 1](0, 0) * dist.middleRows(6 - i, n - 6);
  ASSERT_EQ(eta.rows(), n - 6);
  EXPECT_TRUE(MatrixNear(eta, filtered, kFittedTol));
  EXPECT_GT(filtered.norm(), 1.0);
}

TEST(RemoveDisturbanceModes, BadThresholdIsAUsageError) {
  std::mt19937_64 rng(44);
  const ArxModel model = RandomStableArx(2, 1, 1, 0.5, rng);
  try {
    RemoveDisturbanceModes(model, 0.0);
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kUsage);
  }
}

}  // namespace
}  // namespace vibiso
