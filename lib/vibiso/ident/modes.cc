#include "vibiso/ident/modes.h"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>

#include "vibiso/core/error.h"
#include "vibiso/core/format.h"

namespace vibiso {
namespace {

// Damping ratios below this are rounding-level (exact tones): floor them for the log-scale rule.
constexpr double kDampingFloor = 1e-12;

}  // namespace

bool IsDisturbanceMode(const Mode& mode, double damping_threshold) {
  return mode.damping_ratio < damping_threshold &&
         std::abs(mode.z) <= 1.0 + kDisturbanceRadiusTolerance;
}

double PlantSpectralRadius(const ModalDecomposition& modes) {
  double radius = 0.0;
  for (const Mode& m : modes.modes) {
    if (!m.disturbance) radius = std::max(radius, std::abs(m.z));
  }
  return radius;
}

Mode ModeFromEigenvalue(std::complex<double> z, double fs) {
  Mode mode;
  mode.z = z;
  if (std::abs(z) == 0.0) {
    mode.frequency_hz = std::numeric_limits<double>::infinity();
    mode.damping_ratio = 1.0;
    return mode;
  }
  // A real negative z from EigenSolver may carry imag = -0.0, which would put arg at -pi; force
  // the principal branch +pi so the pole is reported once, at +Nyquist.
  if (z.imag() == 0.0) z = std::complex<double>(z.real(), 0.0);
  const std::complex<double> s = std::log(z) * fs;
  const double wn = std::abs(s);
  mode.frequency_hz = wn / (2.0 * M_PI);
  mode.damping_ratio = wn > 0.0 ? -s.real() / wn : 0.0;
  return mode;
}

double SuggestDampingThreshold(const std::vector<double>& damping_ratios, double min_gap_decades) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (damping_ratios.size() < 2) return nan;
  std::vector<double> logs;
  logs.reserve(damping_ratios.size());
  for (double d : damping_ratios) logs.push_back(std::log10(std::max(std::abs(d), kDampingFloor)));
  std::sort(logs.begin(), logs.end());
  double best_gap = 0.0, best_mid = nan;
  for (size_t i = 1; i < logs.size(); ++i) {
    const double gap = logs[i] - logs[i - 1];
    if (gap > best_gap) {
      best_gap = gap;
      best_mid = 0.5 * (logs[i] + logs[i - 1]);
    }
  }
  return best_gap >= min_gap_decades ? std::pow(10.0, best_mid) : nan;
}

ModalDecomposition DecomposeModes(const StateSpace& model, const ModesOptions& options) {
  if (!(model.dt > 0.0)) {
    throw UsageError("DecomposeModes: model must be discrete (dt > 0 s), got dt = " +
                     ShortNumber(model.dt));
  }
  if (!(options.damping_threshold > 0.0 && options.damping_threshold <= 1.0)) {
    throw UsageError("damping_threshold must be in (0, 1], got " +
                     ShortNumber(options.damping_threshold));
  }
  if (!(options.min_gap_decades > 0.0)) {
    throw UsageError("min_gap_decades must be > 0, got " + ShortNumber(options.min_gap_decades));
  }
  model.Validate("DecomposeModes: model");
  const double fs = 1.0 / model.dt;
  const Eigen::Index n = model.states();
  ModalDecomposition result;
  if (n == 0) {
    result.threshold_used = options.damping_threshold;
    result.suggested_threshold = std::numeric_limits<double>::quiet_NaN();
    return result;
  }
  // Dense real Schur-based QR iteration: backward stable, O(n^3), fine for n = p q <= a few
  // hundred; eigenvalues of a real matrix come out in exact conjugate pairs.
  Eigen::EigenSolver<Eigen::MatrixXd> es(model.A, /*computeEigenvectors=*/true);
  if (es.info() != Eigen::Success) {
    throw NumericalError("DecomposeModes: eigenvalue iteration did not converge for the " +
                         std::to_string(n) + "-state model");
  }
  const Eigen::VectorXcd lambda = es.eigenvalues();
  const Eigen::MatrixXcd t = es.eigenvectors();
  Eigen::PartialPivLU<Eigen::MatrixXcd> lu(t);
  result.eigenvector_rcond = lu.rcond();
  if (!(result.eigenvector_rcond > 0.0)) {
    throw NumericalError(
        "DecomposeModes: eigenvector matrix T is singular (defective A_p: repeated "
        "poles); modal magnitudes are undefined");
  }
  // T^-1 B; an output-only (AR) model has no input columns, and Eigen's solve of an n x 0
  // right-hand side touches a null pointer, so build the empty Gamma directly.
  const Eigen::MatrixXcd gamma =
      model.B.cols() == 0 ? Eigen::MatrixXcd(n, 0)
                          : Eigen::MatrixXcd(lu.solve(model.B.cast<std::complex<double>>()));
  const Eigen::MatrixXcd omega = model.C.cast<std::complex<double>>() * t;  // C T

  std::vector<Mode> modes(n);
  std::vector<double> damping(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    modes[i] = ModeFromEigenvalue(lambda(i), fs);
    // (A row of the empty Gamma would offset its null data pointer: its norm is 0.)
    const double gamma_norm = gamma.cols() > 0 ? gamma.row(i).norm() : 0.0;
    modes[i].magnitude = omega.col(i).norm() * gamma_norm;
    damping[i] = modes[i].damping_ratio;
  }
  // Conjugate partners: EigenSolver lists them adjacent (positive imaginary part first).
  std::vector<int> partner(n, -1);
  for (Eigen::Index i = 0; i + 1 < n; ++i) {
    if (lambda(i).imag() != 0.0 && partner[i] < 0 && lambda(i + 1) == std::conj(lambda(i))) {
      partner[i] = static_cast<int>(i + 1);
      partner[i + 1] = static_cast<int>(i);
    }
  }
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    if (modes[a].frequency_hz != modes[b].frequency_hz) {
      return modes[a].frequency_hz < modes[b].frequency_hz;
    }
    if (modes[a].damping_ratio != modes[b].damping_ratio) {
      return modes[a].damping_ratio < modes[b].damping_ratio;
    }
    return modes[a].z.imag() > modes[b].z.imag();
  });
  std::vector<int> position(n);
  for (Eigen::Index k = 0; k < n; ++k) position[order[k]] = static_cast<int>(k);

  result.suggested_threshold = SuggestDampingThreshold(damping, options.min_gap_decades);
  result.threshold_used = options.automatic_threshold && std::isfinite(result.suggested_threshold)
                              ? result.suggested_threshold
                              : options.damping_threshold;
  result.modes.reserve(n);
  for (Eigen::Index k = 0; k < n; ++k) {
    Mode mode = modes[order[k]];
    mode.pair = partner[order[k]] >= 0 ? position[partner[order[k]]] : -1;
    mode.disturbance = IsDisturbanceMode(mode, result.threshold_used);
    result.modes.push_back(mode);
  }
  return result;
}

}  // namespace vibiso
