#include "vibiso/control/adaptive/sine_cosine.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <sstream>

#include "vibiso/core/error.h"

namespace vibiso {

namespace {

double Wrap(double phase) {
  // (-pi, pi]; one step at a time suffices since |omega| <= pi per sample.
  if (phase > M_PI) phase -= 2.0 * M_PI;
  if (phase <= -M_PI) phase += 2.0 * M_PI;
  return phase;
}

// L, after the checks the regression's size depends on.
int ToneCount(const ArxModel& model, double fs, const SineCosineOptions& options) {
  CheckControllerModel(model, fs, "sincos");
  std::string why;
  if (!options.IsValid(fs, &why)) throw UsageError(why);
  return options.frequencies_hz.empty() ? options.tones
                                        : static_cast<int>(options.frequencies_hz.size());
}

}  // namespace

bool SineCosineOptions::IsValid(double fs, std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why != nullptr) *why = "sincos." + m;
    return false;
  };
  for (std::size_t i = 0; i < frequencies_hz.size(); ++i) {
    const double f = frequencies_hz[i];
    if (!(f > 0.0 && f < fs / 2.0)) {
      return fail("frequencies_hz[" + std::to_string(i + 1) + "]: expected 0 < f < fs / 2 = " +
                  std::to_string(fs / 2.0) + " Hz, got " + std::to_string(f));
    }
  }
  if (frequencies_hz.empty()) {
    if (tones < 1) return fail("tones: expected L >= 1 when frequencies_hz is empty");
    if (!track) return fail("frequencies_hz: empty, so track must be on to estimate them");
  }
  if (!rls.IsValid("sincos.rls.", why)) return false;
  if (track && !tracker.IsValid("sincos.tracker.", why)) return false;
  return true;
}

ClearBoxSineCosine::ClearBoxSineCosine(const ArxModel& model, double fs,
                                       const SineCosineOptions& options)
    : ClearBoxSineCosine(model, fs, options, ToneCount(model, fs, options)) {}

ClearBoxSineCosine::ClearBoxSineCosine(const ArxModel& model, double fs,
                                       const SineCosineOptions& options, int tones)
    : ClearBoxController(model, 2 * tones, options.rls, "sincos.", "sine/cosine"),
      options_(options),
      fs_(fs),
      tones_(tones) {
  omega_ = Eigen::VectorXd::Zero(tones_);
  phase_ = Eigen::VectorXd::Zero(tones_);
  basis_ = Eigen::VectorXd::Zero(2 * tones_);
  frequencies_hz_.assign(tones_, 0.0);
  if (!options.frequencies_hz.empty()) SetFrequencies(options.frequencies_hz);
  if (options.track) {
    tracker_ = std::make_unique<FrequencyTracker>(regression_.outputs(), fs, tones_,
                                                  options.tracker, "sincos.tracker.");
  }
}

void ClearBoxSineCosine::SetFrequencies(const std::vector<double>& hz) {
  assert(static_cast<int>(hz.size()) == tones_);
  for (int i = 0; i < tones_; ++i) {
    frequencies_hz_[i] = hz[i];
    omega_(i) = 2.0 * M_PI * hz[i] / fs_;  // the phase is kept: continuity across updates
  }
  have_frequencies_ = true;
}

void ClearBoxSineCosine::Command(const Eigen::Ref<const Eigen::VectorXd>& x,
                                 Eigen::Ref<Eigen::VectorXd> u) {
  (void)x;
  assert(u.size() == actuators());
  if (!have_frequencies_) {
    basis_.setZero();
    u.setZero();
    last_u_.setZero();
    return;
  }
  for (int i = 0; i < tones_; ++i) {
    basis_(2 * i) = std::cos(phase_(i));
    basis_(2 * i + 1) = std::sin(phase_(i));
    phase_(i) = Wrap(phase_(i) + omega_(i));
  }
  regression_.Command(basis_, u);
  last_u_ = u;
}

void ClearBoxSineCosine::Observe(const Eigen::Ref<const Eigen::VectorXd>& y,
                                 const Eigen::Ref<const Eigen::VectorXd>& u_applied) {
  regression_.Observe(y, u_applied, basis_, !frozen_ && have_frequencies_);
  if (tracker_ && regression_.eta_valid() && tracker_->Push(regression_.eta())) {
    const FrequencyUpdate& update = tracker_->last_update();
    if (static_cast<int>(update.frequencies_hz.size()) == tones_) {
      const double threshold = options_.reset_threshold_hz != 0.0
                                   ? options_.reset_threshold_hz
                                   : 0.1 * fs_ * (1.0 - options_.rls.forgetting) / (2.0 * M_PI);
      double largest = 0.0;
      for (int i = 0; i < tones_; ++i) {
        largest = std::max(largest, std::abs(update.frequencies_hz[i] - frequencies_hz_[i]));
      }
      SetFrequencies(update.frequencies_hz);
      if (threshold >= 0.0 && largest > threshold) {
        regression_.rls().ResetCovariance();
        ++resets_;
      }
    }
  }
}

std::vector<std::string> ClearBoxSineCosine::TrackedNames() const {
  std::vector<std::string> names;
  for (int i = 0; i < tones_; ++i) names.push_back("f" + std::to_string(i + 1) + "_hz");
  return names;
}

void ClearBoxSineCosine::Tracked(Eigen::Ref<Eigen::VectorXd> out) const {
  for (int i = 0; i < tones_; ++i) out(i) = frequencies_hz_[i];
}

std::string ClearBoxSineCosine::Describe() const {
  std::ostringstream s;
  s << "clear-box sine/cosine (Agrawal & Chen 2004, eqs. 16-18): q = " << sensors()
    << " sensors, m = " << actuators() << " actuators, ARX order p = " << regression_.order()
    << ", L = " << tones_ << " tones, " << CoefficientCount() << " coefficients\n";
  s << "  frequencies (Hz):";
  if (!have_frequencies_) {
    s << " none yet (first estimate after " << options_.tracker.update_interval_s << " s)";
  } else {
    for (double f : frequencies_hz_) s << " " << f;
  }
  s << "\n";
  DescribeRls(s, options_.rls);
  s << "\n";
  if (tracker_) {
    s << "  tracking: every " << options_.tracker.update_interval_s << " s from the last "
      << options_.tracker.window_s << " s of eta (";
    if (options_.tracker.estimator == FrequencyEstimator::kArxModal) {
      s << "ARX modal, AR order "
        << (options_.tracker.arx_order > 0 ? options_.tracker.arx_order
                                           : AutomaticArxModalOrder(tracker_->channels(), tones_));
    } else {
      s << "periodogram x" << options_.tracker.zero_padding
        << (options_.tracker.refine ? " + tone fit" : "");
    }
    s << "), " << tracker_->updates() << " updates and " << resets_ << " covariance resets so far";
  } else {
    s << "  tracking: off (frequencies fixed)";
  }
  return s.str();
}

}  // namespace vibiso
