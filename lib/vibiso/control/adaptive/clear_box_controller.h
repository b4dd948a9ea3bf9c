// What the two time-domain clear-box controllers (sine_cosine.h, adaptive_basis.h) share as
// FeedforwardControllers: the regression of eq. (17) they adapt (its inputs and outputs are the
// controller's actuators and sensors), its RLS coefficients, the freeze switch and the health
// check on the RLS state and the last command. Each derived controller builds its own basis.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <ostream>
#include <string>
#include <utility>

#include "vibiso/control/adaptive/disturbance_effect_filter.h"
#include "vibiso/control/controller.h"

namespace vibiso {

class ClearBoxController : public FeedforwardController {
 public:
  Eigen::Index actuators() const override { return regression_.inputs(); }
  Eigen::Index sensors() const override { return regression_.outputs(); }
  Eigen::Index references() const override { return 0; }
  void Freeze(bool frozen) override { frozen_ = frozen; }

  Eigen::Index CoefficientCount() const override { return regression_.rls().parameters(); }
  void Coefficients(Eigen::Ref<Eigen::VectorXd> out) const override {
    out = regression_.rls().theta();
  }
  bool Healthy(std::string* why) const override {
    return ClearBoxHealthy(regression_, last_u_, health_name_, why);
  }

  const ClearBoxRegression& regression() const { return regression_; }

 protected:
  // The regression as ClearBoxRegression(disturbance_free, basis_size, rls, prefix);
  // `health_name` names the command in Healthy's message. last_u_ starts at zero.
  ClearBoxController(const ArxModel& disturbance_free, Eigen::Index basis_size,
                     const RlsOptions& rls, const std::string& prefix, std::string health_name)
      : regression_(disturbance_free, basis_size, rls, prefix),
        last_u_(Eigen::VectorXd::Zero(regression_.inputs())),
        health_name_(std::move(health_name)) {}

  // Describe's line on the RLS: "  RLS: forgetting lambda_f = ..., ridge R" (no newline), with
  // `rls` the options the regression was built with.
  void DescribeRls(std::ostream& s, const RlsOptions& rls) const {
    s << "  RLS: forgetting lambda_f = " << rls.forgetting << " (memory ~"
      << 1.0 / std::max(1e-12, 1.0 - rls.forgetting) << " samples), initial covariance ";
    if (rls.initial_covariance > 0.0) {
      s << rls.initial_covariance;
    } else {
      s << "automatic";
      if (regression_.rls().initialized())
        s << " (" << regression_.rls().initial_covariance() << ")";
    }
    s << ", ridge " << rls.regularization;
  }

  ClearBoxRegression regression_;
  Eigen::VectorXd last_u_;  // the last command (u(k) = Psi b(k))
  bool frozen_ = false;

 private:
  std::string health_name_;
};

}  // namespace vibiso
