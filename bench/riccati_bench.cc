// Google Benchmark: SolveCare (ordered real Schur of the Hamiltonian + Newton refinement) on the
// random system of the peer scripts (../shared/peers/care_scipy.py): A = randn(n, n) / sqrt(n),
// B = randn(n, 6), Q = I, R = I, for n = 50 and 200.
//
// The matrices are read from $VIBISO_CARE_CASE_DIR/care_<n>_<m>.txt (written by
// bench/peers/make_care_case.py: numpy's own generator, so exactly scipy's system) when that file
// exists, else drawn here from std::mt19937_64 with the same distribution; the benchmark label
// says which. Counters: relative_residual (after refinement), schur_relative_residual (before),
// newton_steps.
//
//   build-bench/bench/riccati_bench
//   build-bench/bench/riccati_bench --solve 200 6   # one line for bench/care_peers.sh:
//   "vibiso care n=200 m=6: 123.45 ms, relative residual 1.23e-14" (mean of 5 solves after one
//   warm-up, like the peers)
#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>

#include "bench_util.h"
#include "vibiso/control/lq/riccati.h"
#include "vibiso/core/error.h"

namespace {

struct CareCase {
  Eigen::MatrixXd A, B;
  std::string origin;
};

// The case file of make_care_case.py if $VIBISO_CARE_CASE_DIR holds one, else our own draw.
CareCase LoadOrMake(int n, int m) {
  CareCase c;
  if (const char* dir = std::getenv("VIBISO_CARE_CASE_DIR")) {
    const std::string path =
        std::string(dir) + "/care_" + std::to_string(n) + "_" + std::to_string(m) + ".txt";
    std::ifstream in(path);
    int fn = 0, fm = 0;
    if (in && (in >> fn >> fm) && fn == n && fm == m) {
      c.A.resize(n, n);
      c.B.resize(n, m);
      for (int i = 0; i < n; ++i) {
        for (int j = 0; j < n; ++j) in >> c.A(i, j);
      }
      for (int i = 0; i < n; ++i) {
        for (int j = 0; j < m; ++j) in >> c.B(i, j);
      }
      if (in) {
        c.origin = "numpy default_rng(1) system from " + path;
        return c;
      }
      std::fprintf(stderr, "riccati_bench: %s is truncated; using own random system\n",
                   path.c_str());
    }
  }
  c.A = vibiso::bench::Randn(n, n, 1) / std::sqrt(static_cast<double>(n));
  c.B = vibiso::bench::Randn(n, m, 2);
  c.origin = "own mt19937_64 system, same distribution";
  return c;
}

void BM_SolveCare(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const int m = static_cast<int>(state.range(1));
  const CareCase c = LoadOrMake(n, m);
  const Eigen::MatrixXd Q = Eigen::MatrixXd::Identity(n, n), R = Eigen::MatrixXd::Identity(m, m);
  vibiso::RiccatiResult r;
  for (auto _ : state) {
    try {
      r = vibiso::SolveCare(c.A, c.B, Q, R);
    } catch (const vibiso::Error& e) {
      state.SkipWithError(e.what());
      break;
    }
    benchmark::DoNotOptimize(r.X.data());
  }
  state.SetLabel(c.origin);
  state.counters["relative_residual"] = r.relative_residual;
  state.counters["schur_relative_residual"] = r.schur_relative_residual;
  state.counters["newton_steps"] = r.newton_steps;
}
BENCHMARK(BM_SolveCare)->Args({50, 6})->Args({200, 6})->Unit(benchmark::kMillisecond);

// --solve N M: the peers' protocol (one warm-up, then the mean of 5 solves) on one line.
int SolveOnce(int n, int m) {
  const CareCase c = LoadOrMake(n, m);
  const Eigen::MatrixXd Q = Eigen::MatrixXd::Identity(n, n), R = Eigen::MatrixXd::Identity(m, m);
  constexpr int kRepeats = 5;
  vibiso::RiccatiResult r;
  std::string failure;
  auto t0 = std::chrono::steady_clock::now();
  for (int k = 0; k <= kRepeats; ++k) {
    if (k == 1) t0 = std::chrono::steady_clock::now();  // after the warm-up
    try {
      r = vibiso::SolveCare(c.A, c.B, Q, R);
    } catch (const vibiso::Error& e) {
      failure = e.what();
    }
  }
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count() /
      kRepeats;
  if (!failure.empty()) {
    // Still one parsable line: the time to the error, and why.
    std::printf("vibiso care n=%d m=%d: %.2f ms, relative residual nan (no solution: %s; %s)\n", n,
                m, ms, failure.c_str(), c.origin.c_str());
    return 0;
  }
  // The same residual as the peers compute: ||A'X + XA - X B R^-1 B' X + Q||_F / ||X||_F.
  const Eigen::MatrixXd res = vibiso::CareResidual(c.A, c.B, Q, R, Eigen::MatrixXd(), r.X);
  std::printf(
      "vibiso care n=%d m=%d: %.2f ms, relative residual %.2e (Schur %.2e, %d Newton "
      "steps; %s)\n",
      n, m, ms, res.norm() / r.X.norm(), r.schur_relative_residual, r.newton_steps,
      c.origin.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc >= 2 && std::strcmp(argv[1], "--solve") == 0) {
    if (argc != 4) {
      std::fprintf(stderr, "usage: riccati_bench --solve N M\n");
      return 2;
    }
    const int n = std::atoi(argv[2]), m = std::atoi(argv[3]);
    if (n < 1 || m < 1) {
      std::fprintf(stderr, "riccati_bench: --solve: expected positive N and M\n");
      return 2;
    }
    return SolveOnce(n, m);
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
