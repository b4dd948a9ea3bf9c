// Frequency-domain clear box in batch mode (Agrawal & Chen 2004, sec. 3.3): phase-cancellation
// repetitive control (eqs. 24-34) with optional partial cancellation under limited authority
// (eqs. 35-40), on the FeedforwardController interface.
//
// The command is a sum of f tones at the controlled frequencies, phase-continuous in absolute
// time (sample k = 0 is the start of the run):
//   u(k) = sum_i Re(U_i e^{i w_i k}),   w_i = 2 pi f_i / fs,   U_i (m) complex
// A repetition is settle + batch samples: the first `settle` after an update are not measured
// (the plant's transient), the next `batch` are. At the end of repetition j the error phasors
// Y_i (q) of the measured window come from a TonePhasorEstimator (FFT bins when the window
// holds whole periods, else the joint fit at the exact frequencies; dsp/tone_phasor.h). Then,
// per frequency, with the model response G_i (q x m) and L_i = LearningGain(G_i):
//   D_i = Y_i - G_i U_i                   the uncontrolled disturbance, estimated
//   Y_d,i = beta_i D_i                    the desired residual (beta_i = 0: cancel fully)
//   U_i <- U_i + L_i (Y_d,i - Y_i)        eq. (24), E = Y_d - Y (eq. 25)
// With an exact model the residual then converges to beta_i D_i at the rate of
// AnalyseIteration(G_i, L_i) (control/batch/learning_gain.h).
//
// Allocation (limited authority u_max, m):
//   kNone   beta = 0 for every frequency (the command is not limited here; the replay's
//           saturation clips it).
//   kYesNo  beta from AllocateYesNo, recomputed every repetition from the current estimates
//           d_i = |D_i| (element-wise), c_i = |G_i^+ D_i|.
//   kQp     beta from AllocateByQp on the same problem.
// The allocation starts after `allocation_start` repetitions (the estimates of D need one
// measured repetition): with kYesNo / kQp, U is held (not updated) until then. D_i uses the
// commanded U_i (constant over the repetition); a command clipped by the replay's limits biases
// it, which is what the allocation is there to avoid (Describe counts the clipped samples).
// kNone: last_allocation() has alpha = 1, beta = 0, solver "none" and worst_case_command = C 1,
// the amplitude full cancellation needs (compare with the actuators' limits).
//
// Allocation of memory: Command and Observe allocate nothing, except once per repetition with
// kYesNo / kQp, where AllocateYesNo / AllocateByQp (NLopt) and their result allocate; the
// phasor estimate and the learning update use workspace made at construction.
//
// Freeze(true): repetitions are still measured (residual_<f>hz, repetitions_done), U is not
// changed.
//
// Coefficients() order: for frequency i = 1..f, actuator a = 1..m: Re U_i(a), Im U_i(a)
// (2 f m). Tracked(): "repetition", then per frequency "alpha_<f>hz" (fraction cancelled) and
// "residual_<f>hz" (|Y_i|_2, sensor unit, last measured repetition), <f> as ShortNumber(f_i)
// ("alpha_60hz", "residual_52.3hz").
#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "vibiso/control/batch/learning_gain.h"
#include "vibiso/control/batch/partial_cancellation.h"
#include "vibiso/control/controller.h"
#include "vibiso/core/fields.h"
#include "vibiso/dsp/tone_phasor.h"

namespace vibiso {

enum class CancellationAllocationRule { kNone, kYesNo, kQp };
std::string ToString(CancellationAllocationRule rule);  // "none", "yesno", "qp"
template <>
struct EnumCount<CancellationAllocationRule> : std::integral_constant<int, 3> {};
CancellationAllocationRule CancellationAllocationRuleFromString(const std::string& name,
                                                                const std::string& what);

struct FrequencyDomainClearBoxOptions {
  std::vector<double> frequencies_hz;  // f controlled frequencies, each in (0, fs / 2), distinct
  // Measured samples per repetition, >= 2 f + 1. 0 = automatic: WholePeriodWindow in
  // [ceil(min_batch_s fs), ceil(max_batch_s fs)], else ceil(min_batch_s fs) (non-synchronous).
  int batch = 0;
  double min_batch_s = 0.1;
  double max_batch_s = 2.0;
  // Unmeasured samples after each update, >= 0. -1 = automatic: batch / 2. The measured window
  // must see the plant's steady state: settle should exceed the plant's settling time (the FIR
  // length - 1 for an FIR plant), else the decay departs from the prediction.
  int settle = -1;
  LearningGainOptions learning;
  CancellationAllocationRule allocation = CancellationAllocationRule::kNone;
  Eigen::VectorXd u_max;     // m, > 0, actuator unit; needed for kYesNo / kQp
  int allocation_start = 1;  // >= 1: the first update that allocates (1 = the first update)
  QpOptions qp;

