#include "vibiso/control/batch/frequency_domain_clear_box.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <complex>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "test_util.h"
#include "vibiso/core/error.h"

// Counting allocator for the no-allocation test: malloc and friends are replaced in this test
// binary by forwarders to glibc's own that count calls while `g_counting` is set (operator new
// and Eigen's aligned_malloc both end in malloc). Not under AddressSanitizer, which owns malloc.
#if defined(__SANITIZE_ADDRESS__)
#define VIBISO_FDCB_COUNT_MALLOC 0
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define VIBISO_FDCB_COUNT_MALLOC 0
#endif
#endif
#ifndef VIBISO_FDCB_COUNT_MALLOC
#define VIBISO_FDCB_COUNT_MALLOC 1
#endif

namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_allocations{0};
}  // namespace

#if VIBISO_FDCB_COUNT_MALLOC
extern "C" {
void* __libc_malloc(size_t n);
void* __libc_calloc(size_t n, size_t size);
void* __libc_realloc(void* p, size_t n);
void* __libc_memalign(size_t alignment, size_t n);

void CountAllocationForFdcbTest() {
  if (g_counting.load(std::memory_order_relaxed)) {
    g_allocations.fetch_add(1, std::memory_order_relaxed);
  }
}
void* malloc(size_t n) noexcept {
  CountAllocationForFdcbTest();
  return __libc_malloc(n);
}
void* calloc(size_t n, size_t size) noexcept {
  CountAllocationForFdcbTest();
  return __libc_calloc(n, size);
}
void* realloc(void* p, size_t n) noexcept {
  CountAllocationForFdcbTest();
  return __libc_realloc(p, n);
}
void* aligned_alloc(size_t alignment, size_t n) noexcept {
  CountAllocationForFdcbTest();
  return __libc_memalign(alignment, n);
}
void* memalign(size_t alignment, size_t n) noexcept {
  CountAllocationForFdcbTest();
  return __libc_memalign(alignment, n);
}
int posix_memalign(void** p, size_t alignment, size_t n) noexcept {
  CountAllocationForFdcbTest();
  *p = __libc_memalign(alignment, n);
  return *p == nullptr ? ENOMEM : 0;
}
}
#endif

