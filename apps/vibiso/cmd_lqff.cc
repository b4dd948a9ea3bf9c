// vibiso lqff: LQR feedback + optimal preview feedforward for microgravity isolation
// (Hampton et al. 1992).
//   vibiso lqff --plant-model sdof|sdof-relative|sdof-accel|two-mass-accel|two-mass-loadcell
//               [--w11 ..] [--w22 ..] [--w3 ..] [--rho ..] [--derivatives R] [--discrete]
//               [--fs HZ | --log LOG.h5] -o DESIGN.h5
//   vibiso lqff --table1 [-o table.csv]
// Binds flags to LqffRequest and calls RunLqff (lib/vibiso/stages/lqff_stage.h).
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "cli.h"
#include "vibiso/core/error.h"
#include "vibiso/core/option_values.h"
#include "vibiso/plant/hampton_lq.h"
#include "vibiso/stages/lqff_stage.h"

namespace vibiso::cli {
namespace {

struct LqffFlags {
  LqffRequest request;
  std::string bode;
  std::vector<std::string> params;
  CLI::Option *o_w1, *o_bode;
};

void Run(LqffFlags& f, const GlobalFlags& g) {
  LqffRequest& q = f.request;
  if (f.o_bode->count() > 0) {
    const auto [lo, hi] = ParseRange(f.bode, "--bode", "LO:HI in Hz", false);
    q.bode_lo_hz = *lo;
    q.bode_hi_hz = *hi;
  }
  for (const std::string& p : f.params) {
    const size_t eq = p.find('=');
    if (eq == std::string::npos || eq == 0) {
      throw UsageError("--param: expected NAME=VALUE, got '" + p + "'");
    }
    try {
      size_t used = 0;
      const double v = std::stod(p.substr(eq + 1), &used);
      if (used != p.size() - eq - 1) throw std::invalid_argument("trailing");
      q.parameters[p.substr(0, eq)] = v;
    } catch (const std::exception&) {
      throw UsageError("--param " + p + ": expected a number after '='");
    }
  }
  if (q.table1) {
    q.table1_csv = q.output;
    q.output.clear();
  }
  q.command_line = g.command_line;
  const LqffSummary s = RunLqff(q);
  PrintSummary(s, g, s.output);
}

}  // namespace

void RegisterLqff(CLI::App& app, GlobalFlags& flags) {
  const auto [sub, f] = AddSubcommand<LqffFlags>(
      app, flags, "lqff",
      "LQR + optimal preview feedforward for microgravity isolation (Hampton et al. 1992): "
      "design file out, or --table1",
      &Run);
  const LqffRequest defaults;
  std::string models;
  for (const std::string& m : HamptonLqModelNames()) models += (models.empty() ? "" : ",") + m;
  sub->add_option("--plant-model", f->request.model,
                  "sdof (eq. 3, absolute states), sdof-relative, sdof-accel (eqs. 5-8, "
                  "acceleration weighting), two-mass-accel (eqs. 9-10) or two-mass-loadcell "
                  "(eq. 11)")
      ->type_name("{" + models + "}")
      ->capture_default_str();
  AddDeprecatedName<std::string>(sub, "--model", "--plant-model",
                                 [f = f](const std::string& v) { f->request.model = v; });
  AddList(sub, "--param", f->params,
          "Model parameter override NAME=VALUE in SI units (repeatable; docs/plants.md "
          "lists the names)",
          List::kRepeated)
      ->type_name("NAME=VALUE");
  AddOptional(sub, "--w11", f->request.w11, "State weight on the first state (per m^2)")
      ->default_str("the model's");
  AddOptional(sub, "--w22", f->request.w22, "State weight on the second state (per (m/s)^2)")
      ->default_str("the model's");
  AddOptional(sub, "--w3", f->request.w3, "Control weight W3 (> 0)")->default_str("the model's");
  AddOptional(sub, "--rho", f->request.rho,
              "Acceleration weight rho_1 of eq. 7 (sdof-accel, two-mass models)")
      ->default_str("the model's");
  f->o_w1 =
      AddList(sub, "--w1", f->request.w1_diagonal,
              "The whole diagonal of W1, comma-separated (one entry per state)", List::kCommas)
          ->type_name("W,...");
  sub->add_flag("--paper-units", f->request.paper_units,
                "Weights are per ft^2 and (ft/s)^2, as in the paper's Table I");
  sub->add_option("--derivatives", f->request.derivatives,
                  "Feedforward terms on f, f', ..., f^(R) of eq. 35 (0: eq. 41)")
      ->capture_default_str();
  sub->add_flag("--discrete", f->request.discrete,
                "Design for the sample rate: DARE on the zero-order-hold model (Q = W1 dt, "
                "R = W3 dt) and the discrete preview gain");
  sub->add_flag("--feedback-only", f->request.feedback_only,
                "Run the LQR feedback alone in the digital controller (for comparison)");
  AddOptional(sub, "--fs", f->request.fs, "Sample rate of the digital controller, Hz")
      ->default_str("the log's, else " + DefaultNumber(kLqffDefaultFs));
  sub->add_option("--log", f->request.log,
                  "A log to take the rate, the sensor names and the sensor noise from")
      ->type_name("FILE");
  AddOptional(sub, "--sensor-noise", f->request.sensor_noise,
              "Sensor noise RMS for the state predictor")
      ->default_str("the log's truth, else " + DefaultNumber(kLqffDefaultSensorNoise));
  sub->add_option("--process-noise", f->request.process_noise,
                  "RMS of what the measured disturbance w misses, in w's unit")
      ->default_str(DefaultNumber(defaults.process_noise));
  sub->add_option("--input-noise", f->request.input_noise,
                  "RMS of the actuator's input uncertainty for the predictor")
      ->default_str(DefaultNumber(defaults.input_noise));
  f->o_bode = sub->add_option("--bode", f->bode,
                              "Frequency range of the transmissibility curves, LO:HI in Hz")
                  ->type_name("LO:HI")
                  ->default_str(DefaultNumber(defaults.bode_lo_hz) + ":" +
                                DefaultNumber(defaults.bode_hi_hz));
  sub->add_option("--bode-points", f->request.bode_points, "Points of those curves")
      ->capture_default_str();
  sub->add_flag("--table1", f->request.table1,
                "Reproduce Table I of the paper beside its printed values (-o writes a CSV)");
  sub->add_option("-o,--output", f->request.output, "Design file to write (HDF5)")
      ->type_name("FILE");
  AddQuietAndJson(sub, flags, "No informational messages on stderr");
  SetExamples(sub, {"vibiso lqff --plant-model sdof-accel --log log.h5 --discrete -o design.h5",
                    "vibiso lqff --table1 -o table1.csv"});
}

}  // namespace vibiso::cli
