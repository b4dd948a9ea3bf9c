#include "vibiso/control/adaptive/adaptive_basis.h"

#include <algorithm>
#include <cassert>
#include <sstream>
#include <utility>

#include "vibiso/core/error.h"

namespace vibiso {

namespace {

std::vector<int> ResolveDelays(const ArxModel& model, double fs,
                               const AdaptiveBasisOptions& options) {
  CheckControllerModel(model, fs, "basis");
  std::string why;
  if (!options.IsValid(&why)) throw UsageError(why);
  if (!options.delays.empty()) {
    const BasisDelayCheck check = CheckBasisDelays(options.delays);
    if (!check.ok()) throw UsageError("basis.delays: " + check.message);
    return options.delays;
  }
  const int count = options.count > 0 ? options.count : DefaultBasisCount(options.frequencies);
  BasisDelayOptions generation;
  generation.band_hz = options.band_hz;
  generation.fs_hz = fs;
  generation.offset = options.offset;
  return GenerateBasisDelays(count, generation);
}

}  // namespace

bool AdaptiveBasisOptions::IsValid(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why != nullptr) *why = "basis." + m;
    return false;
  };
  if (count < 0) return fail("count: expected N >= 0 (0 = 2 f + 1)");
  if (frequencies < 0) return fail("frequencies: expected f >= 0");
  if (delays.empty() && count == 0 && frequencies == 0) {
    return fail("count: N = 2 f + 1 = 1 with f = 0; give frequencies >= 1 or count");
  }
  if (offset < 1) return fail("offset: expected the shortest delay >= 1 sample (eq. 20a)");
  if (!(band_hz >= 0.0)) return fail("band_hz: expected >= 0 Hz (0 = unit spacing)");
  return rls.IsValid("basis.rls.", why);
}

ClearBoxAdaptiveBasis::ClearBoxAdaptiveBasis(const ArxModel& model, double fs,
                                             const AdaptiveBasisOptions& options)
    : ClearBoxAdaptiveBasis(model, options, ResolveDelays(model, fs, options)) {}

ClearBoxAdaptiveBasis::ClearBoxAdaptiveBasis(const ArxModel& model,
                                             const AdaptiveBasisOptions& options,
                                             std::vector<int> delays)
    : ClearBoxController(model, static_cast<Eigen::Index>(delays.size()) * model.outputs(),
                         options.rls, "basis.", "adaptive-basis"),
      options_(options),
      delays_(std::move(delays)),
      generated_(options.delays.empty()) {
  q_ = model.outputs();
  max_delay_ = *std::max_element(delays_.begin(), delays_.end());
  eta_hist_ = Eigen::MatrixXd::Zero(q_, 2 * max_delay_);
  basis_ = Eigen::VectorXd::Zero(regression_.basis_size());
  zero_eta_ = Eigen::VectorXd::Zero(q_);
}

void ClearBoxAdaptiveBasis::Command(const Eigen::Ref<const Eigen::VectorXd>& x,
                                    Eigen::Ref<Eigen::VectorXd> u) {
  (void)x;
  assert(u.size() == actuators());
  // After the Observe of sample k - 1, column head + d - 1 holds eta(k - d).
  for (std::size_t i = 0; i < delays_.size(); ++i) {
    basis_.segment(static_cast<Eigen::Index>(i) * q_, q_) = eta_hist_.col(head_ + delays_[i] - 1);
  }
  regression_.Command(basis_, u);
  last_u_ = u;
}

void ClearBoxAdaptiveBasis::Observe(const Eigen::Ref<const Eigen::VectorXd>& y,
                                    const Eigen::Ref<const Eigen::VectorXd>& u_applied) {
  // Adapt only once the basis history behind H(k) (p lags of b, each Delta_max etas deep)
  // holds valid eta throughout: a part-filled regressor would set the automatic initial
  // covariance from an unrepresentatively small power and overshoot.
  const bool full = valid_etas_ >= max_delay_ + regression_.order();
  regression_.Observe(y, u_applied, basis_, !frozen_ && full);
  if (regression_.eta_valid()) ++valid_etas_;
  head_ = (head_ + max_delay_ - 1) % max_delay_;
  const Eigen::VectorXd& eta = regression_.eta_valid() ? regression_.eta() : zero_eta_;
  eta_hist_.col(head_) = eta;
  eta_hist_.col(head_ + max_delay_) = eta;
}

std::string ClearBoxAdaptiveBasis::Describe() const {
  std::ostringstream s;
  s << "clear-box adaptive basis (Agrawal & Chen 2004, eqs. 16, 17, 19): q = " << sensors()
    << " sensors, m = " << actuators() << " actuators, ARX order p = " << regression_.order()
    << ", N = " << delays_.size() << " delayed copies of eta, " << CoefficientCount()
    << " coefficients\n";
  s << "  delays (samples):";
  for (int d : delays_) s << " " << d;
  s << (generated_ ? " (generated: greedy Golomb ruler" : " (given");
  if (generated_) {
    s << ", offset " << options_.offset << ", spacing for "
      << (options_.band_hz > 0.0 ? std::to_string(options_.band_hz) + " Hz" : std::string("unit"));
  }
  const BasisDelayCheck check = CheckBasisDelays(delays_);
  s << "); eq. (20): " << (check.ok() ? "all guidelines hold" : check.message) << "\n";
  DescribeRls(s, options_.rls);
  return s.str();
}

}  // namespace vibiso
