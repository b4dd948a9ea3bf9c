// Google Benchmark: the multiple-error LMS controller per sample, and the whole replay loop.
//
// BM_MeLmsStep/M/L/I/J/r: Command + Observe of MultipleErrorLms (M actuators, L sensors, I
// controller taps, J model taps, r references) on a white reference and white errors, 2^16
// samples per iteration. Counters: samples/s, rt_2kHz (real-time factor at fs = 2 kHz) and
// GFLOP/s counting 2 (L M J r + M r I + L M r I) flops per sample (the three matrix-vector
// products; the normalized variant adds the regressor norm, L M r I more).
//
// BM_ReplayUqp120: RunClosedLoop with the UQP's true discrete plant (38 states, 6 x 6) from the
// built-in scenario "uqp-120hz" (simulated once, in-process), y0 = disturbance + sensor noise,
// the shaker drive as reference, and MultipleErrorLms 6 x 6, I = J = 64, plant FIR from the true
// plant (J taps), mu a fraction of the eigenvalue bound. Prints once per argument set the model's
// 120 Hz error, the bound, and the attenuation over the last quarter of the record (120 Hz
// amplitude and RMS, summed over sensors and per sensor); counters atten_120Hz_dB, atten_rms_dB.
// The controller is rebuilt in each iteration (cheap); the bound is estimated outside the loop.
//
//   build-lms/bench/me_lms_bench --benchmark_repetitions=3
#include <benchmark/benchmark.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstdio>
#include <random>
#include <set>
#include <string>

#include "bench_util.h"
#include "vibiso/control/adaptive/me_lms.h"
#include "vibiso/control/plant_fir.h"
#include "vibiso/files/scenario_file.h"
#include "vibiso/plant/frequency_response.h"
#include "vibiso/replay/closed_loop.h"
#include "vibiso/scenario/simulate_scenario.h"

namespace {

constexpr double kFs = 2000.0;  // Hz, the UQP rate

using vibiso::bench::Randn;

void MeLmsStep(benchmark::State& state, bool normalized) {
  const Eigen::Index m = state.range(0), l = state.range(1);
  const int taps = static_cast<int>(state.range(2)), j_taps = static_cast<int>(state.range(3));
  const Eigen::Index r = state.range(4);
  constexpr Eigen::Index kSamples = 1 << 16;
  vibiso::FirModel plant;
  plant.dt = 1.0 / kFs;
  for (int j = 0; j < j_taps; ++j) plant.taps.push_back(0.05 * Randn(l, m, 10 + j));
  vibiso::MeLmsOptions o;
  o.taps = taps;
  o.normalized = normalized;
  // Small step: the errors here are not produced by the controller, so keep w bounded.
  vibiso::MultipleErrorLms lms(plant, r, o, normalized ? 1e-3 : 1e-9);
  const Eigen::MatrixXd x = Randn(r, kSamples, 1), e = Randn(l, kSamples, 2);
  Eigen::VectorXd u(m);
  for (auto _ : state) {
    for (Eigen::Index k = 0; k < kSamples; ++k) {
      lms.Command(x.col(k), u);
      lms.Observe(e.col(k), u);
    }
    benchmark::DoNotOptimize(u.data());
  }
  const double macs = static_cast<double>(l * m * j_taps * r + m * r * taps + l * m * r * taps) +
                      (normalized ? static_cast<double>(l * m * r * taps) : 0.0);
  state.counters["samples/s"] = benchmark::Counter(static_cast<double>(kSamples),
                                                   benchmark::Counter::kIsIterationInvariantRate);
  state.counters["rt_2kHz"] = benchmark::Counter(static_cast<double>(kSamples) / kFs,
                                                 benchmark::Counter::kIsIterationInvariantRate);
  state.counters["GFLOP/s"] = benchmark::Counter(2.0 * macs * kSamples * 1e-9,
                                                 benchmark::Counter::kIsIterationInvariantRate);
}

void BM_MeLmsStep(benchmark::State& state) { MeLmsStep(state, false); }
void BM_MeLmsStepNormalized(benchmark::State& state) { MeLmsStep(state, true); }

BENCHMARK(BM_MeLmsStep)
    ->ArgNames({"M", "L", "I", "J", "r"})
    ->Args({6, 6, 64, 64, 1})
    ->Args({6, 6, 128, 128, 1})
    ->Args({6, 6, 64, 64, 2})
    ->Args({2, 3, 32, 16, 1})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_MeLmsStepNormalized)
    ->ArgNames({"M", "L", "I", "J", "r"})
    ->Args({6, 6, 64, 64, 1})
    ->Unit(benchmark::kMillisecond);

// The uqp-120hz log, simulated once.
const vibiso::Log& Uqp120() {
  static const vibiso::Log log =
      vibiso::SimulateScenario(vibiso::ResolveBuiltinScenario("uqp-120hz"));
  return log;
}

// Amplitude of the f Hz component of each column over whole periods at the end of y.
Eigen::VectorXd ToneAmplitude(const Eigen::MatrixXd& y, double f, double fs, Eigen::Index rows) {
  Eigen::VectorXd a(y.cols());
  const Eigen::Index first = y.rows() - rows;
  for (Eigen::Index c = 0; c < y.cols(); ++c) {
    double re = 0, im = 0;
    for (Eigen::Index k = first; k < y.rows(); ++k) {
      const double ph = 2 * M_PI * f * static_cast<double>(k) / fs;
      re += y(k, c) * std::cos(ph);
      im += y(k, c) * std::sin(ph);
    }
    a(c) = 2 * std::hypot(re, im) / static_cast<double>(rows);
  }
  return a;
}

