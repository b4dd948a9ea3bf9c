#include "vibiso/control/adaptive/me_lms.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cassert>
#include <cmath>
#include <sstream>
#include <utility>

#include "vibiso/core/checks.h"
#include "vibiso/core/error.h"
#include "vibiso/core/format.h"

namespace vibiso {
namespace {

using ConstMap = Eigen::Map<const Eigen::MatrixXd>;
using Map = Eigen::Map<Eigen::MatrixXd>;

// Shape of a plant FIR (J taps, L x M each, finite), or InputError naming `who` and the tap.
void CheckFir(const std::string& who, const FirModel& model, Eigen::Index* l, Eigen::Index* m) {
  if (model.taps.empty()) throw InputError(who + ": the plant FIR model has no taps");
  *l = model.taps[0].rows();
  *m = model.taps[0].cols();
  if (*l < 1 || *m < 1) {
    throw InputError(who + ": the plant FIR model is " + std::to_string(*l) + " x " +
                     std::to_string(*m) + " (expected at least one sensor and one actuator)");
  }
  for (size_t j = 0; j < model.taps.size(); ++j) {
    const Eigen::MatrixXd& g = model.taps[j];
    if (g.rows() != *l || g.cols() != *m) {
      throw InputError(who + ": plant FIR tap " + std::to_string(j) + " is " + ShapeText(g) +
                       ", expected " + std::to_string(*l) + " x " + std::to_string(*m));
    }
    if (!g.allFinite()) {
      throw InputError(who + ": plant FIR tap " + std::to_string(j) + " has a non-finite entry");
    }
  }
}

// (L M) x J: column j = G_j flattened column-major (l fastest, then m).
Eigen::MatrixXd FlattenFir(const FirModel& model, Eigen::Index l, Eigen::Index m) {
  const Eigen::Index j_taps = model.length();
  Eigen::MatrixXd flat(l * m, j_taps);
  for (Eigen::Index j = 0; j < j_taps; ++j) {
    flat.col(j) = ConstMap(model.taps[static_cast<size_t>(j)].data(), l * m, 1);
  }
  return flat;
}

}  // namespace

bool MeLmsOptions::IsValid(std::string* why) const {
  auto fail = [why](const std::string& m) {
    if (why != nullptr) *why = "melms option " + m;
    return false;
  };
  if (taps < 1) return fail("taps must be >= 1, got " + std::to_string(taps));
  if (!(mu >= 0.0 && std::isfinite(mu))) {
    return fail("mu must be >= 0 (0 = mu_fraction of the bound), got " + ShortNumber(mu));
  }
  if (!(mu_fraction > 0.0 && mu_fraction < 1.0)) {
    return fail(
        "mu_fraction must be in (0, 1) (a fraction of the step bound 1 / lambda_max), got " +
        ShortNumber(mu_fraction));
  }
  if (!(leakage >= 0.0 && std::isfinite(leakage))) {
    return fail("leakage must be >= 0, got " + ShortNumber(leakage));
  }
  if (!(normalized_mu > 0.0 && normalized_mu < 2.0)) {
    return fail("normalized_mu must be in (0, 2), got " + ShortNumber(normalized_mu));
  }
  if (!(delta > 0.0 && std::isfinite(delta))) {
    return fail("delta must be > 0, got " + ShortNumber(delta));
  }
  if (bound_samples < 1) {
    return fail("bound_samples must be >= 1, got " + std::to_string(bound_samples));
  }
  if (error_band_low_hz != 0.0 || error_band_high_hz != 0.0) {
    if (!(error_band_low_hz > 0.0 && error_band_low_hz < error_band_high_hz &&
          std::isfinite(error_band_high_hz))) {
      return fail("error band: expected 0 < low < high Hz (or both 0 = off), got " +
                  ShortNumber(error_band_low_hz) + ":" + ShortNumber(error_band_high_hz));
    }
    if (error_band_sections < 1) {
      return fail("error band sections must be >= 1, got " + std::to_string(error_band_sections));
    }
  }
  if (!normalized && mu > 0.0 && !(2.0 * mu * leakage < 1.0)) {
    return fail(
        "leakage: 2 mu leakage must be < 1 (the leak factor 1 - 2 mu leakage would not be "
        "positive), got mu = " +
        ShortNumber(mu) + ", leakage = " + ShortNumber(leakage));
  }
  return true;
}

void MeLmsOptions::Validate() const {
  std::string why;
  if (!IsValid(&why)) throw UsageError(why);
}

LmsStepBound EstimateLmsStepBound(const FirModel& plant_model,
                                  const Eigen::Ref<const Eigen::MatrixXd>& reference, int taps,
                                  Eigen::Index max_samples) {
  const std::string who = "EstimateLmsStepBound";
  if (taps < 1) throw UsageError(who + ": taps must be >= 1, got " + std::to_string(taps));
  if (max_samples < 1) {
    throw UsageError(who + ": max_samples must be >= 1, got " + std::to_string(max_samples));
  }
  Eigen::Index l = 0, m = 0;
  CheckFir(who, plant_model, &l, &m);
  const Eigen::Index r = reference.cols();
  if (r < 1) throw InputError(who + ": the reference has no columns");
  const Eigen::Index j_taps = plant_model.length();
  const Eigen::Index i_taps = taps;
  const Eigen::Index n = std::min(reference.rows(), max_samples);
  const Eigen::Index skip = j_taps - 1;
  if (n - skip < i_taps) {
    throw InputError(who + ": the reference has " + std::to_string(reference.rows()) +
                     " samples (using " + std::to_string(n) + "); need at least J - 1 + I = " +
                     std::to_string(skip + i_taps) + " for J = " + std::to_string(j_taps) +
                     " model taps and I = " + std::to_string(i_taps) + " lags");
  }
  for (Eigen::Index c = 0; c < r; ++c) {
    for (Eigen::Index k = 0; k < n; ++k) {
      if (!std::isfinite(reference(k, c))) {
        throw InputError(who + ": reference column " + std::to_string(c + 1) + ", sample " +
                         std::to_string(k) + " is not finite");
      }
    }
  }

  // Filtered references, column l + L m + L M rho, from rest: sum_j x_rho(k - j) vec(G_j)^T.
  const Eigen::MatrixXd flat = FlattenFir(plant_model, l, m);
  const Eigen::Index lm = l * m;
  Eigen::MatrixXd filtered = Eigen::MatrixXd::Zero(n, lm * r);
  for (Eigen::Index rho = 0; rho < r; ++rho) {
    for (Eigen::Index j = 0; j < j_taps && j < n; ++j) {
      filtered.block(j, rho * lm, n - j, lm).noalias() +=
          reference.col(rho).head(n - j) * flat.col(j).transpose();
    }
  }
  const Eigen::Index s = n - skip;
  const Eigen::Index mr = m * r;

  // Phi(tau) = (1/S) sum_l sum_k v_l(k) v_l(k - tau)^T, v_l's entries m + M rho, tau = 0 .. I-1.
  std::vector<Eigen::MatrixXd> phi(static_cast<size_t>(i_taps), Eigen::MatrixXd::Zero(mr, mr));
  Eigen::MatrixXd v_l(s, mr);
  for (Eigen::Index li = 0; li < l; ++li) {
    for (Eigen::Index c = 0; c < mr; ++c) {
      // Column (m, rho) of sensor li: filtered column li + L (m + M rho) = li + L c.
      v_l.col(c) = filtered.col(li + l * c).tail(s);
    }
    for (Eigen::Index tau = 0; tau < i_taps; ++tau) {
      phi[static_cast<size_t>(tau)].noalias() +=
          v_l.middleRows(tau, s - tau).transpose() * v_l.topRows(s - tau);
    }
  }
  const Eigen::Index dim = mr * i_taps;
  Eigen::MatrixXd big(dim, dim);
  for (Eigen::Index i = 0; i < i_taps; ++i) {
    for (Eigen::Index ip = i; ip < i_taps; ++ip) {
      const Eigen::MatrixXd& p = phi[static_cast<size_t>(ip - i)];
      big.block(i * mr, ip * mr, mr, mr) = p / static_cast<double>(s);
      if (ip != i) big.block(ip * mr, i * mr, mr, mr) = p.transpose() / static_cast<double>(s);
    }
  }
  LmsStepBound bound;
  bound.samples_used = s;
  bound.trace = big.trace();
  if (!(bound.trace > 0.0)) {
    throw InputError(who + ": the filtered reference is zero over the first " + std::to_string(n) +
                     " samples (the reference does not reach the sensors through the plant "
                     "model), so there is no step-size bound");
  }
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(big, Eigen::EigenvaluesOnly);
  if (eig.info() != Eigen::Success) {
    throw NumericalError(who + ": the eigenvalues of the " + std::to_string(dim) + " x " +
                         std::to_string(dim) + " filtered-reference correlation did not converge");
  }
  bound.lambda_max = eig.eigenvalues().maxCoeff();
  bound.mu_max_eigen = 1.0 / bound.lambda_max;
  bound.mu_max_trace = 1.0 / bound.trace;
  return bound;
}

Eigen::MatrixXd WeightedReference(const MeLmsOptions& options, double fs,
                                  const Eigen::Ref<const Eigen::MatrixXd>& reference) {
  if (!options.weighted()) return reference;
  BandPassFilter f(
      {options.error_band_low_hz, options.error_band_high_hz, options.error_band_sections}, fs,
      reference.cols());
  return f.Filter(reference);
}

double ResolveLmsStepSize(const MeLmsOptions& options, const LmsStepBound& bound) {
  if (options.normalized) return options.normalized_mu;
  if (options.mu > 0.0) return options.mu;
  return options.mu_fraction * bound.mu_max_eigen;
}

MultipleErrorLms::MultipleErrorLms(FirModel plant_model, Eigen::Index references,
                                   const MeLmsOptions& options, double mu)
    : options_(options), mu_(mu) {
  options_.Validate();
  CheckFir("melms", plant_model, &l_, &m_);
  if (references < 1) {
    throw UsageError("melms: needs at least one reference signal, got " +
                     std::to_string(references));
  }
  if (options_.normalized) {
    if (!(mu > 0.0 && mu < 2.0)) {
      throw UsageError("melms: the normalized step mu_n must be in (0, 2), got " + ShortNumber(mu));
    }
  } else {
    if (!(mu > 0.0 && std::isfinite(mu))) {
      throw UsageError("melms: the step mu must be > 0 and finite, got " + ShortNumber(mu));
    }
    if (!(2.0 * mu * options_.leakage < 1.0)) {
      throw UsageError("melms option leakage: 2 mu leakage must be < 1, got mu = " +
                       ShortNumber(mu) + ", leakage = " + ShortNumber(options_.leakage));
    }
  }
  r_ = references;
  i_ = options_.taps;
  j_ = plant_model.length();
  model_ = FlattenFir(plant_model, l_, m_);
  w_ = Eigen::VectorXd::Zero(m_ * r_ * i_);
  cap_x_ = std::max(i_, j_);
  x_hist_ = Eigen::MatrixXd::Zero(r_, 2 * cap_x_);
  x_pos_ = 0;
  v_hist_ = Eigen::MatrixXd::Zero(l_ * m_ * r_, 2 * i_);
  v_pos_ = 0;
  v_now_ = Eigen::VectorXd::Zero(l_ * m_ * r_);
  if (options_.weighted()) {
    if (!(plant_model.dt > 0.0)) {
      throw UsageError(
          "melms error band: the plant model has no sample time (dt), so the band "
          "cannot be placed");
    }
    const BandPassDesign band{options_.error_band_low_hz, options_.error_band_high_hz,
                              options_.error_band_sections};
    x_weight_ = std::make_unique<BandPassFilter>(band, 1.0 / plant_model.dt, r_);
    e_weight_ = std::make_unique<BandPassFilter>(band, 1.0 / plant_model.dt, l_);
    xf_hist_ = Eigen::MatrixXd::Zero(r_, 2 * j_);
    xf_now_ = Eigen::VectorXd::Zero(r_);
    e_now_ = Eigen::VectorXd::Zero(l_);
  }
}

void MultipleErrorLms::Command(const Eigen::Ref<const Eigen::VectorXd>& x,
                               Eigen::Ref<Eigen::VectorXd> u) {
  assert(x.size() == r_ && u.size() == m_);
  // Newest sample at the lowest column of the window: positions count down.
  x_pos_ = (x_pos_ == 0 ? cap_x_ : x_pos_) - 1;
  x_hist_.col(x_pos_) = x;
  x_hist_.col(x_pos_ + cap_x_) = x;
  const double* xw = x_hist_.data() + x_pos_ * r_;

  // r(k) = [G_0 .. G_{J-1}] [x(k) .. x(k-J+1)]: (L M) x J times J x r; with the error
  // weighting on, of F(x) instead (F commutes with the model).
  const double* xj = xw;
  if (x_weight_) {
    x_weight_->Step(x, xf_now_);
    xf_pos_ = (xf_pos_ == 0 ? j_ : xf_pos_) - 1;
    xf_hist_.col(xf_pos_) = xf_now_;
    xf_hist_.col(xf_pos_ + j_) = xf_now_;
    xj = xf_hist_.data() + xf_pos_ * r_;
  }
  const ConstMap x_window_j(xj, r_, j_);
  Map v_mat(v_now_.data(), l_ * m_, r_);
  v_mat.noalias() = model_ * x_window_j.transpose();
  v_pos_ = (v_pos_ == 0 ? i_ : v_pos_) - 1;
  v_hist_.col(v_pos_) = v_now_;
  v_hist_.col(v_pos_ + i_) = v_now_;

  // u(k) = W [x(k); x(k-1); ...; x(k-I+1)], W as M x (r I).
  const ConstMap w_mat(w_.data(), m_, r_ * i_);
  const Eigen::Map<const Eigen::VectorXd> x_window_i(xw, r_ * i_);
  u.noalias() = w_mat * x_window_i;
}

void MultipleErrorLms::Observe(const Eigen::Ref<const Eigen::VectorXd>& y,
                               const Eigen::Ref<const Eigen::VectorXd>& u_applied) {
  (void)u_applied;
  assert(y.size() == l_);
  // The error filter runs while frozen too, so its state is current when adaptation resumes.
  if (e_weight_) e_weight_->Step(y, e_now_);
  if (frozen_) return;
  // The I-sample window of filtered references as L x (M r I): row l is the regressor r_l(k) in
  // the coefficient order, so sum_l eps_l r_l(k) = window^T eps.
  const ConstMap window(v_hist_.data() + v_pos_ * l_ * m_ * r_, l_, m_ * r_ * i_);
  double step = 2.0 * mu_;
  if (options_.normalized) {
    step = mu_ / (options_.delta + options_.leakage + window.squaredNorm());
  }
  if (options_.leakage > 0.0) w_ *= 1.0 - step * options_.leakage;
  if (e_weight_) {
    w_.noalias() -= step * (window.transpose() * e_now_);
  } else {
    w_.noalias() -= step * (window.transpose() * y);
  }
}

void MultipleErrorLms::Coefficients(Eigen::Ref<Eigen::VectorXd> out) const {
  assert(out.size() == CoefficientCount());
  for (Eigen::Index m = 0; m < m_; ++m) {
    for (Eigen::Index rho = 0; rho < r_; ++rho) {
      for (Eigen::Index i = 0; i < i_; ++i) {
        out((m * r_ + rho) * i_ + i) = w_(m + m_ * (rho + r_ * i));
      }
    }
  }
}

bool MultipleErrorLms::Healthy(std::string* why) const {
  if (w_.allFinite()) return true;
  if (why != nullptr) {
    Eigen::Index bad = 0;
    while (bad < w_.size() && std::isfinite(w_(bad))) ++bad;
    const Eigen::Index m = bad % m_, rho = (bad / m_) % r_, i = bad / (m_ * r_);
    *why = "melms: coefficient w(actuator " + std::to_string(m + 1) + ", reference " +
           std::to_string(rho + 1) + ", tap " + std::to_string(i) + ") is not finite";
  }
  return false;
}

std::string MultipleErrorLms::Describe() const {
  std::ostringstream s;
  s << "melms: multiple-error (filtered-x) LMS" << (options_.normalized ? ", normalized" : "")
    << ", " << m_ << " actuators x " << l_ << " sensors, " << r_
    << (r_ == 1 ? " reference" : " references") << "\n";
  s << "  controller FIR I = " << i_
    << " taps per (actuator, reference); plant model FIR J = " << j_ << " taps\n";
  if (options_.normalized) {
    s << "  step mu_n = " << ShortNumber(mu_, 4) << " / (delta " << ShortNumber(options_.delta, 3)
      << " + leakage + |r(k)|^2)";
  } else {
    s << "  step mu = " << ShortNumber(mu_, 4);
  }
  if (bound_) {
    s << "; bound 1/lambda_max = " << ShortNumber(bound_->mu_max_eigen, 4)
      << ", 1/trace = " << ShortNumber(bound_->mu_max_trace, 4) << " (from " << bound_->samples_used
      << " samples)";
    if (!options_.normalized) {
      s << ", mu = " << ShortNumber(mu_ * bound_->lambda_max, 3) << " of 1/lambda_max";
    }
  }
  s << "\n  leakage gamma = " << ShortNumber(options_.leakage, 4);
  if (options_.weighted()) {
    s << "; error weighting: band-pass " << ShortNumber(options_.error_band_low_hz, 4) << " - "
      << ShortNumber(options_.error_band_high_hz, 4) << " Hz, " << options_.error_band_sections
      << " sections";
  }
  if (frozen_) s << "; adaptation frozen";
  return s.str();
}

std::unique_ptr<MultipleErrorLms> MakeMultipleErrorLms(
    const FirModel& plant_model, const Eigen::Ref<const Eigen::MatrixXd>& reference,
    const MeLmsOptions& options) {
  options.Validate();
  const LmsStepBound bound = EstimateLmsStepBound(
      plant_model,
      WeightedReference(options, plant_model.dt > 0 ? 1.0 / plant_model.dt : 0.0, reference),
      options.taps, options.bound_samples);
  auto lms = std::make_unique<MultipleErrorLms>(plant_model, reference.cols(), options,
                                                ResolveLmsStepSize(options, bound));
  lms->SetStepBound(bound);
  return lms;
}

}  // namespace vibiso