namespace vibiso {
namespace {

using testing::ExpectErrorNaming;
using cd = std::complex<double>;
using Eigen::Index;
using Eigen::MatrixXcd;
using Eigen::MatrixXd;
using Eigen::VectorXd;
using testing::MatrixNear;

// FIR plants settle exactly J - 1 samples after a step of the command, and the disturbance is
// exact tones, so every measured window is the periodic steady state to rounding: phasor
// identities hold to ~1e-13 of the initial error; 1e-9 leaves room for the reference fit.
constexpr double kExactTol = 1e-9;
// Fig. 10 of the paper: the error falls to the background noise; noise-free, gamma = 0.5 gives
// 0.5^10 = -60.2 dB after 10 repetitions, so -50 dB must be met with margin.
constexpr double kConvergedDb = -50.0;
// The allocation's worst-case command meets u_max to the QP's tolerance (1e-12 relative) and
// the command reaches it to the convergence reached (0.5^20 ~ 1e-6 short of it).
constexpr double kFdcbLimitTol = 1e-6;

// y(k) = sum_j taps[j] u(k - j) (from rest) + d(k).
struct FirPlant {
  std::vector<MatrixXd> taps;
  Index q() const { return taps[0].rows(); }
  Index m() const { return taps[0].cols(); }
  MatrixXcd Response(double f, double fs) const {
    MatrixXcd g = MatrixXcd::Zero(q(), m());
    for (std::size_t j = 0; j < taps.size(); ++j) {
      g += std::polar(1.0, -2.0 * M_PI * f * static_cast<double>(j) / fs) * taps[j].cast<cd>();
    }
    return g;
  }
  std::vector<MatrixXcd> Responses(const std::vector<double>& hz, double fs) const {
    std::vector<MatrixXcd> g;
    for (double f : hz) g.push_back(Response(f, fs));
    return g;
  }
};

// A stable, well-conditioned q x m FIR of 6 taps: one-sample delay, a dominant coupled first
// tap, decaying random tails.
FirPlant RandomFir(Index q, Index m, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  auto random = [&](double scale) {
    MatrixXd a(q, m);
    for (Index j = 0; j < m; ++j) {
      for (Index i = 0; i < q; ++i) a(i, j) = scale * normal(rng);
    }
    return a;
  };
  FirPlant p;
  p.taps.push_back(MatrixXd::Zero(q, m));
  p.taps.push_back(MatrixXd::Identity(q, m) + random(0.3));
  for (int j = 2; j < 6; ++j) p.taps.push_back(random(0.3 * std::pow(0.6, j - 1)));
  return p;
}

FirPlant SisoFir() {
  FirPlant p;
  for (double g : {0.0, 0.8, -0.3, 0.15}) p.taps.push_back(MatrixXd::Constant(1, 1, g));
  return p;
}

// Disturbance d(k) = sum_i Re(D(i, :) e^{i w_i k}) at the sensors.
struct Tones {
  std::vector<double> hz;
  MatrixXcd D;  // f x q
};

Tones RandomTones(const std::vector<double>& hz, Index q, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  Tones t{hz, MatrixXcd(static_cast<Index>(hz.size()), q)};
  for (Index c = 0; c < q; ++c) {
    for (Index i = 0; i < t.D.rows(); ++i) t.D(i, c) = cd(normal(rng), normal(rng));
  }
  return t;
}

struct LoopRecord {
  MatrixXd y, u;  // samples x q, samples x m
};

// The closed loop of control/controller.h, one sample at a time, for `repetitions` repetitions:
// u = Command, y = plant(u) + d, Observe(y, u). `gain` scales the true plant (model error).
LoopRecord Simulate(FeedforwardController& ctrl, const FirPlant& plant, const Tones& d, double fs,
                    int repetitions, double gain = 1.0,
                    const std::function<void(int)>& at_repetition = nullptr) {
  const Index n = ctrl.RepetitionSamples() * repetitions, q = plant.q(), m = plant.m();
  LoopRecord run{MatrixXd::Zero(n, q), MatrixXd::Zero(n, m)};
  VectorXd x(0), uk(m), yk(q);
  for (Index k = 0; k < n; ++k) {
    if (at_repetition && k % ctrl.RepetitionSamples() == 0) {
      at_repetition(static_cast<int>(k / ctrl.RepetitionSamples()));
    }
    ctrl.Command(x, uk);
    run.u.row(k) = uk.transpose();
    yk.setZero();
    for (std::size_t j = 0; j < plant.taps.size() && static_cast<Index>(j) <= k; ++j) {
      yk += gain * plant.taps[j] * run.u.row(k - static_cast<Index>(j)).transpose();
    }
    for (std::size_t i = 0; i < d.hz.size(); ++i) {
      const cd rot = std::polar(1.0, 2.0 * M_PI * d.hz[i] / fs * static_cast<double>(k));
      yk += (d.D.row(static_cast<Index>(i)).transpose() * rot).real();
    }
    run.y.row(k) = yk.transpose();
    ctrl.Observe(yk, uk);
  }
  return run;
}

// Phasors (f x q, absolute phase) of the measured window of repetition j, by an independent
// least-squares fit of cos / sin of the absolute time index plus a constant.
MatrixXcd WindowPhasors(const FrequencyDomainClearBox& ctrl, const LoopRecord& run,
                        const std::vector<double>& hz, double fs, int j) {
  const Index n = ctrl.batch(), f = static_cast<Index>(hz.size());
  const Index k0 = static_cast<Index>(j) * ctrl.RepetitionSamples() + ctrl.settle();
  MatrixXd basis(n, 2 * f + 1);
  for (Index i = 0; i < f; ++i) {
    for (Index k = 0; k < n; ++k) {
      const double phase =
          2.0 * M_PI * hz[static_cast<std::size_t>(i)] / fs * static_cast<double>(k0 + k);
      basis(k, 2 * i) = std::cos(phase);
      basis(k, 2 * i + 1) = std::sin(phase);
    }
  }
  basis.col(2 * f).setOnes();
  const MatrixXd coef = basis.colPivHouseholderQr().solve(run.y.middleRows(k0, n));
  MatrixXcd a(f, run.y.cols());
  for (Index i = 0; i < f; ++i) {
    for (Index c = 0; c < a.cols(); ++c) a(i, c) = cd(coef(2 * i, c), -coef(2 * i + 1, c));
  }
  return a;
}

double WindowRms(const FrequencyDomainClearBox& ctrl, const LoopRecord& run, int j) {
  const Index k0 = static_cast<Index>(j) * ctrl.RepetitionSamples() + ctrl.settle();
  return std::sqrt(run.y.middleRows(k0, ctrl.batch()).squaredNorm() /
                   static_cast<double>(ctrl.batch() * run.y.cols()));
}

// Worst-case residual of eq. (37) as measured: per sensor sum_i |Y_i(s)|, then its 2-norm.
double WorstCaseResidual(const MatrixXcd& Y) { return Y.cwiseAbs().colwise().sum().norm(); }

double Db(double ratio) { return 20.0 * std::log10(ratio); }

constexpr double kFs = 1000.0;
// On the bins of a 200-sample batch (5 Hz bins).
const std::vector<double> kBinTones = {50.0, 85.0, 120.0};

FrequencyDomainClearBoxOptions BinOptions(const std::vector<double>& hz = kBinTones) {
  FrequencyDomainClearBoxOptions o;
  o.frequencies_hz = hz;
  o.batch = 200;
  o.settle = 20;  // > J - 1 = 5: the FIR transient is over
  o.learning.gain = 0.5;
  return o;
}

// Residual RMS of repetition 10 relative to repetition 0 (no control yet), in dB.
double Repetition10Db(const FrequencyDomainClearBox& ctrl, const LoopRecord& run) {
  return Db(WindowRms(ctrl, run, 10) / WindowRms(ctrl, run, 0));
}

// Over repetitions 1 .. 10 of `run` the error phasors at `hz` are `ratio` times the previous
// repetition's (to kExactTol of repetition 0's largest), and repetition 10 is below kConvergedDb;
// returns Repetition10Db.
double ExpectContractionByRatio(const FrequencyDomainClearBox& ctrl, const LoopRecord& run,
                                const std::vector<double>& hz, double ratio) {
  MatrixXcd previous = WindowPhasors(ctrl, run, hz, kFs, 0);
  const double scale = previous.cwiseAbs().maxCoeff();
  for (int j = 1; j <= 10; ++j) {
    const MatrixXcd E = WindowPhasors(ctrl, run, hz, kFs, j);
    EXPECT_LT((E - ratio * previous).cwiseAbs().maxCoeff(), kExactTol * scale)
        << "repetition " << j;
    previous = E;
  }
  const double db = Repetition10Db(ctrl, run);
  EXPECT_LT(db, kConvergedDb);
  return db;
}

TEST(FrequencyDomainClearBox, SisoErrorHalvesEachRepetitionWithGammaHalf) {
  const FirPlant plant = SisoFir();
  const Tones d = RandomTones(kBinTones, 1, 3);
  FrequencyDomainClearBox ctrl(plant.Responses(kBinTones, kFs), kFs, BinOptions());
  ASSERT_TRUE(ctrl.synchronous());
  for (const IterationAnalysis& a : ctrl.predicted()) EXPECT_NEAR(a.spectral_radius, 0.5, 1e-12);
  const LoopRecord run = Simulate(ctrl, plant, d, kFs, 8);
  const MatrixXcd E0 = WindowPhasors(ctrl, run, kBinTones, kFs, 0);
  EXPECT_TRUE(MatrixNear(E0, d.D, kExactTol));  // repetition 0: no control yet
  MatrixXcd previous = E0;
  for (int j = 1; j < 8; ++j) {
    const MatrixXcd E = WindowPhasors(ctrl, run, kBinTones, kFs, j);
    // E_j = (1 - G L) E_{j-1} = 0.5 E_{j-1}: magnitude and phase.
    EXPECT_LT((E - 0.5 * previous).cwiseAbs().maxCoeff(), kExactTol * d.D.cwiseAbs().maxCoeff())
        << "repetition " << j;
    previous = E;
  }
  std::printf("[ figures  ] SISO: |E_7| / |E_0| per tone %.6g %.6g %.6g (predicted 0.5^7 = %.6g)\n",
              std::abs(previous(0, 0) / E0(0, 0)), std::abs(previous(1, 0) / E0(1, 0)),
              std::abs(previous(2, 0) / E0(2, 0)), std::pow(0.5, 7));
}

TEST(FrequencyDomainClearBox, MimoErrorCoordinatesContractByThePredictedEigenvalues) {
  // g0 above every eigenvalue magnitude: L G = V diag(gamma |lambda_i| / g0) V^-1, so each
  // direction has its own contraction 1 - gamma |lambda_i| / g0.
  const FirPlant plant = RandomFir(3, 3, 21);
  const Tones d = RandomTones(kBinTones, 3, 4);
  const std::vector<MatrixXcd> G = plant.Responses(kBinTones, kFs);
  double largest = 0.0;
  for (const MatrixXcd& g : G) {
    largest = std::max(largest,
                       Eigen::ComplexEigenSolver<MatrixXcd>(g).eigenvalues().cwiseAbs().maxCoeff());
  }
  FrequencyDomainClearBoxOptions o = BinOptions();
  o.learning.magnitude_floor = 1.5 * largest;
  FrequencyDomainClearBox ctrl(G, kFs, o);
  const LoopRecord run = Simulate(ctrl, plant, d, kFs, 6);
  double spread = 0.0;
  for (std::size_t i = 0; i < kBinTones.size(); ++i) {
    const IterationAnalysis& a = ctrl.predicted()[i];
    spread = std::max(spread, a.contraction.maxCoeff() - a.contraction.minCoeff());
    Eigen::VectorXcd c =
        a.coordinates * WindowPhasors(ctrl, run, kBinTones, kFs, 0).row(i).transpose();
    const double scale = c.cwiseAbs().maxCoeff();
    for (int j = 1; j < 6; ++j) {
      const Eigen::VectorXcd next =
          a.coordinates * WindowPhasors(ctrl, run, kBinTones, kFs, j).row(i).transpose();
      EXPECT_LT((next - a.eigenvalues.cwiseProduct(c)).cwiseAbs().maxCoeff(), kExactTol * scale)
          << kBinTones[i] << " Hz, repetition " << j;
      if (j == 5) {
        std::printf("[ figures  ] %g Hz: measured per-repetition factors", kBinTones[i]);
        for (Index r = 0; r < 3; ++r) std::printf(" %.6f", std::abs(next(r) / c(r)));
        std::printf(" vs predicted");
        for (Index r = 0; r < 3; ++r) std::printf(" %.6f", a.contraction(r));
        std::printf("\n");
      }
      c = next;
    }
  }
  EXPECT_GT(spread, 0.05);  // the directions really contract at different rates
}

TEST(FrequencyDomainClearBox, SixBySixUqpTonesConvergeBelowMinus50DbByRepetition10) {
  const std::vector<double> hz = {60.0, 75.0, 95.0, 120.0, 150.0};
  const double fs = 2000.0;
  const FirPlant plant = RandomFir(6, 6, 5);
  const Tones d = RandomTones(hz, 6, 6);
  FrequencyDomainClearBoxOptions o;
  o.frequencies_hz = hz;  // batch automatic: 400 samples, settle 200
  FrequencyDomainClearBox ctrl(plant.Responses(hz, fs), fs, o);
  ASSERT_EQ(ctrl.batch(), 400);
  ASSERT_TRUE(ctrl.synchronous());
  const LoopRecord run = Simulate(ctrl, plant, d, fs, 11);
  const double db = Repetition10Db(ctrl, run);
  EXPECT_LT(db, kConvergedDb);
  std::printf(
      "[ figures  ] 6x6, 5 tones: residual RMS at repetition 10: %.1f dB (0.5^10 = %.1f dB)\n", db,
      Db(std::pow(0.5, 10)));
}

TEST(FrequencyDomainClearBox, NonSynchronousBatchConvergesThroughTheJointFit) {
  const std::vector<double> hz = {52.3, 87.9, 121.7};
  const FirPlant plant = RandomFir(3, 3, 7);
  const Tones d = RandomTones(hz, 3, 8);
  FrequencyDomainClearBoxOptions o = BinOptions(hz);
  o.batch = 333;
  FrequencyDomainClearBox ctrl(plant.Responses(hz, kFs), kFs, o);
  ASSERT_FALSE(ctrl.synchronous());
  const LoopRecord run = Simulate(ctrl, plant, d, kFs, 11);
  const double db = ExpectContractionByRatio(ctrl, run, hz, 0.5);
  std::printf("[ figures  ] off-bin tones, batch 333: residual at repetition 10: %.1f dB\n", db);
}

// The limited-authority case: 3 x 3, three tones, one limit for all actuators at 45 % of what
// full cancellation needs on the busiest actuator.
struct LimitedCase {
  FirPlant plant = RandomFir(3, 3, 31);
  Tones d = RandomTones(kBinTones, 3, 32);
  double u_limit = 0.0;
  LimitedCase() {
    VectorXd full = VectorXd::Zero(3);  // C 1, the worst-case command of full cancellation
    for (std::size_t i = 0; i < kBinTones.size(); ++i) {
      const Eigen::VectorXcd c = plant.Response(kBinTones[i], kFs)
                                     .partialPivLu()
                                     .solve(d.D.row(static_cast<Index>(i)).transpose());
      full += c.cwiseAbs();
    }
    u_limit = 0.45 * full.maxCoeff();
  }
  FrequencyDomainClearBoxOptions Options(CancellationAllocationRule rule) const {
    FrequencyDomainClearBoxOptions o = BinOptions();
    o.allocation = rule;
    o.u_max = VectorXd::Constant(3, u_limit);
    return o;
  }
};

TEST(FrequencyDomainClearBox, QpAllocationKeepsTheTimeDomainCommandWithinUMax) {
  const LimitedCase c;
  FrequencyDomainClearBox qp(c.plant.Responses(kBinTones, kFs), kFs,
                             c.Options(CancellationAllocationRule::kQp));
  const LoopRecord run = Simulate(qp, c.plant, c.d, kFs, 20);
  const double peak = run.u.cwiseAbs().maxCoeff();
  EXPECT_LE(peak, c.u_limit * (1.0 + kFdcbLimitTol));
  EXPECT_FALSE(qp.last_allocation().full);
  // The same loop without allocation needs more than u_max: the limit really binds.
  FrequencyDomainClearBox none(c.plant.Responses(kBinTones, kFs), kFs,
                               c.Options(CancellationAllocationRule::kNone));
  const double unlimited = Simulate(none, c.plant, c.d, kFs, 20).u.cwiseAbs().maxCoeff();
  EXPECT_GT(unlimited, 1.2 * c.u_limit);
  std::printf(
      "[ figures  ] u_max %.4g: QP command peak %.4g (%.1f %% of u_max); unlimited "
      "peak %.4g\n",
      c.u_limit, peak, 100.0 * peak / c.u_limit, unlimited);
}

TEST(FrequencyDomainClearBox, QpLeavesLessWorstCaseResidualThanYesNo) {
  const LimitedCase c;
  double residual[2], predicted[2], peak[2];
  int index = 0;
  for (CancellationAllocationRule rule :
       {CancellationAllocationRule::kQp, CancellationAllocationRule::kYesNo}) {
    FrequencyDomainClearBox ctrl(c.plant.Responses(kBinTones, kFs), kFs, c.Options(rule));
    const LoopRecord run = Simulate(ctrl, c.plant, c.d, kFs, 21);
    const MatrixXcd Y = WindowPhasors(ctrl, run, kBinTones, kFs, 20);
    const CancellationAllocation& a = ctrl.last_allocation();
    // Converged to Y_i = beta_i D_i: |Y_i| = beta_i |D_i| element-wise (D_i = d.D row i).
    for (Index i = 0; i < 3; ++i) {
      EXPECT_TRUE(MatrixNear(Y.row(i).cwiseAbs(), a.beta(i) * c.d.D.row(i).cwiseAbs(), 1e-5))
          << ToString(rule) << ", tone " << i;
    }
    residual[index] = WorstCaseResidual(Y);
    predicted[index] = a.worst_case_residual.norm();
    peak[index] = run.u.cwiseAbs().maxCoeff();
    ++index;
  }
  EXPECT_NEAR(residual[0], predicted[0], 1e-5 * predicted[0]);
  EXPECT_NEAR(residual[1], predicted[1], 1e-5 * predicted[1]);
  EXPECT_LT(residual[0], 0.95 * residual[1]);
  EXPECT_LE(peak[1], c.u_limit * (1.0 + kFdcbLimitTol));
  std::printf(
      "[ figures  ] worst-case residual |D beta|: QP %.4g, yes/no %.4g (%.1f dB); command "
      "peaks %.4g / %.4g, u_max %.4g\n",
      residual[0], residual[1], Db(residual[0] / residual[1]), peak[0], peak[1], c.u_limit);
}

// The limited case with 100 times the authority: under `rule` the loop cancels every tone fully
// (alpha = 1) and is below kConvergedDb by repetition 10; returns the last allocation.
CancellationAllocation ExpectAmpleAuthorityCancelsFully(CancellationAllocationRule rule) {
  const LimitedCase c;
  FrequencyDomainClearBoxOptions o = c.Options(rule);
  o.u_max *= 100.0;
  FrequencyDomainClearBox ctrl(c.plant.Responses(kBinTones, kFs), kFs, o);
  const LoopRecord run = Simulate(ctrl, c.plant, c.d, kFs, 11);
  EXPECT_LT(Repetition10Db(ctrl, run), kConvergedDb);
  EXPECT_TRUE(ctrl.last_allocation().alpha.isOnes());
  return ctrl.last_allocation();
}

TEST(FrequencyDomainClearBox, NoneAllocationWithAmpleAuthorityCancelsFully) {
  EXPECT_EQ(ExpectAmpleAuthorityCancelsFully(CancellationAllocationRule::kNone).solver, "none");
}

TEST(FrequencyDomainClearBox, QpAllocationWithAmpleAuthorityCancelsFully) {
  EXPECT_TRUE(ExpectAmpleAuthorityCancelsFully(CancellationAllocationRule::kQp).full);
}

TEST(FrequencyDomainClearBox, TwentyPercentModelGainErrorStillConvergesAtThePredictedRate) {
  const FirPlant plant = RandomFir(3, 3, 41);
  const Tones d = RandomTones(kBinTones, 3, 42);
  const std::vector<MatrixXcd> model = plant.Responses(kBinTones, kFs);
  FrequencyDomainClearBox ctrl(model, kFs, BinOptions());
  const double gain = 1.2;  // the true plant is 20 % stronger than the model
  const LoopRecord run = Simulate(ctrl, plant, d, kFs, 11, gain);
  for (std::size_t i = 0; i < kBinTones.size(); ++i) {
    const IterationAnalysis truth = AnalyseIteration(gain * model[i], ctrl.learning_matrices()[i]);
    EXPECT_NEAR(truth.spectral_radius, 0.4, 1e-12);  // |1 - 1.2 x 0.5|
  }
  const double db = ExpectContractionByRatio(ctrl, run, kBinTones, 0.4);
  std::printf(
      "[ figures  ] 20 %% gain error: contraction 0.4 per repetition, %.1f dB at "
      "repetition 10\n",
      db);
}

// Eq. (32) as printed (--law eq32: gamma = 1, g0 = 1 plant units) on a plant whose gain
// crosses 1: y(k) = 0.6 u(k-1) + 0.6 u(k-2), |G| = 1.2 |cos(pi f / fs)|, 1.185 at 50 Hz down to
// 0.188 at 450 Hz. Each tone needs the repetitions its contraction max(0, 1 - |G|) predicts.
TEST(FrequencyDomainClearBox, Eq32RepetitionsToMinus40DbAreThosePredictedByItsContractions) {
  FirPlant plant;
  for (double g : {0.0, 0.6, 0.6}) plant.taps.push_back(MatrixXd::Constant(1, 1, g));
  const std::vector<double> hz = {50.0, 200.0, 300.0, 400.0, 450.0};  // 5 Hz bins of 200
  const Tones d = RandomTones(hz, 1, 33);
  FrequencyDomainClearBoxOptions o = BinOptions(hz);
  o.learning.law = LearningLaw::kEq32;
  o.learning.gain = kEq32Gain;
  o.learning.magnitude_floor = kEq32MagnitudeFloor;
  FrequencyDomainClearBox ctrl(plant.Responses(hz, kFs), kFs, o);
  ASSERT_TRUE(ctrl.synchronous());
  constexpr int kEq32Repetitions = 30;  // the slowest tone predicts 23
  const LoopRecord run = Simulate(ctrl, plant, d, kFs, kEq32Repetitions);
  std::vector<MatrixXcd> E;
  for (int j = 0; j < kEq32Repetitions; ++j) E.push_back(WindowPhasors(ctrl, run, hz, kFs, j));
  int at_or_above_one = 0, below_one = 0;
  for (std::size_t i = 0; i < hz.size(); ++i) {
    const double g = std::abs(plant.Response(hz[i], kFs)(0, 0));
    const IterationAnalysis& a = ctrl.predicted()[i];
    const double c = std::max(0.0, 1.0 - g);
    EXPECT_NEAR(a.contraction(0), c, 1e-12) << hz[i] << " Hz";
    (g >= 1.0 ? at_or_above_one : below_one) += 1;
    // The predicted range: c^n <= 0.01 first at n = ceil(-2 / log10 c); floor when c^n is within
    // rounding of 0.01 (RepetitionsToReach's own rule).
    const double exact = c > 0.0 ? -2.0 / std::log10(c) : 1.0;
    const double lo = std::max(1.0, std::floor(exact)), hi = std::max(1.0, std::ceil(exact));
    int measured = -1;
    for (int j = 1; j < kEq32Repetitions && measured < 0; ++j) {
      if (std::abs(E[j](static_cast<Index>(i), 0)) <=
          0.01 * std::abs(E[0](static_cast<Index>(i), 0)) * (1.0 + 1e-9)) {
        measured = j;
      }
    }
    EXPECT_GE(measured, lo) << hz[i] << " Hz";
    EXPECT_LE(measured, hi) << hz[i] << " Hz";
    EXPECT_EQ(measured, a.repetitions_to_40db(0)) << hz[i] << " Hz";
    std::printf(
        "[ figures  ] eq32 at %g Hz: |G| %.3f, contraction %.3f, -40 dB in %d repetitions "
        "(predicted %g)\n",
        hz[i], g, c, measured, a.repetitions_to_40db(0));
  }
  EXPECT_EQ(at_or_above_one, 1);  // the premise: the plant's gain crosses 1 plant unit
  EXPECT_EQ(below_one, 4);
}

// Hatonen et al. 2007, Remark 1, on the closed loop: a 3-sensor, 2-actuator plant with the svd,
// reginv and adjoint laws and the exact model. The residual phasor at each tone converges to
// the least-squares limit (I - G G^+) D, the disturbance's part outside range(G); the slowest
// controlled direction's contraction^n bounds what is left of the rest after n repetitions.
TEST(FrequencyDomainClearBox, TallPlantResidualConvergesToTheLeastSquaresLimit) {
  const FirPlant plant = RandomFir(3, 2, 71);
  const Tones d = RandomTones(kBinTones, 3, 72);
  const std::vector<MatrixXcd> G = plant.Responses(kBinTones, kFs);
  double smax = 0.0;
  for (const MatrixXcd& g : G)
    smax = std::max(smax, Eigen::JacobiSVD<MatrixXcd>(g).singularValues()(0));
  constexpr int kTallRepetitions = 40;
  for (LearningLaw law :
       {LearningLaw::kSvd, LearningLaw::kRegularizedInverse, LearningLaw::kAdjoint}) {
    FrequencyDomainClearBoxOptions o = BinOptions();
    o.learning.law = law;
    o.learning.adjoint_gain = 1.0 / (smax * smax);  // adjoint only: eq. (8)'s bound halved
    FrequencyDomainClearBox ctrl(G, kFs, o);
    const LoopRecord run = Simulate(ctrl, plant, d, kFs, kTallRepetitions + 1);
    const MatrixXcd E = WindowPhasors(ctrl, run, kBinTones, kFs, kTallRepetitions);
    for (std::size_t i = 0; i < kBinTones.size(); ++i) {
      const IterationAnalysis& a = ctrl.predicted()[i];
      EXPECT_EQ(a.OutsideRange(), 1) << ToString(law);
      EXPECT_TRUE(a.converges()) << ToString(law);
      const Eigen::VectorXcd d0 = d.D.row(static_cast<Index>(i)).transpose();
      const MatrixXcd pinv = G[i].completeOrthogonalDecomposition().pseudoInverse();
      const Eigen::VectorXcd limit = d0 - G[i] * (pinv * d0);
      const Eigen::VectorXcd e = E.row(static_cast<Index>(i)).transpose();
      const double left = std::pow(a.ControlledRadius(), kTallRepetitions) * d0.norm();
      EXPECT_LT((e - limit).norm(), left + kExactTol * d0.norm())
          << ToString(law) << " at " << kBinTones[i] << " Hz";
      // The limit is a real floor: a sizeable part of the disturbance is outside range(G).
      EXPECT_GT(limit.norm(), 0.1 * d0.norm());
      std::printf(
          "[ figures  ] 3x2 %s at %g Hz: |e_40| %.6f, LS limit |(I - G G^+) d| %.6f, "
          "|d| %.6f, |e_40 - limit| %.2e\n",
          ToString(law).c_str(), kBinTones[i], e.norm(), limit.norm(), d0.norm(),
          (e - limit).norm());
    }
  }
}

TEST(FrequencyDomainClearBox, FreezeStopsTheUpdates) {
  const FirPlant plant = RandomFir(3, 3, 51);
  const Tones d = RandomTones(kBinTones, 3, 52);
  FrequencyDomainClearBox ctrl(plant.Responses(kBinTones, kFs), kFs, BinOptions());
  MatrixXcd at_freeze;
  const LoopRecord run = Simulate(ctrl, plant, d, kFs, 8, 1.0, [&](int j) {
    if (j == 3) {
      ctrl.Freeze(true);
      at_freeze = ctrl.phasors();
    }
    if (j == 6) {
      EXPECT_TRUE(MatrixNear(ctrl.phasors(), at_freeze, 0.0));  // unchanged while frozen
      ctrl.Freeze(false);
    }
  });
  EXPECT_EQ(ctrl.repetitions_done(), 8);
  // Repetitions 3, 4, 5 and 6 are all played with the phasors frozen after repetition 2.
  const MatrixXcd E3 = WindowPhasors(ctrl, run, kBinTones, kFs, 3);
  EXPECT_TRUE(MatrixNear(WindowPhasors(ctrl, run, kBinTones, kFs, 6), E3, kExactTol));
  // Unfrozen at the start of 6, so 7 halves 6.
  EXPECT_TRUE(MatrixNear(WindowPhasors(ctrl, run, kBinTones, kFs, 7), 0.5 * E3, kExactTol));
}

TEST(FrequencyDomainClearBox, AllocationStartHoldsTheCommandUntilThen) {
  const LimitedCase c;
  FrequencyDomainClearBoxOptions o = c.Options(CancellationAllocationRule::kQp);
  o.allocation_start = 3;
  FrequencyDomainClearBox ctrl(c.plant.Responses(kBinTones, kFs), kFs, o);
  Simulate(ctrl, c.plant, c.d, kFs, 2);
  EXPECT_TRUE(ctrl.phasors().isZero(0.0));
  Simulate(ctrl, c.plant, c.d, kFs, 1);  // (the plant restarts from rest; settle covers it)
  EXPECT_FALSE(ctrl.phasors().isZero(0.0));
}

TEST(FrequencyDomainClearBox, UpdateAppliesOneRepetitionFromAWindow) {
  const FirPlant plant = SisoFir();
  const std::vector<MatrixXcd> G = plant.Responses(kBinTones, kFs);
  FrequencyDomainClearBox ctrl(G, kFs, BinOptions());
  // A window holding error phasors Y at absolute time k0: U = 0 - L Y (beta = 0).
  const Tones y = RandomTones(kBinTones, 1, 61);
  const long long k0 = 12345;
  MatrixXd window(200, 1);
  for (Index k = 0; k < 200; ++k) {
    double v = 0.0;
    for (Index i = 0; i < 3; ++i) {
      v += std::real(y.D(i, 0) * std::polar(1.0, 2.0 * M_PI * kBinTones[i] / kFs *
                                                     static_cast<double>(k0 + k)));
    }
    window(k, 0) = v;
  }
  ctrl.Update(window, k0);
  for (Index i = 0; i < 3; ++i) {
    EXPECT_NEAR(std::abs(ctrl.phasors()(i, 0) + ctrl.learning_matrices()[i](0, 0) * y.D(i, 0)), 0.0,
                kExactTol);
  }
  EXPECT_EQ(ctrl.repetitions_done(), 1);
  EXPECT_THROW(ctrl.Update(MatrixXd::Zero(199, 1), 0), Error);
}

TEST(FrequencyDomainClearBox, CommandAndObserveDoNotAllocate) {
#if !VIBISO_FDCB_COUNT_MALLOC
  GTEST_SKIP() << "allocation counting is off under AddressSanitizer";
#else
  const FirPlant plant = RandomFir(3, 3, 71);
  const Tones d = RandomTones(kBinTones, 3, 72);
  for (int batch : {200, 333}) {  // FFT path, joint-fit path
    FrequencyDomainClearBoxOptions o = BinOptions();
    o.batch = batch;
    FrequencyDomainClearBox ctrl(plant.Responses(kBinTones, kFs), kFs, o);
    const Index n = 3 * ctrl.RepetitionSamples();
    MatrixXd u = MatrixXd::Zero(n, 3);
    VectorXd x(0), uk(3), yk(3);
    g_allocations = 0;
    for (Index k = 0; k < n; ++k) {
      g_counting = true;
      ctrl.Command(x, uk);
      g_counting = false;
      u.row(k) = uk.transpose();
      yk.setZero();
      for (std::size_t j = 0; j < plant.taps.size() && static_cast<Index>(j) <= k; ++j) {
        yk.noalias() += plant.taps[j] * u.row(k - static_cast<Index>(j)).transpose();
      }
      yk += (d.D.row(0).transpose() * std::polar(1.0, 0.3 * k)).real();
      g_counting = true;
      ctrl.Observe(yk, uk);
      g_counting = false;
    }
    EXPECT_EQ(ctrl.repetitions_done(), 3);
    EXPECT_EQ(g_allocations.load(), 0) << "batch " << batch;
    EXPECT_FALSE(ctrl.phasors().isZero(0.0));  // the updates really ran
  }
#endif
}

TEST(FrequencyDomainClearBox, AutomaticBatchTakesWholePeriodsWhenThereAreSome) {
  const FirPlant plant = SisoFir();
  const std::vector<double> uqp = {60.0, 75.0, 95.0, 120.0, 150.0};
  FrequencyDomainClearBoxOptions o;
  o.frequencies_hz = uqp;
  FrequencyDomainClearBox whole(plant.Responses(uqp, 2000.0), 2000.0, o);
  EXPECT_EQ(whole.batch(), 400);  // min_batch_s 0.1 s = 200 samples; 400 holds whole periods
  EXPECT_EQ(whole.settle(), 200);
  EXPECT_EQ(whole.RepetitionSamples(), 600);
  EXPECT_TRUE(whole.synchronous());
  // 100 sqrt(2) Hz never fits whole periods: ceil(min_batch_s fs), the joint fit.
  o.frequencies_hz = {100.0 * M_SQRT2};
  FrequencyDomainClearBox none(plant.Responses(o.frequencies_hz, 2000.0), 2000.0, o);
  EXPECT_EQ(none.batch(), 200);
  EXPECT_FALSE(none.synchronous());
}

TEST(FrequencyDomainClearBox, CoefficientsAndTrackedFollowTheDocumentedOrder) {
  const FirPlant plant = RandomFir(2, 2, 81);
  const std::vector<double> hz = {50.0, 85.0};
  FrequencyDomainClearBox ctrl(plant.Responses(hz, kFs), kFs, BinOptions(hz));
  MatrixXcd U(2, 2);
  U << cd(1, 2), cd(3, 4), cd(5, 6), cd(7, 8);
  ctrl.SetPhasors(U);
  ASSERT_EQ(ctrl.CoefficientCount(), 8);
  VectorXd coef(8);
  ctrl.Coefficients(coef);
  EXPECT_TRUE(MatrixNear(coef, (VectorXd(8) << 1, 2, 3, 4, 5, 6, 7, 8).finished(), 0.0));
  const std::vector<std::string> names = {"repetition", "alpha_50hz", "residual_50hz", "alpha_85hz",
                                          "residual_85hz"};
  EXPECT_EQ(ctrl.TrackedNames(), names);
  VectorXd tracked(5);
  ctrl.Tracked(tracked);
  EXPECT_EQ(tracked(0), 0.0);
  EXPECT_EQ(tracked(1), 1.0);  // kNone: everything cancelled
  // The command is the documented sum of tones: u(0) = Re(sum_i U_i) at k = 0.
  VectorXd u(2);
  ctrl.Command(VectorXd(0), u);
  EXPECT_NEAR(u(0), 1.0 + 5.0, 1e-15);
  EXPECT_NEAR(u(1), 3.0 + 7.0, 1e-15);
  EXPECT_THROW(ctrl.SetPhasors(MatrixXcd::Zero(3, 2)), Error);
}

TEST(FrequencyDomainClearBox, HealthyUntilAPhasorIsNotFinite) {
  const FirPlant plant = SisoFir();
  FrequencyDomainClearBox ctrl(plant.Responses(kBinTones, kFs), kFs, BinOptions());
  std::string why;
  EXPECT_TRUE(ctrl.Healthy(&why));
  MatrixXcd U = MatrixXcd::Zero(3, 1);
  U(1, 0) = cd(NAN, 0.0);
  ctrl.SetPhasors(U);
  EXPECT_FALSE(ctrl.Healthy(&why));
  EXPECT_NE(why.find("85 Hz"), std::string::npos) << why;
  EXPECT_FALSE(ctrl.Healthy(nullptr));
}

TEST(FrequencyDomainClearBox, DescribeGivesTheResolvedOptionsAndPrediction) {
  const FirPlant plant = SisoFir();
  FrequencyDomainClearBox ctrl(plant.Responses(kBinTones, kFs), kFs, BinOptions());
  EXPECT_EQ(ctrl.method(), "fdcb");
  const std::string text = ctrl.Describe();
  for (const char* part : {"frequency-domain clear box", "50 85 120", "settle 20 + batch 200",
                           "FFT bins", "gamma 0.5", "0.5 0.5 0.5", "allocation: none"}) {
    EXPECT_NE(text.find(part), std::string::npos) << part << "\n" << text;
  }
}

TEST(FrequencyDomainClearBox, BadOptionsNameTheOption) {
  const FirPlant plant = SisoFir();
  const std::vector<MatrixXcd> G = plant.Responses(kBinTones, kFs);
  auto expect = [&](const std::string& option,
                    const std::function<void(FrequencyDomainClearBoxOptions&)>& change) {
    FrequencyDomainClearBoxOptions o = BinOptions();
    change(o);
    try {
      FrequencyDomainClearBox ctrl(G, kFs, o);
      ADD_FAILURE() << "no error for " << option;
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::kUsage) << e.what();
      EXPECT_EQ(std::string(e.what()).rfind(option, 0), 0u) << e.what();
    }
  };
  expect("fdcb.frequencies_hz[2]", [](auto& o) { o.frequencies_hz[1] = 600.0; });
  expect("fdcb.frequencies_hz[3]", [](auto& o) { o.frequencies_hz[2] = 50.0; });
  expect("fdcb.frequencies_hz", [](auto& o) { o.frequencies_hz.clear(); });
  expect("fdcb.batch", [](auto& o) { o.batch = 6; });
  expect("fdcb.min_batch_s", [](auto& o) {
    o.batch = 0;
    o.min_batch_s = 0.0;
  });
  expect("fdcb.max_batch_s", [](auto& o) {
    o.batch = 0;
    o.max_batch_s = 0.05;
  });
  expect("fdcb.settle", [](auto& o) { o.settle = -2; });
  expect("fdcb.learning.gain", [](auto& o) { o.learning.gain = 1.5; });
  expect("fdcb.u_max", [](auto& o) { o.allocation = CancellationAllocationRule::kQp; });
  expect("fdcb.u_max", [](auto& o) { o.u_max = VectorXd::Ones(2); });
  expect("fdcb.u_max[1]", [](auto& o) { o.u_max = VectorXd::Zero(1); });
  expect("fdcb.allocation_start", [](auto& o) { o.allocation_start = 0; });
  expect("fdcb.qp.tolerance", [](auto& o) { o.qp.tolerance = -1.0; });
  expect("fdcb.qp.max_evaluations", [](auto& o) { o.qp.max_evaluations = 0; });
}

TEST(FrequencyDomainClearBox, BadPlantResponsesAreRejected) {
  const FirPlant plant = SisoFir();
  std::vector<MatrixXcd> G = plant.Responses(kBinTones, kFs);
  G.pop_back();
  EXPECT_THROW(FrequencyDomainClearBox(G, kFs, BinOptions()), Error);
  EXPECT_THROW(FrequencyDomainClearBox({}, kFs, BinOptions()), Error);
  G = plant.Responses(kBinTones, kFs);
  G[1] = MatrixXcd::Zero(2, 1);
  EXPECT_THROW(FrequencyDomainClearBox(G, kFs, BinOptions()), Error);
  // Phase cancellation needs a square G: a NumericalError naming the frequency.
  G = RandomFir(2, 3, 9).Responses(kBinTones, kFs);
  ExpectErrorNaming([&] { FrequencyDomainClearBox ctrl(G, kFs, BinOptions()); },
                    ErrorKind::kNumerical, "50 Hz");
}

TEST(CancellationAllocationRule, RoundTripsThroughItsName) {
  for (CancellationAllocationRule rule :
       {CancellationAllocationRule::kNone, CancellationAllocationRule::kYesNo,
        CancellationAllocationRule::kQp}) {
    EXPECT_EQ(CancellationAllocationRuleFromString(ToString(rule), "--allocation"), rule);
  }
  try {
    CancellationAllocationRuleFromString("maybe", "--allocation");
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("--allocation"), std::string::npos);
  }
}

}  // namespace
}  // namespace vibiso
