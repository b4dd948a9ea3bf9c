// Google Benchmark: one repetition of the batch methods for a 6 x 6 plant with N = 4096, the
// workload of issue "batch repetitive control": the frequency-domain clear box (five tones on
// DFT bins of the batch) and adjoint repetitive control (causal and batch forms), with the FFT
// share of each stated by timing the FFT part alone.
//
//   BM_FdcbRepetition        N samples of Command + Observe, which ends with the update
//   BM_FdcbUpdate/alloc      the update alone (phasors by FFT, learning, allocation 0 none / 1 qp)
//   BM_FdcbPhasors           its FFT part: TonePhasorEstimator::Estimate over 6 channels
//   BM_AdjointCausal/J       N samples of the causal law with J taps (J m q multiply-adds each)
//   BM_AdjointBatch          N samples of the batch form, including one UpdateBatch
//   BM_AdjointBatchUpdate    UpdateBatch alone
//   BM_RealFft               its FFT part: forward of y and inverse of u, 6 channels each
//
//   build-bench/bench/rc_bench --benchmark_repetitions=3 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <complex>
#include <random>
#include <vector>

#include "bench_util.h"
#include "vibiso/control/batch/adjoint_rc.h"
#include "vibiso/control/batch/frequency_domain_clear_box.h"
#include "vibiso/dsp/real_fft.h"
#include "vibiso/dsp/tone_phasor.h"

