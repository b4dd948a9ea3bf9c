#include "vibiso/control/lq/lqff_controller.h"

#include <cmath>

#include "vibiso/core/error.h"
#include "vibiso/core/format.h"

namespace vibiso {

bool LqffControllerData::IsValid(std::string* why) const {
  auto fail = [&](const std::string& s) {
    if (why) *why = s;
    return false;
  };
  const Eigen::Index n = Ad.rows();
  if (!(dt > 0) || !std::isfinite(dt)) return fail("dt must be a positive number of seconds");
  if (n == 0 || Ad.cols() != n) return fail("Ad must be square and non-empty");
  if (Bd.rows() != n || Bd.cols() != 1) return fail("Bd must be n x 1");
  if (Ed.rows() != n || Ed.cols() != 1) return fail("Ed must be n x 1");
  if (K.size() != n) return fail("K must have n entries");
  if (g.size() < 1) return fail("g must hold at least the proportional feedforward gain");
  const Eigen::Index q = Cy.rows();
  if (q == 0 || Cy.cols() != n) return fail("Cy must be q x n with q >= 1");
  if (L.rows() != n || L.cols() != q) return fail("L must be n x q");
  if (Dy.size() != q || Fy.size() != q) return fail("Dy and Fy must have q entries");
  if (current_row.size() != n) return fail("current_row must have n entries");
  if (current_state < -1 || current_state >= n) return fail("current_state out of range");
  const bool finite = Ad.allFinite() && Bd.allFinite() && Ed.allFinite() && K.allFinite() &&
                      g.allFinite() && L.allFinite() && Cy.allFinite() && Dy.allFinite() &&
                      Fy.allFinite() && current_row.allFinite() && std::isfinite(current_input);
  if (!finite) return fail("every gain and model entry must be finite");
  return true;
}

LqffController::LqffController(const LqffControllerData& data) : data_(data) {
  std::string why;
  if (!data_.IsValid(&why)) throw UsageError("lqff controller: " + why);
  const Eigen::Index n = data_.Ad.rows();
  xh_ = Eigen::VectorXd::Zero(n);
  next_ = Eigen::VectorXd::Zero(n);
  innovation_ = Eigen::VectorXd::Zero(data_.Cy.rows());
  history_ = Eigen::VectorXd::Zero(data_.g.size());
  derivatives_ = Eigen::VectorXd::Zero(data_.g.size());
}

void LqffController::Command(const Eigen::Ref<const Eigen::VectorXd>& x,
                             Eigen::Ref<Eigen::VectorXd> u) {
  const Eigen::Index orders = history_.size();
  for (Eigen::Index j = orders - 1; j > 0; --j) history_(j) = history_(j - 1);
  history_(0) = x(0);
  w_ = x(0);
  ++seen_;
  // Backward differences: w^(r)(k) ~ sum_j (-1)^j C(r, j) w(k - j) / dt^r, zero until r + 1
  // samples have been seen (the record starts from rest).
  derivatives_(0) = w_;
  for (Eigen::Index r = 1; r < orders; ++r) {
    if (seen_ <= r) {
      derivatives_(r) = 0.0;
      continue;
    }
    double sum = 0.0, binomial = 1.0;
    for (Eigen::Index j = 0; j <= r; ++j) {
      sum += ((j % 2) ? -binomial : binomial) * history_(j);
      binomial = binomial * static_cast<double>(r - j) / static_cast<double>(j + 1);
    }
    derivatives_(r) = sum / std::pow(data_.dt, static_cast<double>(r));
  }
  u_design_ = -data_.K.dot(xh_) + data_.g.dot(derivatives_);
  u(0) = data_.current_row.dot(xh_) + data_.current_input * u_design_;
}

void LqffController::Observe(const Eigen::Ref<const Eigen::VectorXd>& y,
                             const Eigen::Ref<const Eigen::VectorXd>& u_applied) {
  if (data_.current_state >= 0) {
    xh_(data_.current_state) = u_applied(0);
  } else if (data_.current_input != 0.0) {
    // What the plant actually received, so saturation is seen by the estimate.
    u_design_ = (u_applied(0) - data_.current_row.dot(xh_)) / data_.current_input;
  }
  innovation_.noalias() = y - data_.Cy * xh_;
  innovation_ -= data_.Dy * u_design_ + data_.Fy * w_;
  next_.noalias() = data_.Ad * xh_;
  next_ += data_.Bd.col(0) * u_design_ + data_.Ed.col(0) * w_;
  next_.noalias() += data_.L * innovation_;
  xh_.swap(next_);
}

bool LqffController::Healthy(std::string* why) const {
  if (xh_.allFinite() && std::isfinite(u_design_)) return true;
  if (why) *why = "lqff: the state estimate is no longer finite";
  return false;
}

Eigen::VectorXd LqffController::DivergenceWeights() const {
  Eigen::VectorXd w = Eigen::VectorXd::Zero(data_.Cy.rows());
  w(0) = 1.0;
  return w;
}

std::string LqffController::Describe() const {
  std::string s = "lqff: LQR feedback + preview feedforward (Hampton et al. 1992), " +
                  std::to_string(data_.Ad.rows()) + " states, " +
                  std::to_string(data_.g.size() - 1) + " derivative term(s), at " +
                  ShortNumber(1.0 / data_.dt) + " Hz\n";
  s += "  K =";
  for (Eigen::Index i = 0; i < data_.K.size(); ++i) s += " " + ShortNumber(data_.K(i));
  s += "\n  feedforward on w:";
  for (Eigen::Index i = 0; i < data_.g.size(); ++i) s += " " + ShortNumber(data_.g(i));
  s += "\n  state from a steady-state Kalman predictor on " + std::to_string(data_.Cy.rows()) +
       " sensors\n";
  return s;
}

}  // namespace vibiso
