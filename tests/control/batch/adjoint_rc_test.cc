#include "vibiso/control/batch/adjoint_rc.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <random>
#include <vector>

#include "test_util.h"
#include "vibiso/control/batch/learning_gain.h"
#include "vibiso/control/plant_fir.h"
#include "vibiso/core/error.h"
#include "vibiso/plant/builtin.h"
#include "vibiso/plant/c2d.h"
#include "vibiso/plant/frequency_response.h"

namespace vibiso {
namespace {

using testing::RandomNormal;
using Complex = std::complex<double>;

// Batch form on a periodic steady-state plant: E_p = (I - b G G^H) E_{p-1} holds exactly, so the
// only error is rounding in the FFTs and the per-bin products (relative to |E_0|).
constexpr double kBatchExactTol = 1e-12;
// Causal form in a per-sample loop: the contraction per period is |1 - b lambda_i| only to first
// order in b (eq. 20: the poles satisfy z^N = 1 - b lambda_i(G(z) G(1/z)^T) off the unit circle),
// and a decaying mode is not a pure tone over a period (leakage between bins and directions).
// Measured on the random plants below at b = 0.3 / lambda_max over periods 1-4: worst
// |measured - predicted| = 0.012 (it grows with b: 0.0008 at 0.1 / lambda_max, and beyond
// 0.6 / lambda_max the fast directions sink under the slower ones' leakage within a few
// periods). The tolerance leaves a margin of 2.5; a wrong law (the error window one sample
// late) is off by 0.4.
constexpr double kCausalContractionTol = 0.03;
// Steady state of either form: the command that cancels the disturbance, u* = -G^-1 D at each
// harmonic; reached to this relative accuracy after the periods run below.
constexpr double kSteadyStateTol = 1e-7;
// Error "-> 0": the last period's RMS below this fraction of the first's.
constexpr double kConvergedFraction = 1e-8;
// FIR of the naval mount against its state-space response at 60 Hz: truncation after 1 s
// (the 60 Hz mode's envelope e^{-zeta w t}, zeta = 0.075, is below 1e-12 by then).
constexpr double kFirVsStateSpaceTol = 1e-6;
// Proposition 1's sup against an independent evaluation on the same grid: rounding.
constexpr double kGridTol = 1e-10;

// A square q x q FIR with one sample of delay (G_0 = 0), dominated by G_1 = 1.5 I so G(e^{iw})
// is invertible at every frequency (Proposition 1 can hold), with decaying random cross-coupling.
FirModel AdjointRandomFir(int q, int taps, double dt, std::mt19937_64& rng) {
  FirModel fir;
  fir.dt = dt;
  fir.taps.push_back(Eigen::MatrixXd::Zero(q, q));
  for (int j = 1; j < taps; ++j) {
    Eigen::MatrixXd g = 0.3 * std::pow(0.6, j - 1) * RandomNormal(q, q, rng) / std::sqrt(q);
    if (j == 1) g += 1.5 * Eigen::MatrixXd::Identity(q, q);
    fir.taps.push_back(g);
  }
  fir.truncation_error = Eigen::MatrixXd::Zero(q, q);
  return fir;
}

// d(t) = sum_h Re(a_h e^{i 2 pi n_h t / N}): a few harmonics of the period.
struct Disturbance {
  std::vector<int> harmonics;
  std::vector<Eigen::VectorXcd> amplitudes;
  Eigen::VectorXd At(long long t, int N) const {
    Eigen::VectorXd d = Eigen::VectorXd::Zero(amplitudes[0].size());
    for (std::size_t h = 0; h < harmonics.size(); ++h) {
      const double w = 2.0 * M_PI * harmonics[h] * static_cast<double>(t % N) / N;
      d += (amplitudes[h] * Complex(std::cos(w), std::sin(w))).real();
    }
    return d;
  }
};

Disturbance RandomDisturbance(int q, std::vector<int> harmonics, std::mt19937_64& rng) {
  Disturbance d;
  d.harmonics = std::move(harmonics);
  for (std::size_t h = 0; h < d.harmonics.size(); ++h) {
    d.amplitudes.push_back(RandomNormal(q, 1, rng).col(0).cast<Complex>() +
                           Complex(0, 1) * RandomNormal(q, 1, rng).col(0).cast<Complex>());
  }
  return d;
}

// Bin n of the N-point DFT of samples [p N, (p + 1) N) of x (T x q), as a q-vector.
Eigen::VectorXcd Phasor(const Eigen::MatrixXd& x, int N, int p, int n) {
  Eigen::VectorXcd X = Eigen::VectorXcd::Zero(x.cols());
  for (int tau = 0; tau < N; ++tau) {
    const double w = -2.0 * M_PI * n * tau / N;
    X += Complex(std::cos(w), std::sin(w)) * x.row(p * N + tau).transpose().cast<Complex>();
  }
  return X;
}

Eigen::MatrixXcd BinResponse(const FirModel& fir, int n, int N) {
  return FirFrequencyResponse(fir, n / (N * fir.dt));
}

// The batch form with the plant's output over each period its periodic steady state,
// y_p(tau) = d(tau) + sum_j G_j u_p((tau - j) mod N) (a per-repetition replay). y_p depends on
// the whole period's command, so the period is played frozen (Observe then only records) and
// the update is UpdateBatch, what Observe calls at a period's end.
Eigen::MatrixXd RunPeriodicSteadyState(AdjointRepetitiveController& c, const FirModel& fir,
                                       const Disturbance& d, int periods) {
  const int N = c.period();
  const Eigen::Index q = c.sensors(), m = c.actuators();
  Eigen::MatrixXd y(static_cast<Eigen::Index>(periods) * N, q);
  Eigen::MatrixXd u_p(N, m), y_p(N, q);
  Eigen::VectorXd x(0), u(m);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(q);
  c.Freeze(true);
  for (int p = 0; p < periods; ++p) {
    for (int tau = 0; tau < N; ++tau) {
      c.Command(x, u);
      u_p.row(tau) = u.transpose();
      c.Observe(zero, u);
    }
    for (int tau = 0; tau < N; ++tau) {
      Eigen::VectorXd yt = d.At(tau, N);
      for (int j = 0; j < fir.length(); ++j) {
        yt += fir.taps[j] * u_p.row(((tau - j) % N + N) % N).transpose();
      }
      y_p.row(tau) = yt.transpose();
    }
    y.middleRows(static_cast<Eigen::Index>(p) * N, N) = y_p;
    c.UpdateBatch(y_p);
  }
  return y;
}

struct Record {
  Eigen::MatrixXd y, u;
};

// The per-sample closed loop with the FIR plant from rest: y(t) = d(t) + sum_j G_j u(t - j).
Record RunPerSample(AdjointRepetitiveController& c, const FirModel& fir, const Disturbance& d,
                    int periods) {
  const int N = c.period();
  const Eigen::Index T = static_cast<Eigen::Index>(periods) * N;
  Record r{Eigen::MatrixXd(T, c.sensors()), Eigen::MatrixXd(T, c.actuators())};
  Eigen::VectorXd x(0), u(c.actuators());
  for (Eigen::Index t = 0; t < T; ++t) {
    c.Command(x, u);
    r.u.row(t) = u.transpose();
    Eigen::VectorXd yt = d.At(t, N);
    for (Eigen::Index j = 0; j < fir.length() && j <= t; ++j) {
      yt += fir.taps[j] * r.u.row(t - j).transpose();
    }
    r.y.row(t) = yt.transpose();
    c.Observe(yt, u);
  }
  return r;
}

double PeriodRms(const Eigen::MatrixXd& y, int N, int p) {
  return std::sqrt(y.middleRows(static_cast<Eigen::Index>(p) * N, N).squaredNorm() / N);
}

// Eigenvalues of G G^H, descending, independently of learning_gain.
Eigen::VectorXd GGHEigenvalues(const Eigen::MatrixXcd& g) {
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXcd> es(g * g.adjoint());
  return es.eigenvalues().reverse();
}

struct Case {
  int q, N, J;
};
const Case kCases[] = {{2, 16, 5}, {3, 24, 12}, {4, 24, 24}, {5, 20, 9}, {6, 32, 32}};
const std::vector<int> kHarmonics = {1, 2, 5};

AdjointRcOptions AdjointOptions(int N, double b, AdjointForm form) {
  AdjointRcOptions o;
  o.period = N;
  o.gain = b;
  o.form = form;
  return o;
}

// A random plant for one of kCases, a disturbance at kHarmonics on it, and the gain `fraction` of
// Proposition 1's bound 1 / lambda_max.
struct AdjointLoop {
  FirModel fir;
  Disturbance d;
  double b;

