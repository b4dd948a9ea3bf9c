// The ARX peer workload as a whole command, for side-by-side timing with
// ../shared/peers/arx_numpy.py and arx_octave.m (bench/arx_peers.sh runs all three):
//
//   arx_fit N P [random|plant]
//
// random: u, y independent standard normal, 6 x 6 (what arx_numpy.py fits);
// plant:  a 12-state random stable 6 x 6 discrete plant (A = 0.95 Q, Q orthogonal) driven by
//         white u, plus a 120 Hz tone on every output and 1e-3 white noise at fs = 1 kHz (what
//         arx_octave.m fits).
// Prints "vibiso arx N=<N> p=<P> (<data>): <seconds> s (<solver>, cond <c>)" where the seconds
// cover FitArx only (regressor, Gram, factorisation, solve and residual), like the peers'
// timers; the process's wall time (farm-bench, /usr/bin/time) also includes making the data.
#include <Eigen/QR>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>

#include "vibiso/core/allocator.h"
#include "vibiso/ident/arx.h"

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: arx_fit N P [random|plant]\n");
    return 2;
  }
  vibiso::TuneAllocatorForLargeBlocks();  // as the vibiso binary does
  const Eigen::Index n = std::atol(argv[1]);
  const int p = std::atoi(argv[2]);
  const std::string data = argc > 3 ? argv[3] : "random";
  constexpr int kM = 6, kQ = 6;
  std::mt19937_64 rng(1);
  std::normal_distribution<double> normal;
  auto randn = [&](Eigen::Index r, Eigen::Index c) {
    Eigen::MatrixXd m(r, c);
    for (Eigen::Index j = 0; j < c; ++j) {
      for (Eigen::Index i = 0; i < r; ++i) m(i, j) = normal(rng);
    }
    return m;
  };
  Eigen::MatrixXd u = randn(n, kM), y;
  if (data == "random") {
    y = randn(n, kQ);
  } else if (data == "plant") {
    const Eigen::HouseholderQR<Eigen::MatrixXd> qr(randn(12, 12));
    const Eigen::MatrixXd a = 0.95 * Eigen::MatrixXd(qr.householderQ());
    const Eigen::MatrixXd b = randn(12, kM), c = randn(kQ, 12);
    y.resize(n, kQ);
    Eigen::VectorXd x = Eigen::VectorXd::Zero(12);
    for (Eigen::Index k = 0; k < n; ++k) {
      y.row(k) = (c * x).transpose();
      x = a * x + b * u.row(k).transpose();
    }
    for (Eigen::Index k = 0; k < n; ++k) {
      y.row(k).array() += 0.1 * std::sin(2.0 * M_PI * 120.0 * static_cast<double>(k) * 1e-3);
    }
    y += 1e-3 * randn(n, kQ);
  } else {
    std::fprintf(stderr, "arx_fit: data must be random or plant, got '%s'\n", data.c_str());
    return 2;
  }
  vibiso::ArxOptions o;
  o.order = p;
  const auto t0 = std::chrono::steady_clock::now();
  const vibiso::ArxFit fit = vibiso::FitArx(y, u, 1e-3, o);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("vibiso arx N=%ld p=%d (%s): %.3f s (%s, cond %.3g)\n", static_cast<long>(n), p,
              data.c_str(), s, fit.solver_used == vibiso::ArxSolver::kQr ? "qr" : "cholesky",
              fit.condition);
  return 0;
}