void BM_ReplayUqp120(benchmark::State& state) {
  const vibiso::Log& log = Uqp120();
  const double fs = log.fs();
  const int taps = static_cast<int>(state.range(0));
  const int model_taps = static_cast<int>(state.range(1));
  const double fraction = static_cast<double>(state.range(2)) * 1e-6;
  vibiso::ReplayPlant plant;
  plant.model = *log.truth->plant;
  plant.source = "true plant (log truth)";
  Eigen::MatrixXd y0 = log.truth->disturbance.data;
  if (!log.truth->sensor_noise.empty()) y0 += log.truth->sensor_noise.data;
  const Eigen::MatrixXd& x = log.x->data;
  const vibiso::FirModel fir = vibiso::FirFromStateSpace(*log.truth->plant, model_taps);
  vibiso::MeLmsOptions o;
  o.taps = taps;
  o.mu_fraction = fraction;
  const vibiso::LmsStepBound bound = vibiso::EstimateLmsStepBound(fir, x, taps, o.bound_samples);
  const double mu = vibiso::ResolveLmsStepSize(o, bound);
  vibiso::ClosedLoopResult result;
  for (auto _ : state) {
    vibiso::MultipleErrorLms lms(fir, x.cols(), o, mu);
    result = vibiso::RunClosedLoop(plant, y0, x, fs, lms);
    benchmark::DoNotOptimize(result.y.data());
  }
  const Eigen::Index n = y0.rows();
  const Eigen::Index tail = n / 4;
  const Eigen::VectorXd before = ToneAmplitude(y0, 120.0, fs, tail);
  const Eigen::VectorXd after = ToneAmplitude(result.y, 120.0, fs, tail);
  const double rms_before = std::sqrt(y0.bottomRows(tail).squaredNorm() / tail);
  const double rms_after = std::sqrt(result.y.bottomRows(tail).squaredNorm() / tail);
  state.counters["samples/s"] =
      benchmark::Counter(static_cast<double>(n), benchmark::Counter::kIsIterationInvariantRate);
  state.counters["rt_2kHz"] = benchmark::Counter(static_cast<double>(n) / fs,
                                                 benchmark::Counter::kIsIterationInvariantRate);
  state.counters["atten_120Hz_dB"] = 20 * std::log10(after.norm() / before.norm());
  state.counters["atten_rms_dB"] = 20 * std::log10(rms_after / rms_before);
  state.counters["mu_over_bound"] = mu * bound.lambda_max;
  static std::set<std::string> printed;  // once per argument set
  if (printed
          .insert(std::to_string(taps) + "/" + std::to_string(model_taps) + "/" +
                  std::to_string(state.range(2)))
          .second) {
    // Filtered-x tonal stability needs Re eig(G_model^H G_true) > 0 at the tone.
    const Eigen::MatrixXcd g_true = vibiso::FrequencyResponse(*log.truth->plant, 120.0);
    const Eigen::MatrixXcd g_fir = vibiso::FirFrequencyResponse(fir, 120.0);
    const Eigen::VectorXcd ev = (g_fir.adjoint() * g_true).eigenvalues();
    double min_re = ev.real().minCoeff() / ev.cwiseAbs().maxCoeff();
    std::fprintf(stderr,
                 "I = %d, J = %d: |G_fir - G|/|G| at 120 Hz = %.3g, min Re eig(G_fir^H G) / max "
                 "|eig| = %.3g\n",
                 taps, model_taps, (g_fir - g_true).norm() / g_true.norm(), min_re);
    std::fprintf(
        stderr,
        "  uqp-120hz, %ld samples at %g Hz, plant %ld states; FIR J = %d, truncation error "
        "max %.3g; bound 1/lambda_max = %.4g, 1/trace = %.4g; mu = %.4g (%.3g of bound)%s\n",
        static_cast<long>(n), fs, static_cast<long>(log.truth->plant->states()), model_taps,
        fir.truncation_error.maxCoeff(), bound.mu_max_eigen, bound.mu_max_trace, mu,
        mu * bound.lambda_max, result.diverged ? (", DIVERGED: " + result.divergence).c_str() : "");
    std::fprintf(
        stderr,
        "  last %ld samples, sum over sensors: RMS %.4g -> %.4g, 120 Hz amplitude %.4g -> %.4g\n",
        static_cast<long>(tail), rms_before, rms_after, before.norm(), after.norm());
    for (Eigen::Index c = 0; c < before.size(); ++c) {
      std::fprintf(stderr, "  %s: 120 Hz %.4g -> %.4g %s (%.1f dB)\n",
                   log.y.names[static_cast<size_t>(c)].c_str(), before(c), after(c),
                   log.y.units[static_cast<size_t>(c)].c_str(),
                   20 * std::log10(after(c) / before(c)));
    }
  }
}
// Args: I, J taps, mu in millionths of the bound 1 / lambda_max.
BENCHMARK(BM_ReplayUqp120)
    ->ArgNames({"I", "J", "mu_ppm"})
    ->Args({64, 64, 1000})
    ->Args({64, 64, 3000})
    ->Args({64, 1024, 1000})
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
