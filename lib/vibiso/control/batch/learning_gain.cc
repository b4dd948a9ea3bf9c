#include "vibiso/control/batch/learning_gain.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cassert>
#include <cmath>
#include <complex>
#include <iterator>
#include <limits>
#include <numeric>
#include <vector>

#include "vibiso/core/checks.h"
#include "vibiso/core/enum_names.h"
#include "vibiso/core/error.h"
#include "vibiso/core/format.h"

namespace vibiso {
namespace {

using cd = std::complex<double>;

// Eigen-law limits (see learning_gain.h): an eigenvalue this small relative to sigma_max(G) is
// zero, and an eigenvector matrix worse conditioned than this is defective.
constexpr double kZeroEigenvalueRel = 1e-12;
constexpr double kDefectiveCondition = 1e12;
// Singular values below this fraction of s_max are treated as zero by the SVD law (their
// direction is not in range(G); normalising it would amplify noise without bound).
constexpr double kZeroSingularRel = 1e-12;
// A Schur form whose strictly upper part is below this fraction of its norm is diagonal: T is
// normal and its Schur vectors are orthonormal eigenvectors (far better conditioned than
// back-substituted ones when eigenvalues cluster, e.g. G L = gamma I).
constexpr double kNormalRel = 1e-10;

void CheckFinite(const Eigen::Ref<const Eigen::MatrixXcd>& m, const std::string& who) {
  if (!m.allFinite()) throw NumericalError(who + " has non-finite entries");
}

Eigen::MatrixXcd PhaseCancellation(const Eigen::Ref<const Eigen::MatrixXcd>& G, double gamma,
                                   double g0) {
  const Eigen::Index q = G.rows();
  if (G.rows() != G.cols()) {
    throw NumericalError(
        "LearningGain: the phase-cancellation law (eqs. 33-34) needs a square G, got " +
        CompactShapeText(G) + " (use --law svd or reginv)");
  }
  const double smax = Eigen::JacobiSVD<Eigen::MatrixXcd>(G).singularValues()(0);
  if (!(smax > 0.0)) throw NumericalError("LearningGain: G is zero (no actuator reaches a sensor)");
  if (q == 1) {
    const cd g = G(0, 0);
    const double a = std::abs(g);
    return Eigen::MatrixXcd::Constant(1, 1, gamma * std::conj(g) / a / std::max(a, g0));
  }
  Eigen::ComplexEigenSolver<Eigen::MatrixXcd> eig(G);
  if (eig.info() != Eigen::Success) {
    throw NumericalError("LearningGain: the eigen decomposition of G did not converge");
  }
  const Eigen::VectorXcd& lambda = eig.eigenvalues();
  const Eigen::MatrixXcd& V = eig.eigenvectors();
  for (Eigen::Index i = 0; i < q; ++i) {
    if (std::abs(lambda(i)) <= kZeroEigenvalueRel * smax) {
      throw NumericalError("LearningGain: G is singular (eigenvalue " +
                           ShortNumber(std::abs(lambda(i))) + " vs sigma_max " + ShortNumber(smax) +
                           "): the phase-cancellation law needs every eigenvalue non-zero");
    }
  }
  const Eigen::VectorXd sv = Eigen::JacobiSVD<Eigen::MatrixXcd>(V).singularValues();
  const double cond = sv(0) / sv(q - 1);
  if (!(cond <= kDefectiveCondition)) {
    throw NumericalError("LearningGain: G is not diagonalizable (eigenvector condition number " +
                         ShortNumber(cond) + " > 1e12): use --law svd");
  }
  Eigen::VectorXcd lambda_l(q);
  for (Eigen::Index i = 0; i < q; ++i) {
    const double a = std::abs(lambda(i));
    lambda_l(i) = gamma * std::conj(lambda(i)) / a / std::max(a, g0);
  }
  const Eigen::PartialPivLU<Eigen::MatrixXcd> lu(V);
  return V * lambda_l.asDiagonal() * lu.inverse();
}

// L = V diag(w(s_i)) U^H from the thin SVD of G, for a per-direction weight w.
template <typename Weight>
Eigen::MatrixXcd FromSvd(const Eigen::Ref<const Eigen::MatrixXcd>& G, Weight weight) {
  Eigen::JacobiSVD<Eigen::MatrixXcd> svd(G, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Eigen::VectorXd& s = svd.singularValues();
  const double smax = s(0);
  if (!(smax > 0.0)) throw NumericalError("LearningGain: G is zero (no actuator reaches a sensor)");
  Eigen::VectorXcd w(s.size());
  for (Eigen::Index i = 0; i < s.size(); ++i) w(i) = weight(s(i), smax);
  return svd.matrixV() * w.asDiagonal() * svd.matrixU().adjoint();
}

// Indexed by LearningLaw.
constexpr const char* kLearningLawNames[] = {"phase", "svd", "reginv", "adjoint", "eq32"};
static_assert(std::size(kLearningLawNames) == EnumCount<LearningLaw>::value);

}  // namespace

std::string ToString(LearningLaw law) { return CheckedNameAt(kLearningLawNames, law); }

LearningLaw LearningLawFromString(const std::string& name, const std::string& what) {
  if (const auto law = ValueNamed<LearningLaw>(kLearningLawNames, name)) return *law;
  throw UsageError(what + ": unknown learning law '" + name +
                   "', expected one of phase, svd, reginv, adjoint, eq32");
}

bool LearningGainOptions::IsValid(std::string* why) const {
  auto fail = [why](const std::string& m) {
    if (why != nullptr) *why = m;
    return false;
  };
  if (!(gain > 0.0 && gain <= 1.0)) {
    return fail("learning.gain: expected gamma in (0, 1], got " + ShortNumber(gain));
  }
  if (!(magnitude_floor >= 0.0 && std::isfinite(magnitude_floor))) {
    return fail("learning.magnitude_floor: expected g0 >= 0 (0 = normalise all), got " +
                ShortNumber(magnitude_floor));
  }
  if (!(regularization > 0.0 && std::isfinite(regularization))) {
    return fail("learning.regularization: expected eps > 0, got " + ShortNumber(regularization));
  }
  if (!(adjoint_gain >= 0.0 && std::isfinite(adjoint_gain))) {
    return fail("learning.adjoint_gain: expected b > 0, got " + ShortNumber(adjoint_gain));
  }
  if (law == LearningLaw::kAdjoint && !(adjoint_gain > 0.0)) {
    return fail("learning.adjoint_gain: the adjoint law needs b > 0, got " +
                ShortNumber(adjoint_gain));
  }
  return true;
}

Eigen::MatrixXcd LearningGain(const Eigen::Ref<const Eigen::MatrixXcd>& G,
                              const LearningGainOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw UsageError(why);
  if (G.rows() < 1 || G.cols() < 1) {
    throw UsageError("LearningGain: G is empty (" + CompactShapeText(G) +
                     "), expected q x m with q, m >= 1");
  }
  CheckFinite(G, "LearningGain: G");
  const double gamma = options.gain;
  const double g0 = options.magnitude_floor;
  switch (options.law) {
    case LearningLaw::kPhaseCancellation:
    case LearningLaw::kEq32:  // the same law; the stage set eq. (32)'s gamma and g0
      return PhaseCancellation(G, gamma, g0);
    case LearningLaw::kSvd:
      return FromSvd(G, [gamma, g0](double s, double smax) {
        return s <= kZeroSingularRel * smax ? 0.0 : gamma / std::max(s, g0);
      });
    case LearningLaw::kRegularizedInverse: {
      const double eps = options.regularization;
      return FromSvd(G, [gamma, eps](double s, double smax) {
        return gamma * s / (s * s + eps * smax * smax);
      });
    }
    case LearningLaw::kAdjoint: {
      if (G.isZero(0.0)) {
        throw NumericalError("LearningGain: G is zero (no actuator reaches a sensor)");
      }
      return options.adjoint_gain * G.adjoint();
    }
  }
  assert(false);
  return {};
}

IterationAnalysis AnalyseIteration(const Eigen::Ref<const Eigen::MatrixXcd>& G,
                                   const Eigen::Ref<const Eigen::MatrixXcd>& L) {
  if (G.rows() < 1 || G.cols() < 1 || L.rows() != G.cols() || L.cols() != G.rows()) {
    throw UsageError("AnalyseIteration: G is " + CompactShapeText(G) + " and L is " +
                     CompactShapeText(L) + ", expected q x m and m x q with q, m >= 1");
  }
  CheckFinite(G, "AnalyseIteration: G");
  CheckFinite(L, "AnalyseIteration: L");
  const Eigen::Index q = G.rows();
  const Eigen::MatrixXcd GL = G * L;

  Eigen::VectorXcd mu(q);
  Eigen::MatrixXcd vectors(q, q);
  Eigen::MatrixXcd inverse(q, q);
  Eigen::ComplexSchur<Eigen::MatrixXcd> schur(GL);
  if (schur.info() != Eigen::Success) {
    throw NumericalError("AnalyseIteration: the Schur decomposition of G L did not converge");
  }
  const Eigen::MatrixXcd& R = schur.matrixT();
  const double upper = R.triangularView<Eigen::StrictlyUpper>().toDenseMatrix().norm();
  if (upper <= kNormalRel * R.norm()) {
    mu = R.diagonal();
    vectors = schur.matrixU();
    inverse = vectors.adjoint();
  } else {
    Eigen::ComplexEigenSolver<Eigen::MatrixXcd> eig(GL);
    if (eig.info() != Eigen::Success) {
      throw NumericalError("AnalyseIteration: the eigen decomposition of G L did not converge");
    }
    mu = eig.eigenvalues();
    vectors = eig.eigenvectors();
    for (Eigen::Index j = 0; j < q; ++j) vectors.col(j).normalize();
    const Eigen::FullPivLU<Eigen::MatrixXcd> lu(vectors);
    // A defective T has no eigenvector basis: the coordinates are then undefined (NaN).
    inverse = lu.isInvertible()
                  ? Eigen::MatrixXcd(lu.inverse())
                  : Eigen::MatrixXcd::Constant(q, q, std::numeric_limits<double>::quiet_NaN());
  }

  std::vector<Eigen::Index> order(q);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&mu](Eigen::Index a, Eigen::Index b) {
    return std::abs(1.0 - mu(a)) > std::abs(1.0 - mu(b));
  });