namespace {

constexpr int kN = 4096;        // samples per repetition
constexpr int kChannels = 6;    // m = q
constexpr double kFs = 2000.0;  // Hz
// Five tones on bins of the 4096-sample batch (bin k at k fs / N): 60.1 .. 149.9 Hz.
const std::vector<double> kTones = {123 * kFs / kN, 154 * kFs / kN, 195 * kFs / kN, 246 * kFs / kN,
                                    307 * kFs / kN};

using vibiso::bench::Randn;

std::vector<Eigen::MatrixXcd> Responses(unsigned seed) {
  std::vector<Eigen::MatrixXcd> g;
  for (size_t i = 0; i < kTones.size(); ++i) {
    Eigen::MatrixXcd gi = Eigen::MatrixXcd::Identity(kChannels, kChannels);
    gi.real() += 0.3 * Randn(kChannels, kChannels, seed + 2 * i);
    gi.imag() += 0.3 * Randn(kChannels, kChannels, seed + 2 * i + 1);
    g.push_back(gi);
  }
  return g;
}

vibiso::FrequencyDomainClearBoxOptions FdcbOptions(bool qp) {
  vibiso::FrequencyDomainClearBoxOptions o;
  o.frequencies_hz = kTones;
  o.batch = kN;
  o.settle = 0;
  if (qp) {
    o.allocation = vibiso::CancellationAllocationRule::kQp;
    o.u_max = Eigen::VectorXd::Constant(kChannels, 0.5);  // binds: the tones need ~1 each
  }
  return o;
}

// A record of the five tones (unit amplitude at every sensor) plus a little noise.
Eigen::MatrixXd ToneRecord(Eigen::Index rows) {
  Eigen::MatrixXd y = 1e-3 * Randn(rows, kChannels, 7);
  for (Eigen::Index k = 0; k < rows; ++k) {
    for (size_t i = 0; i < kTones.size(); ++i) {
      const double w = 2 * M_PI * kTones[i] / kFs;
      for (Eigen::Index c = 0; c < kChannels; ++c) y(k, c) += std::cos(w * k + 0.3 * c + i);
    }
  }
  return y;
}

// One repetition (kN samples of Command + Observe on the record y) per benchmark iteration.
void RunRepetitions(benchmark::State& state, vibiso::FeedforwardController& c,
                    const Eigen::MatrixXd& y) {
  Eigen::VectorXd u(kChannels), x(0);
  for (auto _ : state) {
    for (Eigen::Index k = 0; k < kN; ++k) {
      c.Command(x, u);
      c.Observe(y.row(k).transpose(), u);
    }
    benchmark::DoNotOptimize(u.data());
  }
}

void BM_FdcbRepetition(benchmark::State& state) {
  vibiso::FrequencyDomainClearBox c(Responses(1), kFs, FdcbOptions(false));
  const Eigen::MatrixXd y = ToneRecord(kN);
  RunRepetitions(state, c, y);
}
BENCHMARK(BM_FdcbRepetition)->Unit(benchmark::kMicrosecond);

void BM_FdcbUpdate(benchmark::State& state) {
  vibiso::FrequencyDomainClearBox c(Responses(1), kFs, FdcbOptions(state.range(0) != 0));
  const Eigen::MatrixXd y = ToneRecord(kN);
  long long k0 = 0;
  c.Update(y, k0);  // the first measured repetition: the allocation starts after it
  k0 += kN;
  for (auto _ : state) {
    c.Update(y, k0);
    k0 += kN;
  }
}
BENCHMARK(BM_FdcbUpdate)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

void BM_FdcbPhasors(benchmark::State& state) {
  vibiso::TonePhasorEstimator e(kTones, kFs, kN, kChannels);
  const Eigen::MatrixXd y = ToneRecord(kN);
  Eigen::MatrixXcd out(static_cast<Eigen::Index>(kTones.size()), kChannels);
  for (auto _ : state) {
    e.Estimate(y, 0, out);
    benchmark::DoNotOptimize(out.data());
  }
  state.SetLabel(e.synchronous() ? "fft" : "least-squares");
}
BENCHMARK(BM_FdcbPhasors)->Unit(benchmark::kMicrosecond);

vibiso::FirModel Fir(int taps) {
  vibiso::FirModel g;
  g.dt = 1.0 / kFs;
  for (int j = 0; j < taps; ++j) {
    g.taps.push_back(std::exp(-j / 64.0) * 0.1 * Randn(kChannels, kChannels, 100 + j));
  }
  return g;
}

void RunAdjoint(benchmark::State& state, vibiso::AdjointForm form, int taps) {
  vibiso::AdjointRcOptions o;
  o.period = kN;
  o.taps = taps;
  o.gain = 1e-4;
  o.form = form;
  vibiso::AdjointRepetitiveController c(Fir(taps), kFs, o);
  const Eigen::MatrixXd y = 1e-3 * Randn(kN, kChannels, 5);
  RunRepetitions(state, c, y);
  if (form == vibiso::AdjointForm::kCausal) {
    state.counters["MMAC_per_s"] = benchmark::Counter(
        1e-6 * kN * taps * kChannels * kChannels, benchmark::Counter::kIsIterationInvariantRate);
  }
}

void BM_AdjointCausal(benchmark::State& state) {
  RunAdjoint(state, vibiso::AdjointForm::kCausal, static_cast<int>(state.range(0)));
}
BENCHMARK(BM_AdjointCausal)->Arg(64)->Arg(256)->Arg(1024)->Arg(4096)->Unit(benchmark::kMicrosecond);

void BM_AdjointBatch(benchmark::State& state) {
  RunAdjoint(state, vibiso::AdjointForm::kBatch, kN);
}
BENCHMARK(BM_AdjointBatch)->Unit(benchmark::kMicrosecond);

void BM_AdjointBatchUpdate(benchmark::State& state) {
  vibiso::AdjointRcOptions o;
  o.period = kN;
  o.taps = kN;
  o.gain = 1e-4;
  o.form = vibiso::AdjointForm::kBatch;
  vibiso::AdjointRepetitiveController c(Fir(kN), kFs, o);
  const Eigen::MatrixXd y = 1e-3 * Randn(kN, kChannels, 5);
  for (auto _ : state) c.UpdateBatch(y);
}
BENCHMARK(BM_AdjointBatchUpdate)->Unit(benchmark::kMicrosecond);

void BM_RealFft(benchmark::State& state) {
  vibiso::RealFft fft(kN, kChannels);
  const Eigen::MatrixXd y = Randn(kN, kChannels, 5);
  Eigen::MatrixXcd Y(fft.bins(), kChannels);
  Eigen::MatrixXd u(kN, kChannels);
  for (auto _ : state) {
    fft.Forward(y, Y);
    fft.Inverse(Y, u);
    benchmark::DoNotOptimize(u.data());
  }
}
BENCHMARK(BM_RealFft)->Unit(benchmark::kMicrosecond);

}  // namespace
BENCHMARK_MAIN();
