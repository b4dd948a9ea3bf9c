// Clear-box sine/cosine feedforward (Agrawal & Chen 2004, sec. 3.2.2, eqs. 16-18).
//
//   u_f(k) = sum_{i=1..L} [a_i cos(phi_i(k)) + b_i sin(phi_i(k))],   a_i, b_i m-vectors   (18)
//
// with phase accumulators phi_i(k+1) = phi_i(k) + 2 pi f_i / fs (wrapped to (-pi, pi]), so that
// when the frequency estimate f_i changes the basis keeps its phase and u_f stays continuous
// (eq. 18's omega_i k dt would jump by (omega_new - omega_old) k dt). In the notation of
// disturbance_effect_filter.h, u_f = Psi b(k) with
//   b(k) = [cos phi_1; sin phi_1; ...; cos phi_L; sin phi_L]   (nb = 2 L),
//   Psi  = [a_1 b_1 ... a_L b_L]                                (m x 2 L),
// and vec(Psi) is estimated by RLS from H(k) vec(Psi) = -eta(k) (eq. 17), eta(k) from the
// disturbance-free ARX (eq. 16). The regressor uses the basis values actually applied, so a
// frequency update needs no special handling in the regression.
//
// Frequencies: frequencies_hz gives the L starting values (e.g. the identified tones); with
// track on they are re-estimated from eta every tracker.update_interval_s (default 1 s, the
// paper's batch "once per second"; frequency_tracker.h). Empty frequencies_hz with track on
// and tones = L: the command is zero until the first estimate. The tracker runs also while the
// controller is frozen (it estimates, it does not adapt the coefficients).
//
// Frequency updates larger than reset_threshold_hz reset the RLS covariance (see the option).
//
// Fast ramps: between updates the frequency is held, so on a 40 Hz/s ramp the basis is up to
// 40 Hz off and the RLS cannot cancel; the paper's Fig. 8 degradation is reproduced, by design.
//
// Coefficients() order: vec(Psi) = [a_1 (m); b_1 (m); a_2; b_2; ...; a_L; b_L] (2 L m).
// Tracked(): the current frequency estimates f_1 .. f_L, Hz (names "f1_hz", ...).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "vibiso/control/adaptive/clear_box_controller.h"
#include "vibiso/control/adaptive/disturbance_effect_filter.h"
#include "vibiso/control/adaptive/frequency_tracker.h"
#include "vibiso/control/adaptive/rls.h"
#include "vibiso/control/controller.h"
#include "vibiso/core/fields.h"
#include "vibiso/ident/arx.h"

namespace vibiso {

struct SineCosineOptions {
  // Starting frequencies f_i, Hz, each in (0, fs / 2). Empty: tones must be >= 1 and track on.
  std::vector<double> frequencies_hz;
  int tones = 0;  // L when frequencies_hz is empty (ignored otherwise)
  // lambda_f = 0.999: a memory of ~1000 samples (0.5 s at 2 kHz); a constant tone converges in
  // a few hundred samples, and the 2 L m parameters fit with little misadjustment (uqp-120hz
  // reaches the noise floor within 0.1 dB). A shorter memory does not help on a ramp: there the
  // basis frequency itself is wrong. initial_covariance 0 = automatic (rls.h). No ridge: all
  // 2 L m parameters are excited by the L tones when m <= q (Bbar(e^{i w}) q x m has full
  // column rank).
  // automatic_gain 1e3: the prior's pull towards 0 (relative bias ~1 / (1e3 x rows seen))
  // is negligible after a few samples.
  RlsOptions rls{0.999, 0.0, 0.0, 1e3};
  bool track = true;                // re-estimate the frequencies from eta
  FrequencyTrackerOptions tracker;  // update_interval_s = 1.0 (the paper), window_s = 1.0
  // A frequency update moving some f_i by more than this (Hz) resets the RLS covariance to
  // its initial value (coefficients kept): the equations in memory were written for the old
  // basis, and forgetting alone would take ~1 / (1 - lambda) samples to drop them (the
  // residual then falls only as lambda^k). 0 = automatic: the change that turns the phase by
  // 0.1 rad over one memory, 0.1 fs (1 - lambda) / (2 pi) (0.03 Hz at 2 kHz, lambda 0.999),
  // well above the tone fit's error on a constant tone, so steady tones never reset. < 0 =
  // never.
  double reset_threshold_hz = 0.0;

  bool IsValid(double fs, std::string* why) const;  // messages prefixed "sincos."

  // The field list (core/fields.h): vibiso.ff attributes (group /clearbox/sincos, the RLS and
  // tracker fields at the same level), JSON. reset_threshold_hz keeps its default.
  template <typename Archive>
  void Serialize(Archive* a) {
    a->Visit("frequencies_hz", &frequencies_hz, {"Hz", "start frequencies", Above(0)});
    a->Visit("tones", &tones, {"", "L when frequencies_hz is empty", AtLeast(0)});
    a->Visit("track", &track, {"", "re-estimate the frequencies from eta"});
    rls.Serialize(a);
    tracker.Serialize(a);
  }
};

class ClearBoxSineCosine : public ClearBoxController {
 public:
  // The disturbance-free ARX (q outputs, m >= 1 inputs, order p), the sample rate fs (Hz; must
  // agree with the model's dt when that is set) and the options. Throws UsageError for bad
  // options or a model that does not fit fs.
  ClearBoxSineCosine(const ArxModel& disturbance_free, double fs, const SineCosineOptions& options);

  std::string method() const override { return "sincos"; }

  void Command(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> u) override;
  void Observe(const Eigen::Ref<const Eigen::VectorXd>& y,
               const Eigen::Ref<const Eigen::VectorXd>& u_applied) override;
  std::vector<std::string> TrackedNames() const override;
  void Tracked(Eigen::Ref<Eigen::VectorXd> out) const override;
  std::string Describe() const override;

  const std::vector<double>& frequencies_hz() const { return frequencies_hz_; }
  const Eigen::VectorXd& phases_rad() const { return phase_; }  // phi_i of the next Command
  const FrequencyTracker* tracker() const { return tracker_.get(); }

 private:
  // The checked tone count L first: the regression's size depends on it.
  ClearBoxSineCosine(const ArxModel& disturbance_free, double fs, const SineCosineOptions& options,
                     int tones);
  void SetFrequencies(const std::vector<double>& hz);

  SineCosineOptions options_;
  double fs_ = 0.0;
  int tones_ = 0;
  bool have_frequencies_ = false;
  int resets_ = 0;
  std::vector<double> frequencies_hz_;
  Eigen::VectorXd omega_, phase_;  // rad/sample, rad
  Eigen::VectorXd basis_;          // b(k) of the last Command
  std::unique_ptr<FrequencyTracker> tracker_;
};

}  // namespace vibiso