  IterationAnalysis out;
  out.gain_eigenvalues.resize(q);
  out.eigenvalues.resize(q);
  out.directions.resize(q, q);
  out.coordinates.resize(q, q);
  out.contraction.resize(q);
  out.repetitions_to_20db.resize(q);
  out.repetitions_to_40db.resize(q);
  for (Eigen::Index k = 0; k < q; ++k) {
    const Eigen::Index i = order[k];
    out.gain_eigenvalues(k) = mu(i);
    out.eigenvalues(k) = 1.0 - mu(i);
    out.directions.col(k) = vectors.col(i);
    out.coordinates.row(k) = inverse.row(i);
    out.contraction(k) = std::abs(out.eigenvalues(k));
    out.repetitions_to_20db(k) = RepetitionsToReach(out.contraction(k), -20.0);
    out.repetitions_to_40db(k) = RepetitionsToReach(out.contraction(k), -40.0);
  }
  out.spectral_radius = out.contraction(0);
  const Eigen::MatrixXcd T = Eigen::MatrixXcd::Identity(q, q) - GL;
  out.norm = Eigen::JacobiSVD<Eigen::MatrixXcd>(T).singularValues()(0);
  return out;
}

namespace {
// A gain eigenvalue of G L this small relative to the largest is zero: its direction is outside
// range(G L) (q - m of them for a q x m plant with q > m; rounding leaves ~1e-16 there).
constexpr double kOutsideRangeRel = 1e-10;

bool IsOutsideRange(const IterationAnalysis& a, Eigen::Index i, double largest) {
  return std::abs(a.gain_eigenvalues(i)) <= kOutsideRangeRel * largest;
}
}  // namespace

