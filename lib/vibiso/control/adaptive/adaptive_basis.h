// Clear-box adaptive basis feedforward (Agrawal & Chen 2004, sec. 3.2.3, eqs. 16, 17, 19, 20).
//
//   u_f(k) = sum_{i=1..N} Psi_i eta(k - Delta_i),   Psi_i m x q,   N >= 2 f + 1          (19)
//
// The basis is the disturbance effect itself (eta(k), q-vector, eq. 16, from the
// disturbance-free ARX), delayed by Delta_i samples: it holds the disturbance's exact frequency
// content at every instant, so no frequency estimate is needed and a varying frequency shows
// at once. In the notation of disturbance_effect_filter.h, u_f = Psi b(k) with
//   b(k) = [eta(k - Delta_1); ...; eta(k - Delta_N)]   (nb = N q),
//   Psi  = [Psi_1 ... Psi_N]                            (m x N q),
// and vec(Psi) (N q m parameters) is estimated by RLS from H(k) vec(Psi) = -eta(k) (eq. 17).
// Psi(z) = sum Psi_i z^-Delta_i is an N-tap sparse MIMO FIR from eta to u; with RLS memory T it
// fits -Bbar(e^{iw})^-1 on the frequencies eta held during T, which is why it follows a ramp:
// the fit need not be redone when the frequency moves, only refined.
//
// Delays: given (checked by CheckBasisDelays, basis_delays.h; a failing set is a UsageError
// naming the guideline and the pair) or generated: N = count (0 = 2 f + 1, f = frequencies)
// by GenerateBasisDelays with band_hz / offset.
//
// eta before the filter holds p samples of history (the record's start) is not used: the basis
// sees zeros there, and adaptation starts once H(k) is built from exact eta only (2 p +
// Delta_N samples after the start; 25 ms for the UQP defaults).
//
// Coefficients() order: vec(Psi) = [vec(Psi_1); vec(Psi_2); ...; vec(Psi_N)], each Psi_i
// column-major (entry (r, c), actuator r from sensor c, at (i - 1) m q + c m + r), N q m in all.
#pragma once

#include <string>
#include <vector>

#include "vibiso/control/adaptive/basis_delays.h"
#include "vibiso/control/adaptive/clear_box_controller.h"
#include "vibiso/control/adaptive/disturbance_effect_filter.h"
#include "vibiso/control/adaptive/rls.h"
#include "vibiso/control/controller.h"
#include "vibiso/core/fields.h"
#include "vibiso/ident/arx.h"

namespace vibiso {

struct AdaptiveBasisOptions {
  // Delta_1 .. Delta_N, samples; empty = generated from count/frequencies/band_hz/offset.
  std::vector<int> delays;
  int count = 0;        // N; 0 = DefaultBasisCount(frequencies) = 2 f + 1
  int frequencies = 1;  // f, the number of disturbance frequencies expected (>= 0)
  // Generation (basis_delays.h): the band centre for the spacing, Hz (0 = unit spacing), and
  // the shortest delay. Unit spacing, Delta = 1, 2, 4 for N = 3, is the default: the shortest
  // delays keep the basis closest to the present eta, which matters on a ramp (a delay of D
  // samples turns by D dw when the frequency moves by dw).
  double band_hz = 0.0;
  int offset = 1;
  // lambda_f = 0.995: a memory of ~200 samples (0.1 s at 2 kHz, in which a 40 Hz/s ramp moves
  // 4 Hz), so that Psi follows the ramp; a longer memory fits a Psi that is already stale (on
  // uqp-varying the ramp residual is 9e-6 V at 0.999, 7e-6 V at 0.995) and the price, the
  // misadjustment of the N q m parameters, is ~5 % of the noise power at a constant tone.
  // initial_covariance 0 = automatic (rls.h). ridge 1e-5: with one tone most directions of
  // vec(Psi) are excited only by the sensor noise in eta; the ridge keeps P bounded (below
  // 1e5 P_0) when even that is missing (a noise-free simulation) and slowly pulls unused
  // coefficients, which only amplify the noise, towards 0. Larger ridges slow the tracking:
  // new frequencies excite new directions, whose P the ridge caps (1e-3 doubles the ramp
  // residual on uqp-varying).
  RlsOptions rls{0.995, 0.0, 1e-5};

  bool IsValid(std::string* why) const;  // messages prefixed "basis."

  // The field list (core/fields.h): vibiso.ff attributes (group /clearbox/basis, the RLS fields
  // at the same level), JSON.
  template <typename Archive>
  void Serialize(Archive* a) {
    a->Visit("delays", &delays, {"samples", "basis delays, eq. (19)", AtLeast(1)});
    a->Visit("count", &count, {"", "N; 0 = 2 f + 1", AtLeast(0)});
    a->Visit("frequencies", &frequencies, {"", "f, disturbance frequencies expected", AtLeast(0)});
    a->Visit("band_hz", &band_hz, {"Hz", "delay spacing band; 0 = unit spacing", AtLeast(0)});
    a->Visit("offset", &offset, {"samples", "shortest delay, eq. (20a)", AtLeast(1)});
    rls.Serialize(a);
  }
};

class ClearBoxAdaptiveBasis : public ClearBoxController {
 public:
  // The disturbance-free ARX (q outputs, m >= 1 inputs, order p), fs (Hz; must agree with the
  // model's dt when set) and the options. Throws UsageError for bad options, naming the eq. (20)
  // guideline and pair for bad delays.
  ClearBoxAdaptiveBasis(const ArxModel& disturbance_free, double fs,
                        const AdaptiveBasisOptions& options);

  std::string method() const override { return "basis"; }

  void Command(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> u) override;
  void Observe(const Eigen::Ref<const Eigen::VectorXd>& y,
               const Eigen::Ref<const Eigen::VectorXd>& u_applied) override;
  std::string Describe() const override;

  const std::vector<int>& delays() const { return delays_; }

 private:
  // The checked (or generated) delays first: the regression's size depends on them.
  ClearBoxAdaptiveBasis(const ArxModel& disturbance_free, const AdaptiveBasisOptions& options,
                        std::vector<int> delays);

  AdaptiveBasisOptions options_;
  std::vector<int> delays_;
  bool generated_ = false;
  Eigen::Index q_ = 0, max_delay_ = 0;
  // Doubled ring buffer (q x 2 D, D = max delay): columns head .. head + D - 1 hold
  // eta(k), eta(k-1), ... after the Observe of sample k.
  Eigen::MatrixXd eta_hist_;
  Eigen::Index head_ = 0;
  long valid_etas_ = 0;  // exact etas stored so far
  Eigen::VectorXd basis_, zero_eta_;
};

}  // namespace vibiso