  bool IsValid(double fs, Eigen::Index m, std::string* why) const;  // messages "fdcb.<option>"

  // The field list (core/fields.h): vibiso.ff attributes (group /fdcb, the learning law's fields
  // at the same level), JSON. u_max (per actuator, in its unit) is written beside them.
  template <typename Archive>
  void Serialize(Archive* a) {
    a->Visit("frequencies_hz", &frequencies_hz, {"Hz", "controlled frequencies", Above(0)});
    a->Visit("batch", &batch, {"samples", "repetition length; 0 = automatic", AtLeast(0)});
    a->Visit("settle", &settle,
             {"samples", "settling before each batch; -1 = batch / 2", AtLeast(-1)});
    a->Visit("min_batch_s", &min_batch_s, {"s", "shortest automatic batch", Above(0)});
    a->Visit("max_batch_s", &max_batch_s, {"s", "longest automatic batch", Above(0)});
    learning.Serialize(a);
    a->Visit("allocation", &allocation, {"", "none, yesno or qp"});
    a->Visit("allocation_start", &allocation_start,
             {"", "first update that allocates", AtLeast(1)});
    a->Visit("qp_tolerance", &qp.tolerance, {"", "NLopt relative tolerance", Fraction()});
    a->Visit("qp_max_evaluations", &qp.max_evaluations, {"", "NLopt maxeval", AtLeast(1)});
  }
};

class FrequencyDomainClearBox : public FeedforwardController {
 public:
  // plant_response[i]: the model's G at frequencies_hz[i], q x m (all the same shape). Resolves
  // batch / settle and forms every L_i. Throws UsageError for bad options or shapes,
  // NumericalError when a learning matrix cannot be formed (learning_gain.h).
  FrequencyDomainClearBox(const std::vector<Eigen::MatrixXcd>& plant_response, double fs,
                          const FrequencyDomainClearBoxOptions& options);
  ~FrequencyDomainClearBox() override;

  std::string method() const override { return "fdcb"; }
  Eigen::Index actuators() const override;
  Eigen::Index sensors() const override;
  Eigen::Index references() const override { return 0; }
  void Command(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> u) override;
  void Observe(const Eigen::Ref<const Eigen::VectorXd>& y,
               const Eigen::Ref<const Eigen::VectorXd>& u_applied) override;
  void Freeze(bool frozen) override { frozen_ = frozen; }
  Eigen::Index CoefficientCount() const override;
  void Coefficients(Eigen::Ref<Eigen::VectorXd> out) const override;
  std::vector<std::string> TrackedNames() const override;
  void Tracked(Eigen::Ref<Eigen::VectorXd> out) const override;
  bool Healthy(std::string* why) const override;
  std::string Describe() const override;
  Eigen::Index RepetitionSamples() const override;

  // Resolved values and the design analysis.
  int batch() const;
  int settle() const;
  bool synchronous() const;                                        // the FFT-bin path
  const std::vector<Eigen::MatrixXcd>& learning_matrices() const;  // L_i
  const std::vector<IterationAnalysis>& predicted() const;         // AnalyseIteration(G_i, L_i)
  int repetitions_done() const;  // measured windows processed (Observe's or Update's)
  // Set the control phasors (f x m) directly, e.g. to start from a previous run's; UsageError
  // for another shape.
  void SetPhasors(const Eigen::Ref<const Eigen::MatrixXcd>& U);
  const Eigen::MatrixXcd& phasors() const;  // f x m, row i = U_i^T
  const CancellationAllocation& last_allocation() const;

  // One repetition's update from a measured window (batch x q, its first sample's absolute
  // index k0): what Observe does at a repetition's end, public for the benchmark and tests.
  // Counts a repetition; respects Freeze. UsageError for a window of another shape.
  void Update(const Eigen::Ref<const Eigen::MatrixXd>& window, long long k0);

 private:
  struct State;
  std::unique_ptr<State> s_;
  bool frozen_ = false;
};

}  // namespace vibiso
