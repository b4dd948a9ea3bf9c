#include "vibiso/files/replay_file.h"

#include "vibiso/files/atomic_output.h"
#include "vibiso/files/field_hdf5.h"
#include "vibiso/files/hdf5_util.h"
#include "vibiso/files/schemas.h"

namespace vibiso {
namespace {

void WriteSeries(const h5::Location& where, const std::string& name,
                 const Eigen::Ref<const Eigen::MatrixXd>& data,
                 const std::vector<std::string>& names, const std::vector<std::string>& units,
                 double fs, const std::string& description) {
  h5::MatrixLayout layout;
  layout.chunked = true;
  layout.chunk_rows = 8192;
  h5::SetSeriesAttributes(where.WriteMatrix(name, data, layout), names, units, fs, description);
}

}  // namespace

namespace {

// /repetitions and /directions (docs/hdf5-schema.md section 5).
void WriteRepetitions(const h5::File& f, const RepetitionMetrics& r,
                      const std::vector<DirectionDecay>& dirs) {
  h5::Group g = f.CreateGroup("repetitions");
  g.SetString("description",
              "per repetition r (samples [r R, (r + 1) R)): error RMS, uncontrolled RMS and the "
              "amplitude |Y_i| (2-norm over sensors) of each controlled tone");
  g.SetInt("repetition_samples", r.repetition_samples);
  g.SetDouble("sample_rate_hz", r.fs);
  g.SetInt("repetitions_to_20db", r.repetitions_to_20db);
  g.WriteVector("time_s", r.time_s).SetString("units", "s");
  g.WriteVector("error_rms", r.error_rms);
  g.WriteVector("uncontrolled_rms", r.uncontrolled_rms);
  Eigen::VectorXd freqs = Eigen::Map<const Eigen::VectorXd>(
      r.frequencies_hz.data(), static_cast<Eigen::Index>(r.frequencies_hz.size()));
  g.WriteVector("frequencies_hz", freqs).SetString("units", "Hz");
  g.WriteMatrix("tone_residual", r.tone_residual);
  g.WriteMatrix("tone_uncontrolled", r.tone_uncontrolled);
  g.WriteVector("final_tone_attenuation_db", r.final_tone_attenuation_db).SetString("units", "dB");
  if (dirs.empty()) return;
  h5::Group d = f.CreateGroup("directions");
  d.SetString("description",
              "per predicted frequency k (group <k>): |c_i| per repetition along the predicted "
              "directions (c = coordinates E, /prediction of the feedforward file), and the "
              "predicted and measured contraction per repetition");
  for (size_t k = 0; k < dirs.size(); ++k) {
    const DirectionDecay& x = dirs[k];
    h5::Group h = d.CreateGroup(std::to_string(k));
    h.SetDouble("frequency_hz", x.frequency_hz);
    h.WriteMatrix("magnitude", x.magnitude);
    h.WriteVector("predicted_contraction", x.predicted_contraction);
    h.WriteVector("measured_contraction", x.measured_contraction);
    h.WriteVector("predicted_repetitions_to_20db", x.predicted_repetitions_to_20db);
    h.WriteVector("measured_repetitions_to_20db", x.measured_repetitions_to_20db);
    h.WriteVector("observed_repetitions_to_20db", x.observed_repetitions_to_20db);
    if (x.plant_eigenvalues.size() > 0) h.WriteVector("plant_eigenvalues", x.plant_eigenvalues);
  }
}

// /actuator_limits: the saturation and rate limits the replay applied, one per actuator (0 =
// none), so a reader needs neither the notes nor the command line to know them.
void WriteActuatorLimits(const h5::File& f, const ReplaySummary& s, const FeedforwardDesign& d) {
  const auto m = static_cast<Eigen::Index>(d.actuator_names.size());
  auto per_actuator = [m](const Eigen::VectorXd& v) {
    return v.size() == m ? v : Eigen::VectorXd::Zero(m).eval();
  };
  h5::Group g = f.CreateGroup("actuator_limits");
  g.SetString("description",
              "limits the replay applied, one per actuator (column order of /u); 0 = none");
  g.SetStrings("channel_names", d.actuator_names);
  g.WriteVector("saturation", per_actuator(s.saturation)).SetStrings("units", d.actuator_units);
  std::vector<std::string> rate_units;
  for (const auto& u : d.actuator_units) rate_units.push_back(u + "/s");
  g.WriteVector("rate", per_actuator(s.rate_limit)).SetStrings("units", rate_units);
}

}  // namespace

void WriteReplayFile(const ReplayRecord& r, const std::string& path, const Provenance& provenance,
                     const std::vector<std::string>& protect) {
  const Log& log = *r.log;
  const ClosedLoopResult& loop = *r.loop;
  const ReplaySummary& s = *r.summary;
  const FeedforwardDesign& d = *r.design;
  AtomicOutput out(path, protect);
  {
    h5::File f(out.temp_path(), h5::File::Mode::kCreate, path);
    h5::WriteHeader(f, kReplaySchema.name, kReplaySchema.version, provenance);
    f.SetString("method", s.method);
    f.SetString("plant", s.plant_source);
    f.SetString("status", s.status);
    f.SetString("divergence", s.divergence);
    f.SetDouble("diverged_at_s", s.status == "diverged" ? s.diverged_at_s : -1.0);
    f.SetString("controller", s.controller);
    f.SetStrings("notes", s.notes);
    f.SetDouble("sample_rate_hz", s.fs);
    f.SetInt("n_samples", s.samples);

    WriteSeries(f, "y", loop.y, log.y.names, log.y.units, s.fs,
                "controlled sensors: plant response to u plus the uncontrolled record");
    WriteSeries(f, "u", loop.u, d.actuator_names, d.actuator_units, s.fs,
                "actuator commands as applied (after saturation and rate limits)");
    WriteSeries(f, "u_command", loop.u_command, d.actuator_names, d.actuator_units, s.fs,
                "actuator commands as the controller asked for them");
    WriteSeries(f, "uncontrolled", *r.uncontrolled, log.y.names, log.y.units, s.fs,
                log.truth ? "sensors without control: truth.disturbance + truth.sensor_noise"
                          : "sensors without control: y - G u_log with the identified G");
    if (d.method() == FeedforwardMethod::kMeLms && log.x) {
      WriteSeries(f, "x", log.x->data, log.x->names, log.x->units, s.fs,
                  "reference the controller filtered");
    }

    {
      h5::Group l = f.CreateGroup("loop");
      l.SetString("description",
                  "options of the closed loop (attributes; units in docs/hdf5-schema.md)");
      h5::WriteFields(l, s.loop_options);
    }
    {
      h5::Group c = f.CreateGroup("controller");
      c.SetString("method", s.method);
      c.SetString(
          "description",
          "snapshots of the adapted coefficients (order: see docs/hdf5-schema.md, section 5) "
          "and tracked quantities; row s holds the state after sample round(time_s fs)");
      c.WriteVector("time_s", loop.snapshot_time_s);
      c.WriteMatrix("coefficients", loop.coefficients, {true, false, 1024, 0});
      h5::Dataset tr = c.WriteMatrix("tracked", loop.tracked);
      tr.SetStrings("channel_names", loop.tracked_names);
    }
    {
      h5::Group m = f.CreateGroup("metrics");
      // The whole summary, as `vibiso replay --json` prints it, so that a reader of the file
      // (the report, a user's script) has the method, status, notes and repetitions with it.
      m.SetString("json",
                  s.ToJson().dump(-1, ' ', false, nlohmann::json::error_handler_t::replace));
      h5::WriteFields(m, s.metrics_options);
      m.SetString("description",
                  "attenuation metrics (docs/algorithms.md, 'Attenuation metrics'); json holds the "
                  "whole report with the keys of `vibiso replay --json`");
      const Eigen::Index block = std::max<Eigen::Index>(
          1, static_cast<Eigen::Index>(std::llround(s.metrics.envelope_block_s * s.fs)));
      const Eigen::VectorXd before = PowerEnvelope(*r.uncontrolled, block);
      const Eigen::VectorXd after = PowerEnvelope(loop.y, block);
      Eigen::VectorXd t(before.size());
      for (Eigen::Index b = 0; b < t.size(); ++b)
        t(b) = (static_cast<double>(b) + 0.5) * block / s.fs;
      m.WriteVector("envelope_time_s", t);
      m.WriteVector("envelope_before", before);
      m.WriteVector("envelope_after", after);
      const std::string unit = log.y.units.empty() ? "" : log.y.units[0];
      m.SetString("envelope_unit", unit + "^2");
      Eigen::VectorXd att(static_cast<Eigen::Index>(s.metrics.steady.sensors.size()));
      for (Eigen::Index i = 0; i < att.size(); ++i) {
        att(i) = s.metrics.steady.sensors[static_cast<size_t>(i)].attenuation_db;
      }
      m.WriteVector("steady_attenuation_db", att);
    }
    WriteActuatorLimits(f, s, d);
    if (s.repetitions) WriteRepetitions(f, *s.repetitions, s.directions);
    f.Close();
  }
  out.Commit();
}

}  // namespace vibiso
