// Google Benchmark: the ARX fit against the machine's own matrix-multiply rate.
//
// BM_FitArx: FitArx of order p on a 6 x 6 log of N standard-normal samples (the peer workload).
// BM_GramSyrk: the Gram matrix Phi^T Phi of the same (N - p) x r regressor, r = 12 p, formed
// whole and multiplied by Eigen's symmetric rank-k update (the best this machine's BLAS-like
// kernel does for this product); BM_Gemm1000: a square 1000 x 1000 product for reference.
// Counters: GFLOP/s of the Gram product, counting (N - p) r^2 flops (multiply + add of the
// lower triangle), and samples/s.
//
//   build-bench/bench/arx_bench --benchmark_repetitions=3
#include <benchmark/benchmark.h>

#include <random>

#include "bench_util.h"
#include "gbench_main.h"
#include "vibiso/ident/arx.h"

namespace {

using vibiso::bench::Randn;

double GramFlops(Eigen::Index n, int p) {
  const double r = 12.0 * p;
  return static_cast<double>(n - p) * r * r;
}

void BM_FitArx(benchmark::State& state) {
  const Eigen::Index n = state.range(0);
  const int p = static_cast<int>(state.range(1));
  const Eigen::MatrixXd u = Randn(n, 6, 1), y = Randn(n, 6, 2);
  vibiso::ArxOptions o;
  o.order = p;
  o.solver = vibiso::ArxSolver::kCholesky;
  for (auto _ : state) {
    vibiso::ArxFit fit = vibiso::FitArx(y, u, 1e-3, o);
    benchmark::DoNotOptimize(fit.model.alpha[0].data());
  }
  state.counters["gram_GFLOP/s"] =
      benchmark::Counter(GramFlops(n, p) * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["samples/s"] =
      benchmark::Counter(static_cast<double>(n), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_FitArx)->Args({100000, 20})->Args({100000, 10})->Unit(benchmark::kMillisecond);

void BM_GramSyrk(benchmark::State& state) {
  const Eigen::Index n = state.range(0);
  const int p = static_cast<int>(state.range(1));
  const Eigen::MatrixXd phi = Randn(n - p, 12 * p, 3);
  Eigen::MatrixXd gram(12 * p, 12 * p);
  for (auto _ : state) {
    gram.setZero();
    gram.selfadjointView<Eigen::Lower>().rankUpdate(phi.transpose());
    benchmark::DoNotOptimize(gram.data());
  }
  state.counters["gram_GFLOP/s"] =
      benchmark::Counter(GramFlops(n, p) * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_GramSyrk)->Args({100000, 20})->Unit(benchmark::kMillisecond);

void BM_Gemm1000(benchmark::State& state) {
  const Eigen::MatrixXd a = Randn(1000, 1000, 4), b = Randn(1000, 1000, 5);
  Eigen::MatrixXd c(1000, 1000);
  for (auto _ : state) {
    c.noalias() = a * b;
    benchmark::DoNotOptimize(c.data());
  }
  state.counters["GFLOP/s"] =
      benchmark::Counter(2e9 * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_Gemm1000)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) { return vibiso::bench::RunBenchmarks(argc, argv); }
