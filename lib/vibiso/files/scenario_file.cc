#include "vibiso/files/scenario_file.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <set>
#include <sstream>

#include "vibiso/core/error.h"
#include "vibiso/core/toml_text.h"
#include "vibiso/files/toml_tree.h"
#include "vibiso/plant/builtin.h"
#include "vibiso/scenario/builtin_scenarios.h"

namespace vibiso {
namespace {

using scenario_internal::Above;
using scenario_internal::AnyFinite;
using scenario_internal::AtLeast;
using scenario_internal::BelowNyquist;
using scenario_internal::Between;
using scenario_internal::FailAt;
using scenario_internal::Range;
using scenario_internal::TomlTableReader;

constexpr double kMaxDuration = 1e7;         // s
constexpr double kMaxSettle = 1e6;           // s
constexpr double kMaxSettleSamples = 1e8;    // a few minutes of simulation for the largest plant
constexpr double kMaxFs = 1e6;               // Hz
constexpr double kMaxOutputDoubles = 2.5e8;  // 2 GB of output arrays
constexpr std::int64_t kMaxMultisinePeriod = std::int64_t{1} << 22;
constexpr double kMaxMultisineWork = 2e9;  // lines x period samples to tabulate one period
constexpr std::int64_t kMaxSeed = std::numeric_limits<std::int64_t>::max();

struct PlantFacts {
  int m, q, d;
  double fs, nyquist, limit;
  std::string name, input_unit, output_unit;
  std::vector<std::string> source_units;
};

std::string SourceUnit(const PlantFacts& p, int source) {
  return source >= 1 && source <= p.d ? p.source_units[source - 1] : "";
}

int ReadSource(TomlTableReader& r, const PlantFacts& p) {
  if (p.d == 0 && r.Has("source"))
    r.Fail("source", "plant '" + p.name + "' has no disturbance sources");
  return static_cast<int>(r.Integer("source", 1, 1, std::max(p.d, 1)));
}

// The one unit of a channel set, or `mixed` when the channels differ.
std::string AllUnits(const std::vector<std::string>& units, const std::string& mixed) {
  std::set<std::string> u(units.begin(), units.end());
  return u.size() == 1 ? *u.begin() : mixed;
}

// The tables of array `path` (disturbance.tones or disturbance.varying_tones): each a source, its
// frequency key `frequency_key` (read by `read_frequency`), an amplitude in the source's unit and
// a phase in degrees.
template <typename Spec, typename ReadFrequency>
void ReadTones(const std::vector<const toml::table*>& tables, const std::string& path,
               const char* frequency_key, const std::string& doc, const PlantFacts& p,
               ReadFrequency read_frequency, std::vector<Spec>* out) {
  for (size_t i = 0; i < tables.size(); ++i) {
    TomlTableReader t(tables[i], path + "." + std::to_string(i), doc);
    for (const char* k : {frequency_key, "amplitude", "phase_deg", "source"}) t.Allow(k);
    Spec s;
    s.source = ReadSource(t, p);
    read_frequency(t, &s);
    s.amplitude = t.RequiredNumber("amplitude", AtLeast(0, SourceUnit(p, s.source)));
    s.phase_deg = t.Number("phase_deg", 0.0, AnyFinite("deg"));
    t.Finish();
    out->push_back(s);
  }
}

void ParseDisturbance(const toml::table* table, const std::string& doc, const PlantFacts& p,
                      DisturbanceSpec* out) {
  TomlTableReader r(table, "disturbance", doc);
  r.Allow("bias");
  const auto tones = r.Tables("tones");
  const auto varying = r.Tables("varying_tones");
  const auto harmonics = r.Tables("harmonics");
  const auto noise = r.Tables("noise");
  out->bias = r.Numbers("bias", static_cast<size_t>(p.d), std::vector<double>(p.d, 0.0),
                        AnyFinite(AllUnits(p.source_units, "source unit")));
  r.Finish();
  if (p.d == 0 && (!tones.empty() || !varying.empty() || !harmonics.empty() || !noise.empty())) {
    r.FailTable("plant '" + p.name +
                "' has no disturbance sources (Bw is empty); use "
                "[sensor_disturbance] to add a disturbance at the sensors");
  }
  const Range nyq = BelowNyquist(p.nyquist, "below fs/2");
  ReadTones<ToneSpec>(
      tones, "disturbance.tones", "frequency_hz", doc, p,
      [&nyq](TomlTableReader& t, ToneSpec* s) {
        s->frequency_hz = t.RequiredNumber("frequency_hz", nyq);
      },
      &out->tones);
  ReadTones<VaryingToneSpec>(
      varying, "disturbance.varying_tones", "profile", doc, p,
      [&nyq](TomlTableReader& t, VaryingToneSpec* s) { s->profile = t.Profile("profile", nyq); },
      &out->varying_tones);
  for (size_t i = 0; i < harmonics.size(); ++i) {
    TomlTableReader t(harmonics[i], "disturbance.harmonics." + std::to_string(i), doc);
    for (const char* k : {"fundamental_hz", "profile", "amplitudes", "phases_deg", "source"}) {
      t.Allow(k);
    }
    HarmonicsSpec s;
    s.source = ReadSource(t, p);
    double f_max = 0;
    if (t.Has("profile")) {
      if (t.Has("fundamental_hz"))
        t.Fail("fundamental_hz", "give fundamental_hz or profile, not both");
      t.Allow("fundamental_hz");
      s.profile = t.Profile("profile", nyq);
      f_max = FrequencyProfile(s.profile).MaxFrequency();
    } else {
      t.Allow("profile");
      s.fundamental_hz = t.RequiredNumber("fundamental_hz", nyq);
      f_max = s.fundamental_hz;
    }
    s.amplitudes = t.Numbers("amplitudes", 0, std::nullopt, AtLeast(0, SourceUnit(p, s.source)));
    if (s.amplitudes.empty()) t.Fail("amplitudes", "expected at least one harmonic amplitude");
    s.phases_deg = t.Numbers("phases_deg", s.amplitudes.size(),
                             std::vector<double>(s.amplitudes.size(), 0.0), AnyFinite("deg"));
    const double top = f_max * static_cast<double>(s.amplitudes.size());
    if (!(top < p.nyquist)) {
      t.Fail("amplitudes", "harmonic " + std::to_string(s.amplitudes.size()) + " reaches " +
                               FormatNumber(top) +
                               " Hz, not below fs/2 = " + FormatNumber(p.nyquist) + " Hz");
    }
    t.Finish();
    out->harmonics.push_back(s);
  }
  for (size_t i = 0; i < noise.size(); ++i) {
    TomlTableReader t(noise[i], "disturbance.noise." + std::to_string(i), doc);
    for (const char* k : {"rms", "band_hz", "source"}) t.Allow(k);
    NoiseSpec s;
    s.source = ReadSource(t, p);
    s.rms = t.RequiredNumber("rms", AtLeast(0, SourceUnit(p, s.source)));
    const auto band = t.Numbers("band_hz", 2, std::vector<double>{0.0, p.nyquist},
                                Between(0, p.nyquist, "Hz (0 .. fs/2)"));
    if (!(band[0] < band[1])) t.Fail("band_hz", "expected [lo, hi] with lo < hi");
    if (band[0] > 0 && band[0] < 1e-5 * p.fs) {
      // The high-pass's impulse response (and so its warm-up) lasts ~fs / lo samples.
      t.Fail("band_hz", "lo must be 0 (no high-pass) or at least fs/1e5 = " +
                            FormatNumber(1e-5 * p.fs) + " Hz");
    }
    s.band_lo_hz = band[0];
    s.band_hi_hz = band[1];
    t.Finish();
    out->noise.push_back(s);
  }
}

void ParseSensorDisturbance(const toml::table* table, const std::string& doc, const PlantFacts& p,
                            SensorDisturbanceSpec* out) {
  TomlTableReader r(table, "sensor_disturbance", doc);
  r.Allow("bias");
  const auto tones = r.Tables("tones");
  out->bias = r.Numbers("bias", static_cast<size_t>(p.q), std::vector<double>(p.q, 0.0),
                        AnyFinite(p.output_unit));
  r.Finish();
  for (size_t i = 0; i < tones.size(); ++i) {
    TomlTableReader t(tones[i], "sensor_disturbance.tones." + std::to_string(i), doc);
    SensorToneSpec s;
    s.frequency_hz = t.RequiredNumber("frequency_hz", BelowNyquist(p.nyquist, "below fs/2"));
    s.amplitude =
        t.Numbers("amplitude", static_cast<size_t>(p.q), std::nullopt, AtLeast(0, p.output_unit));
    s.phase_deg = t.Numbers("phase_deg", static_cast<size_t>(p.q), std::vector<double>(p.q, 0.0),
                            AnyFinite("deg"));
    t.Finish();
    out->tones.push_back(s);
  }
}

void ParseExcitation(const toml::table* table, const std::string& doc, const PlantFacts& p,
                     double duration_s, ExcitationSpec* out) {
  TomlTableReader r(table, "excitation", doc);
  const std::string type =
      r.Choice("type", "none", {"none", "white", "prbs", "multisine", "chirp"});
  FromString(type, &out->type);
  if (out->type == ExcitationType::kNone) {
    // Switching the excitation off keeps the other keys (ignored), so --set excitation.type=none
    // works on any scenario; a key no type knows is still an error.
    for (const char* k : {"actuators", "rms", "amplitude", "order", "clock_divider", "band_hz",
                          "period_samples", "sweep", "period_s"}) {
      r.Allow(k);
    }
    r.Finish();
    return;
  }
  r.SetNote(" for type = \"" + type + "\"");
  std::vector<std::int64_t> all(p.m);
  for (int j = 0; j < p.m; ++j) all[j] = j + 1;
  const auto acts = r.Integers("actuators", all, 1, p.m);
  if (acts.empty()) r.Fail("actuators", "expected at least one actuator (or type = \"none\")");
  for (size_t i = 0; i < acts.size(); ++i) {
    for (size_t j = 0; j < i; ++j) {
      if (acts[i] == acts[j])
        r.Fail("actuators", "actuator " + std::to_string(acts[i]) + " is listed twice");
    }
    out->actuators.push_back(static_cast<int>(acts[i]));
  }
  const std::string unit = p.input_unit;
  const Range band_range = Between(0, p.nyquist, "Hz (0 .. fs/2)");
  std::string level_key;
  switch (out->type) {
    case ExcitationType::kNone:
      break;
    case ExcitationType::kWhite:
      out->rms = r.RequiredNumber("rms", AtLeast(0, unit));
      level_key = "rms";
      break;
    case ExcitationType::kPrbs:
      out->amplitude = r.RequiredNumber("amplitude", AtLeast(0, unit));
      out->prbs_order = static_cast<int>(
          r.Integer("order", 10, MaximumLengthLfsr::kMinOrder, MaximumLengthLfsr::kMaxOrder));
      out->prbs_clock_divider = static_cast<int>(r.Integer("clock_divider", 1, 1, 1000000));
      level_key = "amplitude";
      break;
    case ExcitationType::kMultisine: {
      out->rms = r.RequiredNumber("rms", AtLeast(0, unit));
      const auto band = r.Numbers("band_hz", 2, std::vector<double>{0.0, p.nyquist}, band_range);
      if (!(band[0] < band[1])) r.Fail("band_hz", "expected [lo, hi] with lo < hi");
      out->band_lo_hz = band[0];
      out->band_hi_hz = band[1];
      out->period_samples = r.Integer(
          "period_samples", std::max<std::int64_t>(4, std::llround(p.fs)), 4, kMaxMultisinePeriod);
      const int e = static_cast<int>(out->actuators.size());
      const auto lines =
          MultisineLines(out->period_samples, p.fs, out->band_lo_hz, out->band_hi_hz, 1, 0);
      if (lines.size() < static_cast<size_t>(e)) {
        r.Fail("band_hz",
               "holds " + std::to_string(lines.size()) +
                   " DFT lines (resolution fs/N = " + FormatNumber(p.fs / out->period_samples) +
                   " Hz), fewer than the " + std::to_string(e) +
                   " excited actuators; widen the band or "
                   "lengthen period_samples");
      }
      if (static_cast<double>(lines.size()) * static_cast<double>(out->period_samples) / e >
          kMaxMultisineWork) {
        r.Fail("period_samples",
               "too many lines x samples to tabulate; shorten the period or "
               "narrow the band");
      }
      level_key = "rms";
      break;
    }
    case ExcitationType::kChirp: {
      out->amplitude = r.RequiredNumber("amplitude", AtLeast(0, unit));
      const std::string sweep = r.Choice("sweep", "linear", {"linear", "log"});
      FromString(sweep, &out->sweep);
      const auto band =
          r.Numbers("band_hz", 2, std::vector<double>{p.fs / 1000.0, 0.4 * p.fs}, band_range);
      if (!(band[0] < band[1])) r.Fail("band_hz", "expected [lo, hi] with lo < hi");
      if (out->sweep == ChirpSweep::kLog && !(band[0] > 0)) {
        r.Fail("band_hz", "a log sweep needs lo > 0");
      }
      out->band_lo_hz = band[0];
      out->band_hi_hz = band[1];
      out->period_s = r.Number("period_s", duration_s, Above(0, "s"));
      if (std::llround(out->period_s * p.fs) < 2) r.Fail("period_s", "is shorter than 2 samples");
      level_key = "amplitude";
      break;
    }
  }
  r.Finish();
  if (p.limit > 0) {
    const double peak = ExcitationPeak(*out, p.fs);
    if (peak > p.limit) {
      const std::string how = out->type == ExcitationType::kWhite ? " (4 x rms)" : "";
      r.Fail(level_key, "peak " + FormatNumber(peak) + " " + unit + how +
                            " exceeds the actuator limit " + FormatNumber(p.limit) + " " + unit +
                            " of plant '" + p.name + "'");
    }
  }
}

void ParseReference(const toml::table* table, const std::string& doc, const PlantFacts& p,
                    const DisturbanceSpec& dist, ReferenceSpec* out) {
  TomlTableReader r(table, "reference", doc);
  const std::string type = r.Choice("type", "none", {"none", "drive", "tachometer"});
  FromString(type, &out->type);
  if (out->type == ReferenceType::kNone) {
    for (const char* k :
         {"waveform", "amplitude", "duty", "phase_deg", "frequency_hz", "profile"}) {
      r.Allow(k);
    }
  } else {
    r.SetNote(" for type = \"" + type + "\"");
  }
  if (out->type == ReferenceType::kDrive && p.d == 0) {
    r.Fail("type", "plant '" + p.name + "' has no disturbance sources to record");
  }
  if (out->type == ReferenceType::kTachometer) {
    FromString(r.Choice("waveform", "pulse", {"pulse", "sine"}), &out->waveform);
    out->amplitude = r.Number("amplitude", 5.0, Above(0, "V"));
    if (out->waveform == TachWaveform::kPulse) {
      out->duty = r.Number("duty", 0.1, Range{0.0, 1.0, true, true, ""});
    }
    out->phase_deg = r.Number("phase_deg", 0.0, AnyFinite("deg"));
    const Range nyq = BelowNyquist(p.nyquist, "below fs/2");
    if (r.Has("profile")) {
      if (r.Has("frequency_hz")) r.Fail("frequency_hz", "give frequency_hz or profile, not both");
      r.Allow("frequency_hz");
      out->profile = r.Profile("profile", nyq);
    } else if (r.Has("frequency_hz")) {
      r.Allow("profile");
      out->frequency_hz = r.Number("frequency_hz", 0.0, nyq);
    } else {
      r.Allow("profile");
      r.Allow("frequency_hz");
      // Follow the disturbance's fundamental: the first harmonic series, else the first varying
      // tone, else the first tone.
      if (!dist.harmonics.empty()) {
        out->profile = dist.harmonics[0].profile;
        if (out->profile.empty()) out->frequency_hz = dist.harmonics[0].fundamental_hz;
      } else if (!dist.varying_tones.empty()) {
        out->profile = dist.varying_tones[0].profile;
      } else if (!dist.tones.empty()) {
        out->frequency_hz = dist.tones[0].frequency_hz;
      } else {
        r.FailTable(
            "a tachometer needs frequency_hz or profile (the disturbance has no tone, "
            "varying tone or harmonic series to follow)");
      }
    }
  }
  r.Finish();
}

PlantModel BuildPlant(const std::string& name, const toml::node* name_node,
                      const toml::table* params_table, const ParamMap& params,
                      const std::string& doc) {
  try {
    return MakeBuiltinPlant(name, params);
  } catch (const Error& e) {
    // Point at the parameter the message names, else at the plant name.
    const toml::node* at = name_node;
    std::string key = "plant.name";
    if (params_table != nullptr) {
      const std::string what = e.what();
      for (const bool quoted : {true, false}) {
        for (const auto& [k, v] : *params_table) {
          const std::string name(k.str());
          if (what.find(quoted ? "'" + name + "'" : name) != std::string::npos) {
            at = &v;
            key = "plant.parameters." + name;
            break;
          }
        }
        if (key != "plant.name") break;
      }
    }
    FailAt(at, doc, key + ": " + e.what());
  }
}

}  // namespace

Scenario ResolveScenario(const std::string& toml_text, const std::string& origin,
                         const std::vector<ScenarioOverride>& overrides,
                         const std::string& default_name) {
  toml::table root = scenario_internal::ParseToml(toml_text, origin);
  for (const auto& o : overrides) scenario_internal::ApplyOverride(root, o);

  Scenario s;
  TomlTableReader top(&root, "", origin);
  s.name = top.String("name", default_name);
  s.summary = top.String("summary", "");
  s.description = top.String("description", "");
  s.duration_s = top.Number("duration_s", 10.0, Range{0.0, kMaxDuration, true, false, "s"});
  s.seed = static_cast<std::uint64_t>(top.Integer("seed", 1, 0, kMaxSeed));
  s.settle_s = top.Number("settle_s", 0.0, Between(0.0, kMaxSettle, "s"));
  const toml::table* plant_t = top.Table("plant");
  const toml::table* dist_t = top.Table("disturbance");
  const toml::table* sdist_t = top.Table("sensor_disturbance");
  const toml::table* noise_t = top.Table("sensor_noise");
  const toml::table* exc_t = top.Table("excitation");
  const toml::table* ref_t = top.Table("reference");
  // Stage tables of a study file, read by their stages (stages/identify_stage.h).
  top.Allow("identify");
  top.Finish();
  if (s.name.empty()) top.FailTable("missing required key 'name' (a short identifier)");
  if (s.summary.find('\n') != std::string::npos) top.Fail("summary", "must be one line");
  if (plant_t == nullptr) top.FailTable("missing required table [plant] (with name = \"...\")");

  // Plant: built first, because defaults and ranges below depend on it.
  TomlTableReader pr(plant_t, "plant", origin);
  s.plant.name = pr.String("name", "");
  const toml::table* params_t = pr.Table("parameters");
  ParamMap params;
  if (params_t != nullptr) {
    TomlTableReader par(params_t, "plant.parameters", origin);
    for (const auto& [k, v] : *params_t) {
      par.Allow(k.str());
      params[std::string(k.str())] = par.Number(k.str(), 0.0, AnyFinite(""));
    }
  }
  if (s.plant.name.empty()) pr.FailTable("missing required key 'name' (a built-in plant)");
  const PlantModel model = BuildPlant(s.plant.name, pr.Node("name"), params_t, params, origin);
  s.plant.fs_hz = pr.Number("fs_hz", model.default_fs, Range{0.0, kMaxFs, true, false, "Hz"});
  pr.Finish();
  s.plant.parameters = model.parameters;

  PlantFacts p;
  p.name = s.plant.name;
  p.m = static_cast<int>(model.plant.inputs());
  p.q = static_cast<int>(model.plant.outputs());
  p.d = static_cast<int>(model.Bw.cols());
  p.fs = s.plant.fs_hz;
  p.nyquist = p.fs / 2.0;
  p.limit = model.actuator_limit;
  p.input_unit = AllUnits(model.plant.input_units, "actuator unit");
  p.output_unit = AllUnits(model.plant.output_units, "output unit");
  p.source_units = model.disturbance_units;
  p.source_units.resize(p.d);

  const std::int64_t n = std::llround(s.duration_s * p.fs);
  if (n < 1) {
    top.Fail("duration_s", FormatNumber(s.duration_s) +
                               " s is less than one sample at fs = " + FormatNumber(p.fs) + " Hz");
  }

  if (static_cast<double>(std::llround(s.settle_s * p.fs)) > kMaxSettleSamples) {
    top.Fail("settle_s", FormatNumber(s.settle_s) + " s at " + FormatNumber(p.fs) +
                             " Hz is more than 1e8 samples to settle; shorten it");
  }

  ParseDisturbance(dist_t, origin, p, &s.disturbance);
  ParseSensorDisturbance(sdist_t, origin, p, &s.sensor_disturbance);
  {
    TomlTableReader r(noise_t, "sensor_noise", origin);
    s.sensor_noise.rms = r.Numbers("rms", static_cast<size_t>(p.q), DefaultSensorNoiseRms(model),
                                   AtLeast(0, p.output_unit));
    r.Finish();
  }
  ParseExcitation(exc_t, origin, p, s.duration_s, &s.excitation);
  ParseReference(ref_t, origin, p, s.disturbance, &s.reference);

  const int r = s.reference.type == ReferenceType::kNone    ? 0
                : s.reference.type == ReferenceType::kDrive ? p.d
                                                            : 1;
  const double doubles = static_cast<double>(n) * (p.m + 3.0 * p.q + r);
  if (doubles > kMaxOutputDoubles) {
    top.Fail("duration_s", FormatNumber(s.duration_s) + " s at " + FormatNumber(p.fs) +
                               " Hz needs " + FormatNumber(std::ceil(doubles * 8 / 1e9)) +
                               " GB of output arrays (limit 2 GB); simulate a shorter record");
  }
  s.log_values_per_sample = static_cast<int>(p.m + 3 * p.q + r);
  return s;
}

Scenario ResolveBuiltinScenario(const std::string& name,
                                const std::vector<ScenarioOverride>& overrides) {
  return ResolveScenario(BuiltinScenarioText(name), "builtin:" + name, overrides, name);
}

std::vector<BuiltinScenarioInfo> ListBuiltinScenarios() {
  std::vector<BuiltinScenarioInfo> out;
  for (const auto& name : BuiltinScenarioNames()) {
    const Scenario s = ResolveBuiltinScenario(name);
    out.push_back({s.name, s.plant.name, s.plant.fs_hz, s.duration_s, s.summary});
  }
  return out;
}

}  // namespace vibiso
