#include "vibiso/scenario/scenario.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "vibiso/core/toml_text.h"

namespace vibiso {
namespace {

std::string Join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

std::string List(const std::vector<double>& v) {
  std::string s = "[";
  for (size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + FormatNumber(v[i]);
  return s + "]";
}

std::string ProfileText(const std::vector<ProfilePoint>& p) {
  std::string s = "[";
  for (size_t i = 0; i < p.size(); ++i) {
    s += (i ? ", [" : "[") + FormatNumber(p[i].t_s) + ", " + FormatNumber(p[i].f_hz) + "]";
  }
  return s + "]";
}

}  // namespace

std::vector<double> DefaultSensorNoiseRms(const PlantModel& model) {
  const auto& units = model.plant.output_units;
  std::vector<double> rms(units.size(), 0.0);
  for (size_t i = 0; i < units.size(); ++i) {
    if (model.name == "uqp") {
      rms[i] = 2e-6;  // V: geophone coil + low-noise preamp + 16-bit ADC, referred to the coil
    } else if (model.name == "naval-mount") {
      rms[i] = 1e-3;  // V at 10 V/(m/s^2): ICP accelerometer + conditioning, ~1e-4 m/s^2
    } else if (model.name == "sdof" || model.name == "two-mass") {
      if (units[i] == "m/s^2") rms[i] = 2e-6;  // 0.2 micro-g: microgravity servo accelerometer
      if (units[i] == "m") rms[i] = 1e-6;      // 1 um: gap (relative position) sensor
    } else if (model.name == "random-mimo") {
      rms[i] = 1e-3;  // V, generic
    }
  }
  return rms;
}

std::int64_t Scenario::samples() const {
  return std::max<std::int64_t>(1, std::llround(duration_s * plant.fs_hz));
}

std::string ScenarioToToml(const Scenario& s) {
  std::ostringstream o;
  o << "# vibiso scenario, resolved: every key explicit (schema: docs/scenarios.md)\n";
  o << "name = " << TomlQuote(s.name) << "\n";
  o << "summary = " << TomlQuote(s.summary) << "\n";
  o << "description = " << TomlQuote(s.description) << "\n";
  o << "duration_s = " << FormatNumber(s.duration_s) << "\n";
  o << "seed = " << s.seed << "\n";
  o << "settle_s = " << FormatNumber(s.settle_s) << "\n";

  o << "\n[plant]\nname = " << TomlQuote(s.plant.name)
    << "\nfs_hz = " << FormatNumber(s.plant.fs_hz) << "\n\n[plant.parameters]\n";
  for (const auto& [k, v] : s.plant.parameters) o << k << " = " << FormatNumber(v) << "\n";

  const auto& d = s.disturbance;
  o << "\n[disturbance]\nbias = " << List(d.bias) << "\n";
  if (d.tones.empty()) o << "tones = []\n";
  if (d.varying_tones.empty()) o << "varying_tones = []\n";
  if (d.harmonics.empty()) o << "harmonics = []\n";
  if (d.noise.empty()) o << "noise = []\n";
  for (const auto& t : d.tones) {
    o << "\n[[disturbance.tones]]\nfrequency_hz = " << FormatNumber(t.frequency_hz)
      << "\namplitude = " << FormatNumber(t.amplitude)
      << "\nphase_deg = " << FormatNumber(t.phase_deg) << "\nsource = " << t.source << "\n";
  }
  for (const auto& t : d.varying_tones) {
    o << "\n[[disturbance.varying_tones]]\nprofile = " << ProfileText(t.profile)
      << "\namplitude = " << FormatNumber(t.amplitude)
      << "\nphase_deg = " << FormatNumber(t.phase_deg) << "\nsource = " << t.source << "\n";
  }
  for (const auto& h : d.harmonics) {
    o << "\n[[disturbance.harmonics]]\n";
    if (h.profile.empty()) {
      o << "fundamental_hz = " << FormatNumber(h.fundamental_hz) << "\n";
    } else {
      o << "profile = " << ProfileText(h.profile) << "\n";
    }
    o << "amplitudes = " << List(h.amplitudes) << "\nphases_deg = " << List(h.phases_deg)
      << "\nsource = " << h.source << "\n";
  }
  for (const auto& n : d.noise) {
    o << "\n[[disturbance.noise]]\nrms = " << FormatNumber(n.rms)
      << "\nband_hz = " << List({n.band_lo_hz, n.band_hi_hz}) << "\nsource = " << n.source << "\n";
  }

  const auto& sd = s.sensor_disturbance;
  o << "\n[sensor_disturbance]\nbias = " << List(sd.bias) << "\n";
  if (sd.tones.empty()) o << "tones = []\n";
  for (const auto& t : sd.tones) {
    o << "\n[[sensor_disturbance.tones]]\nfrequency_hz = " << FormatNumber(t.frequency_hz)
      << "\namplitude = " << List(t.amplitude) << "\nphase_deg = " << List(t.phase_deg) << "\n";
  }

  o << "\n[sensor_noise]\nrms = " << List(s.sensor_noise.rms) << "\n";

  const auto& e = s.excitation;
  o << "\n[excitation]\ntype = " << TomlQuote(ToString(e.type)) << "\n";
  if (e.type != ExcitationType::kNone) {
    o << "actuators = [";
    for (size_t i = 0; i < e.actuators.size(); ++i) o << (i ? ", " : "") << e.actuators[i];
    o << "]\n";
  }
  switch (e.type) {
    case ExcitationType::kNone:
      break;
    case ExcitationType::kWhite:
      o << "rms = " << FormatNumber(e.rms) << "\n";
      break;
    case ExcitationType::kPrbs:
      o << "amplitude = " << FormatNumber(e.amplitude) << "\norder = " << e.prbs_order
        << "\nclock_divider = " << e.prbs_clock_divider << "\n";
      break;
    case ExcitationType::kMultisine:
      o << "rms = " << FormatNumber(e.rms) << "\nband_hz = " << List({e.band_lo_hz, e.band_hi_hz})
        << "\nperiod_samples = " << e.period_samples << "\n";
      break;
    case ExcitationType::kChirp:
      o << "amplitude = " << FormatNumber(e.amplitude)
        << "\nsweep = " << TomlQuote(ToString(e.sweep))
        << "\nband_hz = " << List({e.band_lo_hz, e.band_hi_hz})
        << "\nperiod_s = " << FormatNumber(e.period_s) << "\n";
      break;
  }

  const auto& r = s.reference;
  o << "\n[reference]\ntype = " << TomlQuote(ToString(r.type)) << "\n";
  if (r.type == ReferenceType::kTachometer) {
    o << "waveform = " << TomlQuote(ToString(r.waveform))
      << "\namplitude = " << FormatNumber(r.amplitude) << "\n";
    if (r.waveform == TachWaveform::kPulse) o << "duty = " << FormatNumber(r.duty) << "\n";
    o << "phase_deg = " << FormatNumber(r.phase_deg) << "\n";
    if (r.profile.empty()) {
      o << "frequency_hz = " << FormatNumber(r.frequency_hz) << "\n";
    } else {
      o << "profile = " << ProfileText(r.profile) << "\n";
    }
  }
  return o.str();
}

std::string DescribeScenario(const Scenario& s) {
  std::ostringstream o;
  o << "Scenario " << s.name;
  if (!s.summary.empty()) o << ": " << s.summary;
  o << ". Plant " << s.plant.name << " sampled at " << FormatNumber(s.plant.fs_hz)
    << " Hz (exact ZOH), " << FormatNumber(s.duration_s) << " s, seed " << s.seed << ".";
  if (!s.description.empty()) o << " " << s.description;
  const auto& d = s.disturbance;
  std::vector<std::string> parts;
  for (const auto& t : d.tones) {
    parts.push_back(FormatNumber(t.frequency_hz) + " Hz tone of amplitude " +
                    FormatNumber(t.amplitude) + " on source " + std::to_string(t.source));
  }
  for (const auto& t : d.varying_tones) {
    parts.push_back("varying tone of amplitude " + FormatNumber(t.amplitude) + " on source " +
                    std::to_string(t.source) + " following " + ProfileText(t.profile) + " [s, Hz]");
  }
  for (const auto& h : d.harmonics) {
    parts.push_back(
        std::to_string(h.amplitudes.size()) + " harmonics of " +
        (h.profile.empty() ? FormatNumber(h.fundamental_hz) + " Hz" : "a varying fundamental") +
        " (amplitudes " + List(h.amplitudes) + ") on source " + std::to_string(h.source));
  }
  for (const auto& n : d.noise) {
    parts.push_back("noise of RMS " + FormatNumber(n.rms) + " in [" + FormatNumber(n.band_lo_hz) +
                    ", " + FormatNumber(n.band_hi_hz) + "] Hz on source " +
                    std::to_string(n.source));
  }
  o << " Disturbance: " << (parts.empty() ? "none" : Join(parts)) << ".";
  if (!s.sensor_disturbance.tones.empty()) {
    o << " Plus " << s.sensor_disturbance.tones.size() << " tone(s) added at the sensors.";
  }
  o << " Sensor noise RMS " << List(s.sensor_noise.rms) << ".";
  const auto& e = s.excitation;
  o << " Excitation: " << ToString(e.type);
  switch (e.type) {
    case ExcitationType::kNone:
      break;
    case ExcitationType::kWhite:
      o << ", RMS " << FormatNumber(e.rms);
      break;
    case ExcitationType::kPrbs:
      o << " +/-" << FormatNumber(e.amplitude) << ", order " << e.prbs_order << ", "
        << e.prbs_clock_divider << " sample(s) per bit";
      break;
    case ExcitationType::kMultisine:
      o << ", RMS " << FormatNumber(e.rms) << " in [" << FormatNumber(e.band_lo_hz) << ", "
        << FormatNumber(e.band_hi_hz) << "] Hz, period " << e.period_samples << " samples";
      break;
    case ExcitationType::kChirp:
      o << " " << ToString(e.sweep) << ", amplitude " << FormatNumber(e.amplitude) << ", "
        << FormatNumber(e.band_lo_hz) << " to " << FormatNumber(e.band_hi_hz) << " Hz every "
        << FormatNumber(e.period_s) << " s";
      break;
  }
  if (e.type != ExcitationType::kNone) o << " on " << e.actuators.size() << " actuator(s)";
  o << ". Reference: " << ToString(s.reference.type) << ".";
  return o.str();
}

}  // namespace vibiso
