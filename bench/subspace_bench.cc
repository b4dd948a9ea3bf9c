// Google Benchmark: subspace identification (ident/subspace.h) on the workload.
//
// BM_IdentifySubspace: a random stable 6 x 6 plant (plant/random_mimo.h, `states` states, 1 kHz,
// modes 20 .. 250 Hz) driven by N standard-normal samples per input, with 1 % white noise on the
// outputs; s block rows; order given (args: N, s, n). The target is N = 1e5, s = 20 under 2 s on
// one core. Counter: samples/s.
//
//   build/bench/subspace_bench --benchmark_repetitions=3
#include <benchmark/benchmark.h>

#include "bench_util.h"
#include "gbench_main.h"
#include "vibiso/ident/subspace.h"
#include "vibiso/plant/c2d.h"
#include "vibiso/plant/random_mimo.h"
#include "vibiso/plant/simulate.h"

namespace {

using vibiso::bench::Randn;

void BM_IdentifySubspace(benchmark::State& state) {
  const Eigen::Index n_samples = state.range(0);
  vibiso::RandomMimoParams p;
  p.states = static_cast<int>(state.range(2));
  p.inputs = 6;
  p.outputs = 6;
  p.f_min = 20.0;
  p.f_max = 250.0;
  p.zeta_min = 0.05;
  p.zeta_max = 0.3;
  const vibiso::StateSpace plant = vibiso::DiscretizeZoh(vibiso::MakeRandomMimo(p).plant, 1e-3);
  const Eigen::MatrixXd u = Randn(n_samples, 6, 1);
  Eigen::MatrixXd y = vibiso::SimulateDiscrete(plant, u);
  y += 0.01 * std::sqrt(y.squaredNorm() / y.size()) * Randn(n_samples, 6, 2);
  vibiso::SubspaceOptions o;
  o.block_rows = static_cast<int>(state.range(1));
  o.order = p.states;
  for (auto _ : state) {
    vibiso::SubspaceResult r = vibiso::IdentifySubspace(u, y, 1e-3, o);
    benchmark::DoNotOptimize(r.model.A.data());
  }
  state.counters["samples/s"] = benchmark::Counter(static_cast<double>(n_samples),
                                                   benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_IdentifySubspace)
    ->Args({100000, 20, 12})
    ->Args({100000, 20, 24})
    ->Args({10000, 10, 8})
    ->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) { return vibiso::bench::RunBenchmarks(argc, argv); }
