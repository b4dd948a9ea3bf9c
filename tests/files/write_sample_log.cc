// Test-only helper: writes a small, deterministic simulated log through vibiso's LogWriter, so
// the CLI and h5py tests have a file made by the real writer.
//
//   write_sample_log OUT.h5 [--output-only] [--compression N] [--blocks]
//
// Contents (all exact, so tests/files/read_log_h5py.py can check them):
//   fs = 500 Hz, N = 1237 samples
//   u: 2 channels "drive_x" [V], "drive_y" [V]        u(k, j) = sin(2 pi 7 (j+1) k / fs)
//   y: 3 channels "acc_1".."acc_3" [m/s^2]            y(k, i) = 0.5 (i+1) cos(2 pi 11 k / fs) + k
//   1e-3 x: 1 channel  "tacho" [1]                         x(k, 0) = (k mod 50) / 50 truth:
//   disturbance = y (same names/units), no sensor noise, plant with 2 states provenance:
//   command_line "write_sample_log ...", options "answer = 42\n", one input
//   (--output-only: u has 0 columns, no x, plant omitted)
#include <Eigen/Core>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include "vibiso/core/error.h"
#include "vibiso/files/log_file.h"

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: write_sample_log OUT.h5 [--output-only] [--compression N]\n");
    return 2;
  }
  const std::string out = argv[1];
  bool output_only = false;
  vibiso::LogWriteOptions options;
  options.chunk_rows = 256;
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--output-only") {
      output_only = true;
    } else if (a == "--compression" && i + 1 < argc) {
      options.compression = std::atoi(argv[++i]);
    } else {
      std::fprintf(stderr, "write_sample_log: unknown argument %s\n", a.c_str());
      return 2;
    }
  }
  constexpr double kFs = 500.0;
  constexpr int kN = 1237;
  const double pi = std::acos(-1.0);
  vibiso::Log log;
  const int m = output_only ? 0 : 2;
  log.u.fs = log.y.fs = kFs;
  log.u.data.resize(kN, m);
  log.y.data.resize(kN, 3);
  for (int k = 0; k < kN; ++k) {
    for (int j = 0; j < m; ++j) log.u.data(k, j) = std::sin(2 * pi * 7 * (j + 1) * k / kFs);
    for (int i = 0; i < 3; ++i) {
      log.y.data(k, i) = 0.5 * (i + 1) * std::cos(2 * pi * 11 * k / kFs) + k * 1e-3;
    }
  }
  if (!output_only) {
    log.u.names = {"drive_x", "drive_y"};
    log.u.units = {"V", "V"};
  }
  log.y.names = {"acc_1", "acc_2", "acc_3"};
  log.y.units = {"m/s^2", "m/s^2", "m/s^2"};
  if (!output_only) {
    vibiso::Signals x;
    x.fs = kFs;
    x.data.resize(kN, 1);
    for (int k = 0; k < kN; ++k) x.data(k, 0) = (k % 50) / 50.0;
    x.names = {"tacho"};
    x.units = {"1"};
    log.x = x;
  }
  vibiso::LogTruth truth;
  truth.disturbance = log.y;
  truth.scenario = "[scenario]\nname = \"sample\"\n";
  truth.description = "Sample log for the vibiso test suite.";
  if (!output_only) {
    vibiso::StateSpace p;
    p.A.resize(2, 2);
    p.A << 0.9, 0.1, -0.1, 0.8;
    p.B.resize(2, 2);
    p.B << 1, 0, 0.5, 2;
    p.C.resize(3, 2);
    p.C << 1, 0, 0, 1, 1, 1;
    p.D = Eigen::MatrixXd::Zero(3, 2);
    p.D(2, 1) = 0.25;
    p.dt = 1.0 / kFs;
    p.input_names = log.u.names;
    p.input_units = log.u.units;
    p.output_names = log.y.names;
    p.output_units = log.y.units;
    p.state_names = {"q1", "q2"};
    truth.plant = p;
  }
  log.truth = truth;
  log.provenance.command_line = "write_sample_log " + out;
  log.provenance.options = "answer = 42\n";
  log.provenance.inputs = {{"inputs/run1.csv", std::string(64, 'a')}};
  try {
    vibiso::WriteLog(log, out, options);
  } catch (const vibiso::Error& e) {
    std::fprintf(stderr, "write_sample_log: %s\n", e.what());
    return vibiso::ExitCode(e.kind());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "write_sample_log: internal error: %s\n", e.what());
    return 1;
  }
  return 0;
}
