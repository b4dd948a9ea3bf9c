#include "vibiso/ident/order_selection.h"

#include <cmath>
#include <limits>

#include "vibiso/core/error.h"
#include "vibiso/core/format.h"

namespace vibiso {

double Aic(const Eigen::VectorXd& residual_rms, Eigen::Index equations, int parameters) {
  double sum_log = 0.0;
  for (Eigen::Index c = 0; c < residual_rms.size(); ++c) {
    const double sigma = residual_rms(c);
    if (!(sigma > 0.0) || !std::isfinite(sigma)) return std::numeric_limits<double>::quiet_NaN();
    sum_log += 2.0 * std::log(sigma);
  }
  return static_cast<double>(equations) * sum_log + 2.0 * parameters;
}

Eigen::VectorXd ResidualRmsFromFit(const Eigen::VectorXd& fit_pct,
                                   const Eigen::Ref<const Eigen::MatrixXd>& y) {
  Eigen::VectorXd rms(y.cols());
  for (Eigen::Index c = 0; c < y.cols(); ++c) {
    const double spread = std::sqrt((y.col(c).array() - y.col(c).mean()).square().mean());
    rms(c) = (1.0 - fit_pct(c) / 100.0) * spread;
  }
  return rms;
}

void ChooseOrder(OrderSelection* s) {
  double best = -std::numeric_limits<double>::infinity();
  std::string why;
  for (OrderCandidate& c : s->candidates) {
    const Eigen::VectorXd& fits = s->one_step_score ? c.one_step_fit_pct : c.free_run_fit_pct;
    c.score_pct = fits.size() > 0 ? fits.mean() : std::numeric_limits<double>::quiet_NaN();
    c.eligible =
        c.failure.empty() && !c.diverged && c.spectral_radius < 1.0 && std::isfinite(c.score_pct);
    if (c.eligible) best = std::max(best, c.score_pct);
  }
  const OrderCandidate* chosen = nullptr;
  for (OrderCandidate& c : s->candidates) {
    if (!c.eligible || c.score_pct < best - kOrderTiePct) continue;
    // NaN AIC (a perfect one-step fit) counts as the lowest: nothing fits better.
    const bool lower = chosen == nullptr || !(c.aic >= chosen->aic);
    if (lower) chosen = &c;
  }
  if (chosen == nullptr) {
    // Why each order was refused, consecutive orders with the same reason as one range.
    auto reason = [](const OrderCandidate& c) {
      return !c.failure.empty() ? c.failure
             : c.diverged       ? std::string("free run diverged")
             : c.spectral_radius >= 1.0
                 ? "unstable (spectral radius " + ShortNumber(c.spectral_radius, 4) + ")"
                 : std::string("no finite fit");
    };
    std::string list;
    const auto& cs = s->candidates;
    for (size_t i = 0; i < cs.size();) {
      size_t j = i;
      while (j + 1 < cs.size() && reason(cs[j + 1]) == reason(cs[i])) ++j;
      if (!list.empty()) list += "; ";
      list += std::to_string(cs[i].order) + (j > i ? ".." + std::to_string(cs[j].order) : "") +
              ": " + reason(cs[i]);
      i = j + 1;
    }
    throw NumericalError("--order auto: no " + s->what + " gave a stable model that validates (" +
                         list + "); give --order, --detrend linear or another --estimate part");
  }
  for (OrderCandidate& c : s->candidates) c.chosen = &c == chosen;
  s->chosen = chosen->order;
}

}  // namespace vibiso