Eigen::Index IterationAnalysis::OutsideRange() const {
  const double largest = gain_eigenvalues.size() > 0 ? gain_eigenvalues.cwiseAbs().maxCoeff() : 0;
  if (!(largest > 0.0)) return 0;
  Eigen::Index n = 0;
  for (Eigen::Index i = 0; i < gain_eigenvalues.size(); ++i) n += IsOutsideRange(*this, i, largest);
  return n;
}

double IterationAnalysis::ControlledRadius() const {
  const double largest = gain_eigenvalues.size() > 0 ? gain_eigenvalues.cwiseAbs().maxCoeff() : 0;
  if (!(largest > 0.0)) return std::numeric_limits<double>::infinity();
  double radius = 0.0;
  for (Eigen::Index i = 0; i < gain_eigenvalues.size(); ++i) {
    if (!IsOutsideRange(*this, i, largest)) radius = std::max(radius, contraction(i));
  }
  return radius;
}

double RepetitionsToReach(double contraction, double db) {
  if (!(db < 0.0) || !std::isfinite(db)) {
    throw UsageError("RepetitionsToReach: expected a target below 0 dB, got " + ShortNumber(db));
  }
  if (!(contraction >= 0.0) || std::isnan(contraction)) {
    throw UsageError("RepetitionsToReach: expected a contraction >= 0, got " +
                     ShortNumber(contraction));
  }
  if (contraction >= 1.0) return std::numeric_limits<double>::infinity();
  if (contraction == 0.0) return 1.0;
  const double r = db / (20.0 * std::log10(contraction));
  // A ratio within rounding of an integer n means c^n meets the target: do not round up past it.
  return std::max(1.0, std::ceil(r * (1.0 - 1e-12)));
}

}  // namespace vibiso