  // The controller of `form` for period N at this gain.
  AdjointRepetitiveController Controller(int N, AdjointForm form) const {
    return AdjointRepetitiveController(fir, 1000.0, AdjointOptions(N, b, form));
  }
  // One period of the iteration at a bin where the plant's response is g: E -> (I - b G G^H) E.
  IterationAnalysis Iteration(const Eigen::MatrixXcd& g) const {
    return AnalyseIteration(g, b * g.adjoint());
  }
};

AdjointLoop RandomAdjointLoop(const Case& cs, double fraction, std::mt19937_64& rng) {
  AdjointLoop loop;
  loop.fir = AdjointRandomFir(cs.q, cs.J, 1e-3, rng);
  loop.d = RandomDisturbance(cs.q, kHarmonics, rng);
  loop.b = fraction * CheckProposition1(loop.fir, 1.0).gain_bound;
  return loop;
}

// The commands (T x m) the controller gives when it observes the record y (T x q), with the
// commands fed back as applied: the law alone, no plant.
Eigen::MatrixXd DriveOpenLoop(FeedforwardController& c, const Eigen::MatrixXd& y) {
  Eigen::MatrixXd u(y.rows(), c.actuators());
  Eigen::VectorXd x(0), ut(c.actuators());
  for (Eigen::Index t = 0; t < y.rows(); ++t) {
    c.Command(x, ut);
    u.row(t) = ut.transpose();
    c.Observe(y.row(t).transpose(), ut);
  }
  return u;
}

TEST(AdjointRc, BatchFormContractsEachDirectionByExactlyOneMinusBLambda) {
  std::mt19937_64 rng(101);
  double worst = 0.0;
  for (const Case& cs : kCases) {
    const AdjointLoop loop = RandomAdjointLoop(cs, 0.9, rng);
    AdjointRepetitiveController c = loop.Controller(cs.N, AdjointForm::kBatch);
    const int periods = 6;
    const Eigen::MatrixXd y = RunPeriodicSteadyState(c, loop.fir, loop.d, periods);
    for (int n : kHarmonics) {
      const Eigen::MatrixXcd g = BinResponse(loop.fir, n, cs.N);
      const IterationAnalysis a = loop.Iteration(g);
      // The prediction is |1 - b lambda_i(G G^H)| (eq. 9), checked independently.
      Eigen::VectorXd expected = (1.0 - loop.b * GGHEigenvalues(g).array()).abs();
      std::sort(expected.data(), expected.data() + expected.size(), std::greater<double>());
      ASSERT_TRUE(testing::MatrixNear(a.contraction, expected, kBatchExactTol));
      const double scale = Phasor(y, cs.N, 0, n).norm();
      for (int p = 0; p + 1 < periods; ++p) {
        const Eigen::VectorXcd c0 = a.coordinates * Phasor(y, cs.N, p, n);
        const Eigen::VectorXcd c1 = a.coordinates * Phasor(y, cs.N, p + 1, n);
        const double err = (c1 - a.eigenvalues.cwiseProduct(c0)).norm() / scale;
        worst = std::max(worst, err);
        EXPECT_LE(err, kBatchExactTol) << "q = " << cs.q << ", harmonic " << n << ", period " << p;
        if (p == 0) {
          for (int i = 0; i < cs.q; ++i) {
            EXPECT_NEAR(std::abs(c1(i)) / std::abs(c0(i)), a.contraction(i), kBatchExactTol * 10)
                << "q = " << cs.q << ", harmonic " << n << ", direction " << i;
          }
        }
      }
    }
  }
  std::printf("batch form, b = 0.9 / lambda_max: worst |c_p+1 - mu c_p| / |E_0| = %.3g\n", worst);
}

TEST(AdjointRc, CausalFormContractsEachDirectionApproximatelyByOneMinusBLambda) {
  std::mt19937_64 rng(102);
  double worst = 0.0;
  for (const Case& cs : kCases) {
    const AdjointLoop loop = RandomAdjointLoop(cs, 0.3, rng);
    AdjointRepetitiveController c = loop.Controller(cs.N, AdjointForm::kCausal);
    const int periods = 6;
    const Record r = RunPerSample(c, loop.fir, loop.d, periods);
    for (int n : kHarmonics) {
      const Eigen::MatrixXcd g = BinResponse(loop.fir, n, cs.N);
      const IterationAnalysis a = loop.Iteration(g);
      for (int p = 1; p + 1 < periods; ++p) {
        const Eigen::VectorXcd c0 = a.coordinates * Phasor(r.y, cs.N, p, n);
        const Eigen::VectorXcd c1 = a.coordinates * Phasor(r.y, cs.N, p + 1, n);
        for (int i = 0; i < cs.q; ++i) {
          const double measured = std::abs(c1(i)) / std::abs(c0(i));
          worst = std::max(worst, std::abs(measured - a.contraction(i)));
          EXPECT_NEAR(measured, a.contraction(i), kCausalContractionTol)
              << "q = " << cs.q << ", harmonic " << n << ", period " << p << ", direction " << i;
        }
      }
    }
  }
  std::printf("causal form, b = 0.3 / lambda_max: worst |measured - predicted| contraction %.3g\n",
              worst);
}

// The law itself, against a direct evaluation of its sums on an arbitrary (open-loop) y.
TEST(AdjointRc, CausalCommandIsTheAdjointLawOnThePastErrors) {
  std::mt19937_64 rng(103);
  const int q = 3, N = 10, J = 7;
  FirModel fir = AdjointRandomFir(q, J, 1e-3, rng);
  fir.taps[0] = RandomNormal(q, q, rng);  // a feedthrough tap too
  const double b = 0.05;
  AdjointRepetitiveController c(fir, 1000.0, AdjointOptions(N, b, AdjointForm::kCausal));
  const int T = 5 * N;
  const Eigen::MatrixXd y = RandomNormal(T, q, rng);
  const Eigen::MatrixXd u = DriveOpenLoop(c, y);
  for (int t = 0; t < T; ++t) {
    // u(t) = u(t - N) - b sum_i G_i^T y(t - N + i), with u, y = 0 before t = 0.
    Eigen::VectorXd expected =
        t >= N ? Eigen::VectorXd(u.row(t - N).transpose()) : Eigen::VectorXd::Zero(q);
    for (int i = 0; i < J; ++i) {
      if (t - N + i >= 0) expected -= b * fir.taps[i].transpose() * y.row(t - N + i).transpose();
    }
    ASSERT_TRUE(testing::MatrixNear(u.row(t).transpose(), expected, kBatchExactTol)) << "t = " << t;
  }
}

TEST(AdjointRc, BatchCommandIsTheCircularAdjointLawOnThePreviousPeriod) {
  std::mt19937_64 rng(104);
  for (int N : {9, 12}) {  // odd and even FFT lengths
    const int q = 2, J = N;
    const FirModel fir = AdjointRandomFir(q, J, 1e-3, rng);
    const double b = 0.05;
    AdjointRepetitiveController c(fir, 1000.0, AdjointOptions(N, b, AdjointForm::kBatch));
    const int T = 4 * N;
    const Eigen::MatrixXd y = RandomNormal(T, q, rng);
    const Eigen::MatrixXd u = DriveOpenLoop(c, y);
    for (int t = 0; t < T; ++t) {
      const int p = t / N, tau = t % N;
      // u_p(tau) = u_{p-1}(tau) - b sum_i G_i^T y_{p-1}((tau + i) mod N); u_0 = 0.
      Eigen::VectorXd expected = Eigen::VectorXd::Zero(q);
      if (p > 0) {
        expected = u.row(t - N).transpose();
        for (int i = 0; i < J; ++i) {
          expected -= b * fir.taps[i].transpose() * y.row((p - 1) * N + (tau + i) % N).transpose();
        }
      }
      ASSERT_TRUE(testing::MatrixNear(u.row(t).transpose(), expected, kBatchExactTol))
          << "N = " << N << ", t = " << t;
    }
  }
}

TEST(AdjointRc, ErrorVanishesWhenProposition1Holds) {
  std::mt19937_64 rng(105);
  for (const Case& cs : kCases) {
    const AdjointLoop loop = RandomAdjointLoop(cs, 0.99, rng);
    const Proposition1Check check = CheckProposition1(loop.fir, loop.b);
    ASSERT_TRUE(check.satisfied) << "q = " << cs.q << ": sup norm " << check.sup_norm;
    // Enough periods for the slowest frequency (contraction <= sup_norm) to fall 1e-10.
    const int periods = static_cast<int>(std::ceil(std::log(1e-10) / std::log(check.sup_norm))) + 5;
    ASSERT_LT(periods, 3000) << "q = " << cs.q;
    AdjointRepetitiveController c = loop.Controller(cs.N, AdjointForm::kCausal);
    const Record r = RunPerSample(c, loop.fir, loop.d, periods);
    EXPECT_LT(PeriodRms(r.y, cs.N, periods - 1), kConvergedFraction * PeriodRms(r.y, cs.N, 0))
        << "q = " << cs.q << " after " << periods << " periods";
    EXPECT_TRUE(c.Healthy(nullptr));
  }
}

// Hatonen et al. 2007, Remark 1, for the time-domain law itself: with more sensors than
// actuators (q = 3 > m = 2) the error cannot vanish, and the adjoint update u += b G^T e stops
// where G^H(e^{i w}) E = 0 at every harmonic, i.e. at the least-squares residual
// E_inf = (I - G G^+) D per harmonic (G's pseudo-inverse at that bin, computed independently by
// SVD). The per-sample closed loop, causal form, from rest.
TEST(AdjointRc, TallPlantCausalFormConvergesToTheLeastSquaresResidual) {
  std::mt19937_64 rng(109);
  constexpr int kTallN = 24, kTallQ = 3, kTallM = 2, kTallTaps = 10;
  FirModel fir;
  fir.dt = 1e-3;
  fir.taps.push_back(Eigen::MatrixXd::Zero(kTallQ, kTallM));
  for (int j = 1; j < kTallTaps; ++j) {
    Eigen::MatrixXd g = 0.3 * std::pow(0.6, j - 1) * RandomNormal(kTallQ, kTallM, rng);
    if (j == 1) g += 1.5 * Eigen::MatrixXd::Identity(kTallQ, kTallM);
    fir.taps.push_back(g);
  }
  fir.truncation_error = Eigen::MatrixXd::Zero(kTallQ, kTallM);
  const Disturbance d = RandomDisturbance(kTallQ, kHarmonics, rng);
  const double b = 0.9 * CheckProposition1(fir, 1.0).gain_bound;
  // Periods for the slowest direction in range(G) at the harmonics to fall 1e-10.
  double slowest = 0.0;
  for (int n : kHarmonics) {
    const Eigen::VectorXd lambda = GGHEigenvalues(BinResponse(fir, n, kTallN));
    ASSERT_LT(lambda(kTallQ - 1), 1e-12 * lambda(0)) << "a 3 x 2 G G^H has a zero eigenvalue";
    slowest = std::max(slowest, std::abs(1.0 - b * lambda(kTallM - 1)));
  }
  const int periods = static_cast<int>(std::ceil(std::log(1e-10) / std::log(slowest))) + 5;
  ASSERT_LT(periods, 3000);
  AdjointRepetitiveController c(fir, 1000.0, AdjointOptions(kTallN, b, AdjointForm::kCausal));
  const Record r = RunPerSample(c, fir, d, periods);
  Eigen::MatrixXd disturbance(kTallN, kTallQ);
  for (int t = 0; t < kTallN; ++t) disturbance.row(t) = d.At(t, kTallN).transpose();
  for (int n : kHarmonics) {
    const Eigen::MatrixXcd g = BinResponse(fir, n, kTallN);
    const Eigen::JacobiSVD<Eigen::MatrixXcd> svd(g, Eigen::ComputeThinU | Eigen::ComputeThinV);
    const Eigen::MatrixXcd projector = svd.matrixU() * svd.matrixU().adjoint();  // G G^+
    const Eigen::VectorXcd dn = Phasor(disturbance, kTallN, 0, n);
    const Eigen::VectorXcd limit = dn - projector * dn;
    const Eigen::VectorXcd measured = Phasor(r.y, kTallN, periods - 1, n);
    // The premise: a sizeable part of the disturbance lies outside range(G).
    ASSERT_GT(limit.norm(), 0.05 * dn.norm()) << "harmonic " << n;
    EXPECT_LT((measured - limit).norm(), kSteadyStateTol * dn.norm())
        << "harmonic " << n << ": |E - (I - G G^+) D| = " << (measured - limit).norm()
        << " against |D| = " << dn.norm() << " after " << periods << " periods";
  }
  EXPECT_TRUE(c.Healthy(nullptr));
}

TEST(AdjointRc, CausalAndBatchFormsReachTheSameCancellingCommand) {
  std::mt19937_64 rng(106);
  for (const Case& cs : kCases) {
    const AdjointLoop loop = RandomAdjointLoop(cs, 0.5, rng);
    const int periods = 150;
    AdjointRepetitiveController causal = loop.Controller(cs.N, AdjointForm::kCausal);
    AdjointRepetitiveController batch = loop.Controller(cs.N, AdjointForm::kBatch);
    const Record rc = RunPerSample(causal, loop.fir, loop.d, periods);
    const Record rb = RunPerSample(batch, loop.fir, loop.d, periods);
    // u* = sum_h Re(U_h e^{i w_h t}), U_h = -G(w_h)^-1 a_h: the command that cancels d.
    const Eigen::Index last = static_cast<Eigen::Index>(periods - 1) * cs.N;
    Eigen::MatrixXd u_star = Eigen::MatrixXd::Zero(cs.N, cs.q);
    for (std::size_t h = 0; h < kHarmonics.size(); ++h) {
      const Eigen::VectorXcd U =
          -BinResponse(loop.fir, kHarmonics[h], cs.N).partialPivLu().solve(loop.d.amplitudes[h]);
      for (int tau = 0; tau < cs.N; ++tau) {
        const double w = 2.0 * M_PI * kHarmonics[h] * tau / cs.N;
        u_star.row(tau) += (U * Complex(std::cos(w), std::sin(w))).real().transpose();
      }
    }
    const double scale = u_star.norm();
    EXPECT_LT((rc.u.middleRows(last, cs.N) - u_star).norm(), kSteadyStateTol * scale)
        << "causal, q = " << cs.q;
    EXPECT_LT((rb.u.middleRows(last, cs.N) - u_star).norm(), kSteadyStateTol * scale)
        << "batch, q = " << cs.q;
    EXPECT_LT((rc.u.middleRows(last, cs.N) - rb.u.middleRows(last, cs.N)).norm(),
              kSteadyStateTol * scale)
        << "q = " << cs.q;
  }
}

TEST(AdjointRc, Proposition1HoldsJustBelowTheSufficientBound) {
  std::mt19937_64 rng(107);
  const FirModel fir = AdjointRandomFir(4, 12, 1e-3, rng);
  const int grid = 257;
  const Proposition1Check unit = CheckProposition1(fir, 1.0, grid);
  // sup_w sigma_max(G)^2 on the same grid, from FirFrequencyResponse's SVD.
  double sup = 0.0, sup_at = -1.0;
  for (int k = 0; k < grid; ++k) {
    const double f = k * 500.0 / (grid - 1);
    const Eigen::JacobiSVD<Eigen::MatrixXcd> svd(FirFrequencyResponse(fir, f));
    if (svd.singularValues()(0) * svd.singularValues()(0) > sup) {
      sup = svd.singularValues()(0) * svd.singularValues()(0);
      sup_at = f;
    }
  }
  EXPECT_NEAR(unit.sup_gain_squared, sup, kGridTol * sup);
  EXPECT_NEAR(unit.gain_bound, 1.0 / sup, kGridTol / sup);
  const Proposition1Check below = CheckProposition1(fir, 0.99 * unit.gain_bound, grid);
  EXPECT_TRUE(below.satisfied) << below.sup_norm;
  EXPECT_LT(below.sup_norm, 1.0);
  // Above 2 / lambda_max the largest eigenvalue's factor |1 - b lambda_max| exceeds 1, where it
  // is reached.
  const Proposition1Check above = CheckProposition1(fir, 2.5 * unit.gain_bound, grid);
  EXPECT_FALSE(above.satisfied);
  EXPECT_NEAR(above.sup_norm, 1.5, kGridTol);
  EXPECT_DOUBLE_EQ(above.worst_frequency_hz, sup_at);
}

TEST(AdjointRc, Proposition1FailsWhereThePlantIsSingular) {
  // G(z) = A (z^-1 - z^-2): zero at 0 Hz, as for accelerometers. lambda_min(0) = 0 gives norm 1.
  std::mt19937_64 rng(108);
  FirModel fir;
  fir.dt = 1e-3;
  const Eigen::MatrixXd A = RandomNormal(3, 3, rng) + 3.0 * Eigen::MatrixXd::Identity(3, 3);
  fir.taps = {Eigen::MatrixXd::Zero(3, 3), A, -A};
  const Proposition1Check unit = CheckProposition1(fir, 1.0, 101);
  const Proposition1Check check = CheckProposition1(fir, 0.5 * unit.gain_bound, 101);
  EXPECT_FALSE(check.satisfied);
  EXPECT_NEAR(check.sup_norm, 1.0, kGridTol);
  EXPECT_EQ(check.worst_frequency_hz, 0.0);
}

TEST(AdjointRc, GainWellAboveTwoOverLambdaMaxDiverges) {
  std::mt19937_64 rng(109);
  const Case cs = kCases[2];
  const FirModel fir = AdjointRandomFir(cs.q, cs.J, 1e-3, rng);
  const Disturbance d = RandomDisturbance(cs.q, kHarmonics, rng);
  const double lambda_max = CheckProposition1(fir, 1.0).sup_gain_squared;
  AdjointRepetitiveController c(fir, 1000.0,
                                AdjointOptions(cs.N, 4.0 / lambda_max, AdjointForm::kCausal));
  const int periods = 30;
  const Record r = RunPerSample(c, fir, d, periods);
  const double last = PeriodRms(r.y, cs.N, periods - 1);
  EXPECT_TRUE(!c.Healthy(nullptr) || !std::isfinite(last) || last > 1e3 * PeriodRms(r.y, cs.N, 0))
      << "last period RMS " << last << " vs first " << PeriodRms(r.y, cs.N, 0);
}

// The naval mount (plant/naval_mount.h) at its default 2400 Hz, FIR of 1 s from its ZOH model.
struct NavalMountFir {
  FirModel fir;
  StateSpace discrete;
};
const NavalMountFir& NavalMount() {
  static const NavalMountFir nm = [] {
    const PlantModel model = MakeBuiltinPlant("naval-mount");
    NavalMountFir r;
    r.discrete = DiscretizeZoh(model.plant, 1.0 / model.default_fs);
    r.fir = FirFromStateSpace(r.discrete, static_cast<int>(model.default_fs));
    return r;
  }();
  return nm;
}

TEST(AdjointRcNavalMount, EigenvaluesOfGGStarAt60HzSpreadOverFourDecades) {
  const NavalMountFir& nm = NavalMount();
  const AdjointConvergencePrediction p = PredictAdjointConvergence(nm.fir, 1.0, 60.0);
  Eigen::VectorXd lambda = p.plant_eigenvalues;
  std::sort(lambda.data(), lambda.data() + lambda.size(), std::greater<double>());
  const Eigen::VectorXd exact = GGHEigenvalues(FrequencyResponse(nm.discrete, 60.0));
  EXPECT_TRUE(testing::MatrixNear(lambda, exact, kFirVsStateSpaceTol * exact(0)));
  std::printf("naval mount, G G^H at 60 Hz (Table 1 style):");
  for (int i = 0; i < lambda.size(); ++i) std::printf(" %.4g", lambda(i));
  std::printf("  (%.2f decades)\n", std::log10(lambda(0) / lambda(5)));
  EXPECT_GE(std::log10(lambda(0) / lambda(lambda.size() - 1)), 4.0);
}

TEST(AdjointRcNavalMount, PapersGainLearnsTheFastDirectionInTensAndTheSlowestBeyond1e5) {
  const NavalMountFir& nm = NavalMount();
  const double lambda_max =
      PredictAdjointConvergence(nm.fir, 1.0, 60.0).plant_eigenvalues.maxCoeff();
  // The paper's b = 8e-5 on its plant (lambda_max 607.455), scaled so b lambda_max is the same.
  const double b = 8e-5 * 607.455 / lambda_max;
  const AdjointConvergencePrediction p = PredictAdjointConvergence(nm.fir, b, 60.0);
  const IterationAnalysis& a = p.iteration;
  // Directions are ordered slowest first.
  const Eigen::Index fast = a.contraction.size() - 1;
  std::printf("naval mount, b = %.4g: -20 dB in %.0f repetitions (fastest) .. %.3g (slowest)\n", b,
              a.repetitions_to_20db(fast), a.repetitions_to_20db(0));
  EXPECT_NEAR(p.plant_eigenvalues(fast), lambda_max, 1e-9 * lambda_max);
  EXPECT_GE(a.repetitions_to_20db(fast), 10.0);
  EXPECT_LT(a.repetitions_to_20db(fast), 100.0);
  EXPECT_GT(a.repetitions_to_20db(0), 1e5);
  EXPECT_TRUE(a.converges());
}

TEST(AdjointRcNavalMount, GainOneOverLambdaMaxCancelsTheFastestDirectionInOnePeriodOnly) {
  // vibiso's per-period reading of eq. (9): b = 1 / lambda_max makes the fastest direction's
  // contraction |1 - b lambda_max| zero (its error cancelled in one period), and the slowest
  // direction still keeps more than 99.9 % of its error per period. This is not the paper's
  // "z_1 = 0" of section 4, which is a statement about eq. (20)'s per-sample poles and needs
  // b = N / lambda_1 (see PapersSection4PolesFollowFromEq20WithN180AtFs400).
  const NavalMountFir& nm = NavalMount();
  const double lambda_max =
      PredictAdjointConvergence(nm.fir, 1.0, 60.0).plant_eigenvalues.maxCoeff();
  const IterationAnalysis a = PredictAdjointConvergence(nm.fir, 1.0 / lambda_max, 60.0).iteration;
  EXPECT_NEAR(a.contraction(a.contraction.size() - 1), 0.0, 1e-9);
  EXPECT_GT(a.contraction(0), 0.999);
}

// Hatonen et al. 2007, section 4: "if the first pole was located at the origin, z_1 = 0, then b
// would be required to be b = 0.2963 ... the fifth pole will be z_5 = 0.5878 + 0.8090i, |z_5| = 1",
// with Table 1 in the paper's order (l_5 = 0.004, l_6 = 0.098). Derivation from eq. (20),
// z_i = e^{j theta} (1 + b g_n lambda_i) with g_n = -1/N (the residue of 1 / (q^N - 1)):
// - z_1 = 0 needs 1 - b lambda_1 / N = 0, so N = b lambda_1 = 0.2963 x 607.455 = 179.99: N = 180
//   (and b = 180 / 607.455 = 0.29632, printed rounded to 0.2963).
// - z_5 = e^{j theta} (1 - 0.2963 x 0.004 / 180) = 0.9999934 e^{j theta}, so arg z_5 = theta =
//   atan2(0.8090, 0.5878) = 54.0 deg = 0.3 pi = 2 pi f / fs: f / fs = 0.15, fs = 60 / 0.15 =
//   400 Hz (the alias 0.85 would put 60 Hz above fs / 2). N = 180 samples at 400 Hz is 0.45 s, 27
//   periods of 60 Hz, whose 27th harmonic is theta.
// None of N = 180, fs = 400 Hz is printed in the paper; they are the only values that give its
// numbers. Table 1's z_6 (0.098) would give 0.5877 + 0.8089i, also |z| = 1 to 1e-3.
constexpr double kPaperPoleTol = 1e-3;  // the paper prints 4 decimals; the issue asks 1e-3
constexpr double kTable1PaperOrder[] = {607.455, 56.669, 3.351, 0.600, 0.004, 0.098};

Eigen::VectorXd Table1InPaperOrder() {
  Eigen::VectorXd l(6);
  for (int i = 0; i < 6; ++i) l(i) = kTable1PaperOrder[i];
  return l;
}

TEST(AdjointRcPaper, PapersSection4PolesFollowFromEq20WithN180AtFs400) {
  const int n_implied = static_cast<int>(std::lround(0.2963 * kTable1PaperOrder[0]));
  EXPECT_EQ(n_implied, 180);
  const double theta = 2 * M_PI * 60.0 / 400.0;
  const AdjointEq20Poles p = AdjointClosedLoopPolesEq20(Table1InPaperOrder(), 0.2963, 180, theta);
  EXPECT_NEAR(p.first_order(0).real(), 0.0, kPaperPoleTol);
  EXPECT_NEAR(p.first_order(0).imag(), 0.0, kPaperPoleTol);
  EXPECT_NEAR(p.first_order(4).real(), 0.5878, kPaperPoleTol);
  EXPECT_NEAR(p.first_order(4).imag(), 0.8090, kPaperPoleTol);
  EXPECT_NEAR(std::abs(p.first_order(4)), 1.0, kPaperPoleTol);
  std::printf("eq. 20, b = 0.2963, N = 180, fs = 400 Hz: z_1 = %.4f%+.4fi, z_5 = %.4f%+.4fi\n",
              p.first_order(0).real(), p.first_order(0).imag(), p.first_order(4).real(),
              p.first_order(4).imag());
}

TEST(AdjointRcPaper, PapersGainAtZ1ZeroViolatesProposition1) {
  // Eq. (8) at 60 Hz alone needs |1 - b lambda_i| < 1, i.e. b lambda_1 < 2; the sufficient bound
  // b < 1 / sup sigma_max(G)^2 is at most 1 / lambda_1 = 1.646e-3. The paper's b = 0.2963 gives
  // b lambda_1 = 180: 90 times the limit of eq. (8), 180 times the sufficient bound. For a static
  // plant the exact pole is then at |z_1| = 179^{1/180} = 1.029 (unstable), not 0: eq. (20) is a
  // first-order expansion in b lambda that does not hold there.
  const double b_lambda1 = 0.2963 * kTable1PaperOrder[0];
  EXPECT_NEAR(b_lambda1, 180.0, 0.1);
  EXPECT_GT(b_lambda1, 2.0 * 50);
  const AdjointEq20Poles p =
      AdjointClosedLoopPolesEq20(Table1InPaperOrder(), 0.2963, 180, 2 * M_PI * 60.0 / 400.0);
  EXPECT_NEAR(p.exact_static_modulus(0), std::pow(b_lambda1 - 1, 1.0 / 180), 1e-12);
  EXPECT_GT(p.exact_static_modulus(0), 1.02);
  // The paper's simulation gain b = 8e-5 is inside: b lambda_1 = 0.0486.
  EXPECT_LT(8e-5 * kTable1PaperOrder[0], 2.0);
}

TEST(AdjointRcPaper, Eq20MatchesTheStaticPlantsExactPoleToFirstOrder) {
  // Small b lambda: |z| = |1 - b lambda|^{1/N} = 1 - b lambda / N + O((b lambda)^2 / N).
  Eigen::VectorXd l(3);
  l << 1.0, 10.0, 100.0;
  const int n = 40;
  const AdjointEq20Poles p = AdjointClosedLoopPolesEq20(l, 1e-4, n, 0.5);
  for (int i = 0; i < 3; ++i) {
    const double bl = 1e-4 * l(i);
    EXPECT_NEAR(std::abs(p.first_order(i)), p.exact_static_modulus(i), bl * bl / n) << i;
    EXPECT_NEAR(std::arg(p.first_order(i)), 0.5, 1e-15) << i;
  }
}

TEST(AdjointRcPaper, Eq20RejectsBadArgumentsNamingThem) {
  Eigen::VectorXd l(2);
  l << 1.0, -1.0;
  testing::ExpectErrorNaming([&] { AdjointClosedLoopPolesEq20(l.head(1), 0.0, 10, 0.1); },
                             ErrorKind::kUsage, "gain");
  testing::ExpectErrorNaming([&] { AdjointClosedLoopPolesEq20(l.head(1), 1.0, 0, 0.1); },
                             ErrorKind::kUsage, "period");
  testing::ExpectErrorNaming([&] { AdjointClosedLoopPolesEq20(l, 1.0, 10, 0.1); },
                             ErrorKind::kUsage, "eigenvalue 2");
}

TEST(AdjointRc, TapsDefaultToTheModelOrThePeriodWhicheverIsShorter) {
  std::mt19937_64 rng(110);
  const FirModel fir = AdjointRandomFir(2, 12, 1e-3, rng);
  EXPECT_EQ(AdjointRepetitiveController(fir, 1000.0, AdjointOptions(20, 0.1, AdjointForm::kCausal))
                .taps(),
            12);
  EXPECT_EQ(
      AdjointRepetitiveController(fir, 1000.0, AdjointOptions(8, 0.1, AdjointForm::kCausal)).taps(),
      8);
  AdjointRcOptions o = AdjointOptions(20, 0.1, AdjointForm::kBatch);
  o.taps = 5;
  EXPECT_EQ(AdjointRepetitiveController(fir, 1000.0, o).taps(), 5);
}

TEST(AdjointRc, ReportsItsInterface) {
  std::mt19937_64 rng(111);
  FirModel fir = AdjointRandomFir(3, 6, 1e-3, rng);
  fir.taps[1].conservativeResize(3, 2);  // 3 sensors, 2 actuators
  for (auto& g : fir.taps) g.conservativeResize(3, 2);
  AdjointRepetitiveController c(fir, 1000.0, AdjointOptions(10, 0.1, AdjointForm::kCausal));
  EXPECT_EQ(c.method(), "adjoint");
  EXPECT_EQ(c.sensors(), 3);
  EXPECT_EQ(c.actuators(), 2);
  EXPECT_EQ(c.references(), 0);
  EXPECT_EQ(c.RepetitionSamples(), 10);
  EXPECT_EQ(c.period(), 10);
  EXPECT_EQ(c.CoefficientCount(), 2);
  EXPECT_EQ(c.TrackedNames(), std::vector<std::string>{"repetition"});
  const std::string text = c.Describe();
  EXPECT_NE(text.find("Proposition 1"), std::string::npos) << text;
  EXPECT_NE(text.find("36 multiply-adds per sample"), std::string::npos) << text;  // J m q
}

TEST(AdjointRc, CoefficientsAreTheCommandRmsPerActuatorAndTrackedCountsPeriods) {
  std::mt19937_64 rng(112);
  const int q = 2, N = 8;
  const FirModel fir = AdjointRandomFir(q, 4, 1e-3, rng);
  for (AdjointForm form : {AdjointForm::kCausal, AdjointForm::kBatch}) {
    AdjointRepetitiveController c(fir, 1000.0, AdjointOptions(N, 0.1, form));
    const Eigen::MatrixXd y = RandomNormal(3 * N, q, rng);
    Eigen::MatrixXd u(3 * N, q);
    Eigen::VectorXd x(0), ut(q);
    for (int t = 0; t < 3 * N; ++t) {
      c.Command(x, ut);
      u.row(t) = ut.transpose();
      c.Observe(y.row(t).transpose(), ut);
    }
    Eigen::VectorXd coefficients(q), tracked(1);
    c.Coefficients(coefficients);
    c.Tracked(tracked);
    EXPECT_EQ(tracked(0), 3.0);
    // Causal: the last N commands; batch: the next period's command (the buffer after update).
    Eigen::VectorXd expected(q);
    if (form == AdjointForm::kCausal) {
      expected = (u.bottomRows(N).colwise().squaredNorm() / N).cwiseSqrt().transpose();
    } else {
      Eigen::MatrixXd next(N, q);
      for (int t = 0; t < N; ++t) {
        c.Command(x, ut);
        next.row(t) = ut.transpose();
        c.Observe(Eigen::VectorXd::Zero(q), ut);
      }
      expected = (next.colwise().squaredNorm() / N).cwiseSqrt().transpose();
    }
    EXPECT_TRUE(testing::MatrixNear(coefficients, expected, kBatchExactTol)) << ToString(form);
  }
}

TEST(AdjointRc, FrozenControllerRepeatsTheAppliedPeriod) {
  std::mt19937_64 rng(113);
  const int q = 2, N = 6;
  const FirModel fir = AdjointRandomFir(q, 4, 1e-3, rng);
  for (AdjointForm form : {AdjointForm::kCausal, AdjointForm::kBatch}) {
    AdjointRepetitiveController c(fir, 1000.0, AdjointOptions(N, 0.2, form));
    Eigen::VectorXd x(0), u(q);
    for (int t = 0; t < 2 * N; ++t) {
      c.Command(x, u);
      c.Observe(RandomNormal(q, 1, rng).col(0), u);
    }
    c.Freeze(true);
    // The memory is the command as applied: apply half of it for one period.
    Eigen::MatrixXd applied(N, q);
    for (int t = 0; t < N; ++t) {
      c.Command(x, u);
      applied.row(t) = 0.5 * u.transpose();
      c.Observe(RandomNormal(q, 1, rng).col(0), applied.row(t).transpose());
    }
    for (int t = 0; t < N; ++t) {
      c.Command(x, u);
      EXPECT_TRUE(testing::MatrixNear(u, applied.row(t).transpose(), 0.0)) << ToString(form);
      c.Observe(RandomNormal(q, 1, rng).col(0), u);
    }
  }
}

TEST(AdjointRc, NonFiniteSensorMakesItUnhealthy) {
  std::mt19937_64 rng(114);
  const FirModel fir = AdjointRandomFir(2, 4, 1e-3, rng);
  AdjointRepetitiveController c(fir, 1000.0, AdjointOptions(6, 0.1, AdjointForm::kCausal));
  Eigen::VectorXd x(0), u(2), y = Eigen::VectorXd::Zero(2);
  std::string why;
  EXPECT_TRUE(c.Healthy(&why));
  c.Command(x, u);
  y(1) = std::nan("");
  c.Observe(y, u);
  EXPECT_FALSE(c.Healthy(&why));
  EXPECT_NE(why.find("adjoint"), std::string::npos) << why;
  EXPECT_NE(why.find("y"), std::string::npos) << why;
}

TEST(AdjointRc, RejectsBadOptionsNamingThem) {
  std::mt19937_64 rng(115);
  const FirModel fir = AdjointRandomFir(2, 6, 1e-3, rng);
  auto make = [&](AdjointRcOptions o) { AdjointRepetitiveController c(fir, 1000.0, o); };
  AdjointRcOptions o = AdjointOptions(10, 0.1, AdjointForm::kCausal);
  o.period = 1;
  testing::ExpectErrorNaming([&] { make(o); }, ErrorKind::kUsage, "adjoint.period");
  for (double b : {0.0, -1.0, std::nan(""), std::numeric_limits<double>::infinity()}) {
    o = AdjointOptions(10, b, AdjointForm::kCausal);
    testing::ExpectErrorNaming([&] { make(o); }, ErrorKind::kUsage, "adjoint.gain");
  }
  o = AdjointOptions(10, 0.1, AdjointForm::kCausal);
  o.taps = 11;  // J > N
  testing::ExpectErrorNaming([&] { make(o); }, ErrorKind::kUsage, "adjoint.taps");
  o.taps = -1;
  testing::ExpectErrorNaming([&] { make(o); }, ErrorKind::kUsage, "adjoint.taps");
  o.taps = 8;  // more than the model's 6
  testing::ExpectErrorNaming([&] { make(o); }, ErrorKind::kUsage, "adjoint.taps");
  testing::ExpectErrorNaming([] { AdjointFormFromString("fast", "--form"); }, ErrorKind::kUsage,
                             "--form");
  EXPECT_EQ(AdjointFormFromString(ToString(AdjointForm::kBatch), "x"), AdjointForm::kBatch);
  EXPECT_EQ(AdjointFormFromString(ToString(AdjointForm::kCausal), "x"), AdjointForm::kCausal);
}

TEST(AdjointRc, RejectsBadModelsAndCalls) {
  std::mt19937_64 rng(116);
  const FirModel fir = AdjointRandomFir(2, 6, 1e-3, rng);
  const AdjointRcOptions o = AdjointOptions(10, 0.1, AdjointForm::kCausal);
  testing::ExpectErrorNaming([&] { AdjointRepetitiveController c(FirModel{}, 1000.0, o); },
                             ErrorKind::kUsage, "no taps");
  testing::ExpectErrorNaming([&] { AdjointRepetitiveController c(fir, 500.0, o); },
                             ErrorKind::kInput, "500");
  testing::ExpectErrorNaming([&] { AdjointRepetitiveController c(fir, 0.0, o); }, ErrorKind::kUsage,
                             "sample rate");
  FirModel ragged = fir;
  ragged.taps[3] = Eigen::MatrixXd::Zero(2, 3);
  testing::ExpectErrorNaming([&] { AdjointRepetitiveController c(ragged, 1000.0, o); },
                             ErrorKind::kInput, "tap 3");
  FirModel nonfinite = fir;
  nonfinite.taps[2](0, 0) = std::nan("");
  testing::ExpectErrorNaming([&] { AdjointRepetitiveController c(nonfinite, 1000.0, o); },
                             ErrorKind::kInput, "tap 2");
  testing::ExpectErrorNaming([&] { CheckProposition1(fir, 0.0); }, ErrorKind::kUsage,
                             "adjoint.gain");
  testing::ExpectErrorNaming([&] { CheckProposition1(fir, 1.0, 1); }, ErrorKind::kUsage, "grid");
  FirModel no_dt = fir;
  no_dt.dt = 0.0;
  testing::ExpectErrorNaming([&] { CheckProposition1(no_dt, 1.0); }, ErrorKind::kInput, "dt");
  testing::ExpectErrorNaming([&] { PredictAdjointConvergence(fir, 1.0, 600.0); }, ErrorKind::kUsage,
                             "frequency");
  AdjointRepetitiveController causal(fir, 1000.0, o);
  testing::ExpectErrorNaming([&] { causal.UpdateBatch(Eigen::MatrixXd::Zero(10, 2)); },
                             ErrorKind::kUsage, "adjoint.form");
  AdjointRepetitiveController batch(fir, 1000.0, AdjointOptions(10, 0.1, AdjointForm::kBatch));
  testing::ExpectErrorNaming([&] { batch.UpdateBatch(Eigen::MatrixXd::Zero(9, 2)); },
                             ErrorKind::kInput, "10 x 2");
}

}  // namespace
}  // namespace vibiso
