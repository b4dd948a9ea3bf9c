#include "vibiso/replay/metrics.h"

#include <Eigen/Core>
#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdio>
#include <limits>
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "vibiso/core/checks.h"
#include "vibiso/core/error.h"
#include "vibiso/core/format.h"
#include "vibiso/core/signals.h"
#include "vibiso/dsp/band_limit.h"

namespace vibiso {
namespace {

using Eigen::Index;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// Envelope levels are floored at this fraction of the before mean square (-120 dB): far below
// any measurable residual, yet keeps an exact cancellation finite in dB.
constexpr double kLevelFloorRelative = 1e-12;
// The automatic PSD segment keeps at least this many Welch averages in the window.
constexpr Index kMinAverages = 8;
constexpr Index kMinSegment = 16;
// Order of the band's Butterworth edges (dsp/band_limit.h): -0.5 dB at 1.2 LO, -96 dB at LO/2.
constexpr int kBandOrder = 8;
// Fewer neighbourhood bins than this make the median floor meaningless.
constexpr Index kMinFloorBins = 4;

std::string Num(double v) { return ShortNumber(v, 6); }

nlohmann::json J(double v) {
  if (!std::isfinite(v)) return nullptr;
  return v;
}

void CheckFinite(const Eigen::Ref<const Eigen::MatrixXd>& x, const std::string& what) {
  if (const auto e = FirstNonFinite(x)) {
    throw InputError("attenuation metrics: " + what + " column " + std::to_string(e->col + 1) +
                     " has a non-finite value at sample " + std::to_string(e->row));
  }
}

void CheckNames(std::vector<std::string>* names, std::vector<std::string>* units, Index count,
                const std::string& prefix, const std::string& what) {
  if (names->empty()) *names = NumberedNames(prefix, static_cast<int>(count));
  if (static_cast<Index>(names->size()) != count) {
    throw InputError("attenuation metrics: " + what + "_names has " +
                     std::to_string(names->size()) + " entries, expected " + std::to_string(count) +
                     " (one per column)");
  }
  std::set<std::string> seen;
  for (const std::string& n : *names) {
    if (n.empty() || !seen.insert(n).second) {
      throw InputError("attenuation metrics: " + what + "_names: name \"" + n +
                       "\" is empty or repeated");
    }
  }
  if (units->empty()) units->assign(static_cast<std::size_t>(count), "");
  if (static_cast<Index>(units->size()) != count) {
    throw InputError("attenuation metrics: " + what + "_units has " +
                     std::to_string(units->size()) + " entries, expected " + std::to_string(count));
  }
}

void CheckOptions(const AttenuationOptions& o) {
  if (!(o.convergence_margin_db > 0.0) || !std::isfinite(o.convergence_margin_db)) {
    throw UsageError("convergence_margin_db must be > 0 dB, got " + Num(o.convergence_margin_db));
  }
  if (!(o.envelope_block_s > 0.0) || !std::isfinite(o.envelope_block_s)) {
    throw UsageError("envelope_block_s must be > 0 s, got " + Num(o.envelope_block_s));
  }
  if (!(o.final_fraction > 0.0 && o.final_fraction < 1.0)) {
    throw UsageError("final_fraction must be in (0, 1), got " + Num(o.final_fraction));
  }
  if (!(o.min_steady_start_fraction >= 0.0 && o.min_steady_start_fraction < 1.0)) {
    throw UsageError("min_steady_start_fraction must be in [0, 1), got " +
                     Num(o.min_steady_start_fraction));
  }
  if (!(o.psd_bin_hz > 0.0) || !std::isfinite(o.psd_bin_hz)) {
    throw UsageError("psd_bin_hz must be > 0 Hz, got " + Num(o.psd_bin_hz));
  }
  if (o.floor_search_bins < 1) {
    throw UsageError("floor_search_bins must be >= 1, got " + std::to_string(o.floor_search_bins));
  }
  std::set<std::string> seen;
  for (const MetricsWindow& w : o.windows) {
    if (w.name.empty() || w.name == "steady" || !seen.insert(w.name).second) {
      throw UsageError("windows: name \"" + w.name +
                       "\" is empty, repeated or the reserved \"steady\"");
    }
  }
}

// [begin, end) samples of [start_s, end_s) after checking it lies in the record.
std::pair<Index, Index> WindowSamples(double start_s, double end_s, double fs, Index n,
                                      const std::string& start_option,
                                      const std::string& end_option) {
  const double duration = static_cast<double>(n) / fs;
  // Rounding slack of the record end, as SampleAtTime tolerates.
  const double slack = 1e-9 / fs;
  if (!(start_s >= 0.0 && start_s < duration)) {
    throw UsageError(start_option + " = " + Num(start_s) + " s lies outside the record [0, " +
                     Num(duration) + ") s");
  }
  if (!(end_s > start_s && end_s <= duration + slack)) {
    throw UsageError(end_option + " = " + Num(end_s) + " s must be after " + start_option + " = " +
                     Num(start_s) + " s and within the record (<= " + Num(duration) + " s)");
  }
  const Index begin = SampleAtTime(start_s, fs);
  const Index end = std::min(n, SampleAtTime(end_s, fs));
  if (end <= begin) {
    throw UsageError(start_option + " .. " + end_option + " = [" + Num(start_s) + ", " +
                     Num(end_s) + ") s holds no sample at fs = " + Num(fs) + " Hz");
  }
  return {begin, end};
}

// Segment length of the tone PSD for a window of n samples (see AttenuationOptions).
Index PsdSegment(const AttenuationOptions& o, double fs, Index n, const std::string& window) {
  const WelchOptions& w = o.welch;
  if (w.segment_length != 0) {
    if (w.segment_length < 2 || w.segment_length > n) {
      throw UsageError("welch.segment_length = " + std::to_string(w.segment_length) +
                       " must be in [2, " + std::to_string(n) + "], the samples of window \"" +
                       window + "\"");
    }
    return w.segment_length;
  }
  auto averages = [&](Index L) -> Index {
    if (L > n) return 0;
    return 1 + (n - L) / w.SegmentStepFor(L);
  };
  Index L = kMinSegment;
  while (fs / static_cast<double>(L) > o.psd_bin_hz) L *= 2;
  while (L > kMinSegment && averages(L) < kMinAverages) L /= 2;
  if (averages(L) < kMinAverages) {
    throw InputError("attenuation metrics: window \"" + window + "\" has " + std::to_string(n) +
                     " samples, too few for the tone PSD (" + std::to_string(kMinAverages) +
                     " Welch averages of " + std::to_string(kMinSegment) +
                     " samples); lengthen it or set welch.segment_length");
  }
  return L;
}

// The auto spectra (bins x channels) of a spectral matrix.
Eigen::MatrixXd AutoSpectra(const CrossSpectra& s) {
  const Index bins = s.frequency_hz.size();
  const Index c = bins > 0 ? s.matrix[0].rows() : 0;
  Eigen::MatrixXd out(bins, c);
  for (Index j = 0; j < bins; ++j) {
    out.row(j) = s.matrix[static_cast<std::size_t>(j)].diagonal().real().transpose();
  }
  return out;
}

double Median(std::vector<double>* v) {
  assert(!v->empty());
  const std::size_t mid = v->size() / 2;
  std::nth_element(v->begin(), v->begin() + static_cast<std::ptrdiff_t>(mid), v->end());
  const double upper = (*v)[mid];
  if (v->size() % 2 == 1) return upper;
  const double lower = *std::max_element(v->begin(), v->begin() + static_cast<std::ptrdiff_t>(mid));
  return 0.5 * (lower + upper);
}

void FillLevels(SensorLevels* s, double ms_before, double ms_after, double ms_noise) {
  s->before_rms = std::sqrt(ms_before);
  s->after_rms = std::sqrt(ms_after);
  s->attenuation_db = PowerRatioDb(ms_before, ms_after);
  s->noise_rms = std::sqrt(ms_noise);  // NaN stays NaN
  s->residual_over_noise_db = PowerRatioDb(ms_after, ms_noise);
}

void FillLine(LineLevels* l, double before, double after, double floor) {
  l->before_line_rms = std::sqrt(before);
  l->after_line_rms = std::sqrt(after);
  l->floor_line_rms = std::sqrt(floor);
  l->tone_reduction_db = PowerRatioDb(before, after);
  l->after_over_floor_db = PowerRatioDb(after, floor);
}

struct Data {
  // In the band: the broadband figures.
  const Eigen::Ref<const Eigen::MatrixXd>& before;
  const Eigen::Ref<const Eigen::MatrixXd>& after;
  const Eigen::Ref<const Eigen::MatrixXd>& noise;  // empty = no record
  // The whole record: the tone figures.
  const Eigen::Ref<const Eigen::MatrixXd>& tone_before;
  const Eigen::Ref<const Eigen::MatrixXd>& tone_after;
  const Eigen::Ref<const Eigen::MatrixXd>& tone_noise;
  const AttenuationInputs& inputs;  // names resolved
};

WindowMetrics Window(const Data& d, const AttenuationOptions& o, const std::string& name,
                     Index begin, Index end) {
  const double fs = d.inputs.fs;
  const Index q = d.before.cols();
  const Index n = end - begin;
  const bool has_noise = d.noise.size() != 0;
  WindowMetrics w;
  w.name = name;
  w.start_s = static_cast<double>(begin) / fs;
  w.end_s = static_cast<double>(end) / fs;
  w.samples = n;

  const Eigen::VectorXd ms_before = WindowMeanSquare(d.before, begin, end);
  const Eigen::VectorXd ms_after = WindowMeanSquare(d.after, begin, end);
  Eigen::VectorXd ms_noise = Eigen::VectorXd::Constant(q, kNaN);
  if (has_noise) {
    ms_noise = WindowMeanSquare(d.noise, begin, end);
  } else if (d.inputs.noise_rms.size() == q) {
    ms_noise = d.inputs.noise_rms.array().square();
  }
  w.sensors.resize(static_cast<std::size_t>(q));
  for (Index s = 0; s < q; ++s) {
    SensorLevels& l = w.sensors[static_cast<std::size_t>(s)];
    l.name = d.inputs.sensor_names[static_cast<std::size_t>(s)];
    l.unit = d.inputs.sensor_units[static_cast<std::size_t>(s)];
    FillLevels(&l, ms_before(s), ms_after(s), ms_noise(s));
  }
  w.overall.name = "overall";
  std::set<std::string> units(d.inputs.sensor_units.begin(), d.inputs.sensor_units.end());
  w.overall.unit = units.size() == 1 ? *units.begin() : "mixed";
  FillLevels(&w.overall, ms_before.sum(), ms_after.sum(), ms_noise.sum());

  if (d.inputs.tone_hz.empty()) return w;

  WelchOptions welch = o.welch;
  welch.segment_length = PsdSegment(o, fs, n, name);
  const CrossSpectra sb = WelchCrossSpectra(d.tone_before.middleRows(begin, n), fs, welch);
  const CrossSpectra sa = WelchCrossSpectra(d.tone_after.middleRows(begin, n), fs, welch);
  const Index bins = sb.frequency_hz.size();
  const double df = fs / static_cast<double>(sb.segment_length);
  const Eigen::MatrixXd pb = AutoSpectra(sb);
  const Eigen::MatrixXd pa = AutoSpectra(sa);
  Eigen::MatrixXd pn;
  if (has_noise) {
    pn = AutoSpectra(WelchCrossSpectra(d.tone_noise.middleRows(begin, n), fs, welch));
  }

  w.psd_segment_length = sb.segment_length;
  w.psd_segments = sb.segments;
  w.psd_bin_hz = df;
  w.floor_source = has_noise ? "noise record" : "median of after PSD";
  const int h = MainLobeHalfWidthBins(welch.window);

  // Bins inside any tone's lobe, excluded from every median floor.
  std::vector<char> in_lobe(static_cast<std::size_t>(bins), 0);
  std::vector<std::pair<Index, Index>> lobes;
  for (double f : d.inputs.tone_hz) {
    lobes.push_back(LobeBins(f, df, h, bins));
    for (Index j = lobes.back().first; j < lobes.back().second; ++j) {
      in_lobe[static_cast<std::size_t>(j)] = 1;
    }
  }
  std::vector<double> scratch;
  for (std::size_t t = 0; t < d.inputs.tone_hz.size(); ++t) {
    const double f = d.inputs.tone_hz[t];
    const auto [j0, j1] = lobes[t];
    ToneMetrics tm;
    tm.frequency_hz = f;
    tm.bins = static_cast<int>(j1 - j0);
    for (std::size_t u = 0; u < lobes.size(); ++u) {
      if (u != t && lobes[u].first < j1 && j0 < lobes[u].second) tm.lobe_overlaps_other = true;
    }
    // Floor search neighbourhood: h < |j - f/df| <= h + floor_search_bins, no DC or Nyquist bin.
    const double centre = f / df;
    const Index n0 =
        std::max<Index>(1, static_cast<Index>(std::ceil(centre - h - o.floor_search_bins)));
    const Index n1 =
        std::min<Index>(bins - 2, static_cast<Index>(std::floor(centre + h + o.floor_search_bins)));
    tm.sensors.resize(static_cast<std::size_t>(q));
    double sum_b = 0.0, sum_a = 0.0, sum_f = 0.0;
    for (Index s = 0; s < q; ++s) {
      const double lb = pb.col(s).segment(j0, j1 - j0).sum() * df;
      const double la = pa.col(s).segment(j0, j1 - j0).sum() * df;
      double lf = kNaN;
      if (has_noise) {
        lf = pn.col(s).segment(j0, j1 - j0).sum() * df;
      } else {
        scratch.clear();
        for (Index j = n0; j <= n1; ++j) {
          if (!in_lobe[static_cast<std::size_t>(j)]) scratch.push_back(pa(j, s));
        }
        if (static_cast<Index>(scratch.size()) >= kMinFloorBins) {
          lf = Median(&scratch) * static_cast<double>(j1 - j0) * df;
        }
      }
      FillLine(&tm.sensors[static_cast<std::size_t>(s)], lb, la, lf);
      sum_b += lb;
      sum_a += la;
      sum_f += lf;
    }
    FillLine(&tm.overall, sum_b, sum_a, sum_f);
    w.tones.push_back(std::move(tm));
  }
  return w;
}

nlohmann::json LevelsJson(const SensorLevels& s) {
  return {{"unit", s.unit},
          {"before_rms", J(s.before_rms)},
          {"after_rms", J(s.after_rms)},
          {"attenuation_db", J(s.attenuation_db)},
          {"noise_rms", J(s.noise_rms)},
          {"residual_over_noise_db", J(s.residual_over_noise_db)}};
}

nlohmann::json LineJson(const LineLevels& l) {
  return {{"before_line_rms", J(l.before_line_rms)},
          {"after_line_rms", J(l.after_line_rms)},
          {"floor_line_rms", J(l.floor_line_rms)},
          {"tone_reduction_db", J(l.tone_reduction_db)},
          {"after_over_floor_db", J(l.after_over_floor_db)}};
}

// The metrics of one window; the steady window's are also the top level of the report.
void WindowJson(const WindowMetrics& w, nlohmann::json* out) {
  nlohmann::json& j = *out;
  j["start_s"] = w.start_s;
  j["end_s"] = w.end_s;
  j["samples"] = w.samples;
  nlohmann::json overall = LevelsJson(w.overall);
  for (auto it = overall.begin(); it != overall.end(); ++it) j[it.key()] = it.value();
  nlohmann::json sensors = nlohmann::json::object();
  for (const SensorLevels& s : w.sensors) sensors[s.name] = LevelsJson(s);
  j["sensors"] = sensors;
  nlohmann::json tones = nlohmann::json::array();
  for (const ToneMetrics& t : w.tones) {
    nlohmann::json tj = LineJson(t.overall);
    tj["frequency_hz"] = t.frequency_hz;
    tj["bins"] = t.bins;
    tj["lobe_overlaps_other"] = t.lobe_overlaps_other;
    nlohmann::json per = nlohmann::json::object();
    for (std::size_t s = 0; s < t.sensors.size(); ++s)
      per[w.sensors[s].name] = LineJson(t.sensors[s]);
    tj["sensors"] = per;
    tones.push_back(tj);
  }
  j["tones"] = tones;
  if (!w.tones.empty()) {
    j["psd"] = {{"segment_length", w.psd_segment_length},
                {"segments", w.psd_segments},
                {"bin_hz", w.psd_bin_hz},
                {"floor_source", w.floor_source}};
  }
}

std::string Fixed(double v, int decimals) {
  if (!std::isfinite(v)) return std::isnan(v) ? "-" : (v > 0 ? "inf" : "-inf");
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

std::string Sci(double v) {
  if (!std::isfinite(v)) return "-";
  return ShortNumber(v, 4);
}

std::string Pad(const std::string& s, std::size_t width, bool right = false) {
  if (s.size() >= width) return s + " ";
  const std::string fill(width - s.size(), ' ');
  return (right ? fill + s : s + fill) + " ";
}

}  // namespace

Eigen::VectorXd PowerEnvelope(const Eigen::Ref<const Eigen::MatrixXd>& x, Index block) {
  assert(block >= 1);
  const Index count = x.rows() / block;
  Eigen::VectorXd p(count);
  for (Index b = 0; b < count; ++b) {
    p(b) = x.middleRows(b * block, block).squaredNorm() / static_cast<double>(block);
  }
  return p;
}

double ConvergenceTime(const Eigen::Ref<const Eigen::VectorXd>& envelope, double block_s,
                       double final_level, double margin_db, double floor) {
  const Index count = envelope.size();
  if (count == 0 || !(final_level > 0.0)) return kNaN;
  Eigen::VectorXd db(count);
  for (Index b = 0; b < count; ++b) {
    db(b) = PowerRatioDb(std::max(envelope(b), floor), final_level);
  }
  Index last_out = -1;
  for (Index b = count - 1; b >= 0; --b) {
    if (std::abs(db(b)) > margin_db) {
      last_out = b;
      break;
    }
  }
  if (last_out < 0) return 0.0;
  if (last_out == count - 1) return kNaN;
  // Crossing of the band edge between the centres of blocks last_out and last_out + 1.
  const double edge = db(last_out) > 0 ? margin_db : -margin_db;
  const double frac = (db(last_out) - edge) / (db(last_out) - db(last_out + 1));
  return (static_cast<double>(last_out) + 0.5 + frac) * block_s;
}

Eigen::VectorXd WindowMeanSquare(const Eigen::Ref<const Eigen::MatrixXd>& x, Index begin,
                                 Index end) {
  assert(0 <= begin && begin < end && end <= x.rows());
  return x.middleRows(begin, end - begin).colwise().squaredNorm().transpose() /
         static_cast<double>(end - begin);
}

double PowerRatioDb(double num, double den) { return 10.0 * std::log10(num / den); }

int MainLobeHalfWidthBins(WindowKind kind) {
  switch (kind) {
    case WindowKind::kRectangular:
      return 1;
    case WindowKind::kHann:
    case WindowKind::kHamming:
      return 2;
    case WindowKind::kBlackmanHarris:
      return 4;
  }
  return 2;
}

std::pair<Index, Index> LobeBins(double f_hz, double df, int half_width, Index bins) {
  const double centre = f_hz / df;
  // Tolerate rounding so that an on-bin tone's lobe edges (zeros of the window) are included.
  const double eps = 1e-9;
  Index lo = static_cast<Index>(std::ceil(centre - half_width - eps));
  Index hi = static_cast<Index>(std::floor(centre + half_width + eps)) + 1;
  lo = std::clamp<Index>(lo, 0, bins);
  hi = std::clamp<Index>(hi, lo, bins);
  return {lo, hi};
}

Index SampleAtTime(double t_s, double fs) { return static_cast<Index>(std::ceil(t_s * fs - 1e-9)); }

AttenuationReport ComputeAttenuation(const Eigen::Ref<const Eigen::MatrixXd>& before,
                                     const Eigen::Ref<const Eigen::MatrixXd>& after,
                                     const Eigen::Ref<const Eigen::MatrixXd>& u,
                                     const AttenuationInputs& inputs_in,
                                     const AttenuationOptions& options,
                                     const Eigen::Ref<const Eigen::MatrixXd>& noise) {
  CheckOptions(options);
  AttenuationInputs inputs = inputs_in;
  const double fs = inputs.fs;
  if (!(fs > 0.0) || !std::isfinite(fs)) {
    throw InputError("attenuation metrics: sample rate fs must be > 0 Hz, got " + Num(fs));
  }
  const Index n = before.rows();
  const Index q = before.cols();
  const Index m = u.cols();
  if (n == 0 || q == 0) {
    throw InputError("attenuation metrics: before (uncontrolled sensors) is empty (" +
                     std::to_string(n) + " x " + std::to_string(q) + ")");
  }
  if (after.rows() != n || after.cols() != q) {
    throw InputError("attenuation metrics: after (controlled sensors) is " + ShapeText(after) +
                     ", expected " + ShapeText(before) + " like before");
  }
  if (noise.size() != 0 && (noise.rows() != n || noise.cols() != q)) {
    throw InputError("attenuation metrics: noise is " + ShapeText(noise) + ", expected " +
                     ShapeText(before) + " like before (or empty)");
  }
  if (u.rows() != n && !(m == 0)) {
    throw InputError("attenuation metrics: u (actuators) has " + std::to_string(u.rows()) +
                     " samples, expected " + std::to_string(n) + " like before");
  }
  CheckFinite(before, "before");
  CheckFinite(after, "after");
  CheckFinite(noise, "noise");
  CheckFinite(u, "u");
  CheckNames(&inputs.sensor_names, &inputs.sensor_units, q, "y", "sensor");
  CheckNames(&inputs.actuator_names, &inputs.actuator_units, m, "u", "actuator");
  if (inputs.saturated_fraction.size() != 0 && inputs.saturated_fraction.size() != m) {
    throw InputError("attenuation metrics: saturated_fraction has " +
                     std::to_string(inputs.saturated_fraction.size()) + " entries, expected " +
                     std::to_string(m) + " (one per actuator)");
  }
  if (inputs.noise_rms.size() != 0 &&
      (inputs.noise_rms.size() != q || !(inputs.noise_rms.array() >= 0.0).all())) {
    throw InputError("attenuation metrics: noise_rms must hold " + std::to_string(q) +
                     " values >= 0 (one per sensor), got " +
                     std::to_string(inputs.noise_rms.size()));
  }
  for (double f : inputs.tone_hz) {
    if (!(f > 0.0 && f < fs / 2)) {
      throw UsageError("tones: " + Num(f) + " Hz must lie in (0, fs/2 = " + Num(fs / 2) + ") Hz");
    }
  }

  AttenuationReport r;
  r.fs = fs;
  r.samples = n;
  // The band: limited copies of before, after and noise for the broadband figures.
  r.band_lo_hz = options.band_lo_hz;
  r.band_hi_hz =
      options.band_hi_hz <= 0.0 || options.band_hi_hz >= fs / 2 ? fs / 2 : options.band_hi_hz;
  if (!(r.band_lo_hz < r.band_hi_hz)) {
    throw UsageError("band: expected band_lo_hz < band_hi_hz (<= fs/2 = " + Num(fs / 2) +
                     " Hz), got " + Num(r.band_lo_hz) + ":" + Num(r.band_hi_hz));
  }
  r.band_source = inputs.band_source;
  const bool limited = r.band_lo_hz > 0.0 || r.band_hi_hz < fs / 2;
  Eigen::MatrixXd band_before, band_after, band_noise;
  if (limited) {
    band_before = before;
    band_after = after;
    band_noise = noise;
    for (Eigen::MatrixXd* x : {&band_before, &band_after, &band_noise}) {
      if (x->size() != 0) {
        ButterworthZeroPhase(r.band_lo_hz, r.band_hi_hz, fs, kBandOrder, *x, "band");
      }
    }
  }
  using ConstRef = Eigen::Ref<const Eigen::MatrixXd>;
  const ConstRef b_before = limited ? ConstRef(band_before) : before;
  const ConstRef b_after = limited ? ConstRef(band_after) : after;
  const ConstRef b_noise = limited ? ConstRef(band_noise) : noise;
  r.noise_source = noise.size() != 0 ? "noise record"
                   : inputs.noise_rms.size() == q
                       ? (inputs.noise_source.empty() ? "given" : inputs.noise_source)
                       : "";
  r.duration_s = static_cast<double>(n) / fs;
  r.convergence_margin_db = options.convergence_margin_db;
  r.psd_window = ToString(options.welch.window);
  r.lobe_half_width_bins = MainLobeHalfWidthBins(options.welch.window);

  // Convergence.
  const Index block = std::max<Index>(1, std::llround(options.envelope_block_s * fs));
  const Index blocks = n / block;
  if (blocks < 2) {
    throw UsageError("envelope_block_s = " + Num(options.envelope_block_s) +
                     " s leaves fewer than 2 blocks in the " + Num(r.duration_s) + " s record");
  }
  const double block_s = static_cast<double>(block) / fs;
  r.envelope_block_s = block_s;
  const Index final_blocks = std::clamp<Index>(
      std::llround(options.final_fraction * static_cast<double>(blocks)), 1, blocks);
  r.final_span_start_s = static_cast<double>((blocks - final_blocks) * block) / fs;
  const double floor =
      kLevelFloorRelative *
      std::max(b_before.squaredNorm() / static_cast<double>(n), std::numeric_limits<double>::min());
  const Eigen::VectorXd env = PowerEnvelope(b_after, block);
  const double final_level = std::max(env.tail(final_blocks).mean(), floor);
  r.final_level_rms = std::sqrt(final_level);
  r.convergence_time_s =
      ConvergenceTime(env, block_s, final_level, options.convergence_margin_db, floor);
  r.sensor_convergence_time_s.resize(q);
  for (Index s = 0; s < q; ++s) {
    const Eigen::VectorXd es = PowerEnvelope(b_after.col(s), block);
    r.sensor_convergence_time_s(s) =
        ConvergenceTime(es, block_s, std::max(es.tail(final_blocks).mean(), floor),
                        options.convergence_margin_db, floor);
  }

  // Steady window.
  double t0 = options.steady_start_s;
  if (t0 >= 0.0) {
    r.steady_source = "given";
  } else if (!std::isfinite(r.convergence_time_s)) {
    t0 = r.final_span_start_s;
    r.steady_source = "final_span";
  } else {
    const double min_start = options.min_steady_start_fraction * r.duration_s;
    t0 = std::max(r.convergence_time_s, min_start);
    r.steady_source = r.convergence_time_s >= min_start ? "convergence" : "min_fraction";
    if (t0 > r.final_span_start_s) {
      t0 = r.final_span_start_s;
      r.steady_source = "final_span";
    }
  }
  const double t1 = options.steady_end_s < 0.0 ? r.duration_s : options.steady_end_s;
  if (r.steady_source != "given" && !(t1 > t0)) {
    throw UsageError("steady_end_s = " + Num(t1) + " s is before the automatic steady start " +
                     Num(t0) + " s");
  }
  const auto [k0, k1] = WindowSamples(t0, t1, fs, n, "steady_start_s", "steady_end_s");
  const Data data{b_before, b_after, b_noise, before, after, noise, inputs};
  r.steady = Window(data, options, "steady", k0, k1);
  for (const MetricsWindow& w : options.windows) {
    const auto [b, e] = WindowSamples(w.start_s, w.end_s, fs, n, "windows." + w.name + ".start_s",
                                      "windows." + w.name + ".end_s");
    r.windows.push_back(Window(data, options, w.name, b, e));
  }

  // The model's error on the excitation against what is left in the steady window.
  if (inputs.model_error_band_ms.size() == q && inputs.model_error_total_ms.size() == q) {
    ModelErrorLevels& me = r.model_error;
    me.estimated = true;
    double after_ms = 0.0;
    for (Index s = 0; s < q; ++s) {
      const double a = std::pow(r.steady.sensors[static_cast<std::size_t>(s)].after_rms, 2);
      after_ms += a;
      me.band_rms.push_back(std::sqrt(inputs.model_error_band_ms(s)));
      me.total_rms.push_back(std::sqrt(inputs.model_error_total_ms(s)));
      me.sensor_share_of_residual.push_back(a > 0.0 ? inputs.model_error_band_ms(s) / a : kNaN);
    }
    me.overall_band_rms = std::sqrt(inputs.model_error_band_ms.sum());
    me.overall_total_rms = std::sqrt(inputs.model_error_total_ms.sum());
    me.share_of_residual = after_ms > 0.0 ? inputs.model_error_band_ms.sum() / after_ms : kNaN;
  }

  // Actuators.
  double max_ms = 0.0, max_steady = 0.0, peak = 0.0, sat = 0.0;
  for (Index a = 0; a < m; ++a) {
    ActuatorLevels l;
    l.name = inputs.actuator_names[static_cast<std::size_t>(a)];
    l.unit = inputs.actuator_units[static_cast<std::size_t>(a)];
    const double ms = u.col(a).squaredNorm() / static_cast<double>(n);
    const double ms_steady =
        u.col(a).segment(k0, k1 - k0).squaredNorm() / static_cast<double>(k1 - k0);
    l.rms = std::sqrt(ms);
    l.steady_rms = std::sqrt(ms_steady);
    l.peak = u.col(a).cwiseAbs().maxCoeff();
    l.saturated_fraction =
        inputs.saturated_fraction.size() == m ? inputs.saturated_fraction(a) : kNaN;
    max_ms = std::max(max_ms, ms);
    max_steady = std::max(max_steady, ms_steady);
    peak = std::max(peak, l.peak);
    sat += l.saturated_fraction;
    r.actuators.push_back(l);
  }
  std::set<std::string> units(inputs.actuator_units.begin(), inputs.actuator_units.end());
  r.actuator_overall.unit = units.size() == 1 ? *units.begin() : (m == 0 ? "" : "mixed");
  r.actuator_overall.name = "largest";
  r.actuator_overall.rms = m > 0 ? std::sqrt(max_ms) : kNaN;
  r.actuator_overall.steady_rms = m > 0 ? std::sqrt(max_steady) : kNaN;
  r.actuator_overall.peak = m > 0 ? peak : kNaN;
  r.actuator_overall.saturated_fraction = m > 0 ? sat / static_cast<double>(m) : kNaN;
  return r;
}

nlohmann::json AttenuationReport::ToJson() const {
  nlohmann::json j;
  j["sample_rate_hz"] = fs;
  j["n_samples"] = samples;
  j["duration_s"] = duration_s;
  WindowJson(steady, &j);  // the steady window's metrics are the top level
  j["steady_window"] = {{"start_s", steady.start_s},
                        {"end_s", steady.end_s},
                        {"samples", steady.samples},
                        {"source", steady_source}};
  j["band"] = {{"lo_hz", band_lo_hz}, {"hi_hz", band_hi_hz}, {"source", band_source}};
  j["noise_source"] = noise_source;
  if (model_error.estimated) {
    nlohmann::json me = {{"band_rms", J(model_error.overall_band_rms)},
                         {"total_rms", J(model_error.overall_total_rms)},
                         {"share_of_residual", J(model_error.share_of_residual)}};
    for (std::size_t s = 0; s < steady.sensors.size(); ++s) {
      me["sensors"][steady.sensors[s].name] = {
          {"band_rms", J(model_error.band_rms[s])},
          {"total_rms", J(model_error.total_rms[s])},
          {"share_of_residual", J(model_error.sensor_share_of_residual[s])}};
    }
    j["model_error"] = me;
  } else {
    j["model_error"] = nullptr;
  }
  j["convergence_time_s"] = J(convergence_time_s);
  for (std::size_t s = 0; s < steady.sensors.size(); ++s) {
    j["sensors"][steady.sensors[s].name]["convergence_time_s"] =
        J(sensor_convergence_time_s(static_cast<Eigen::Index>(s)));
  }
  j["convergence"] = {{"convergence_time_s", J(convergence_time_s)},
                      {"margin_db", convergence_margin_db},
                      {"block_s", envelope_block_s},
                      {"final_span_start_s", final_span_start_s},
                      {"final_level_rms", J(final_level_rms)}};
  if (!steady.tones.empty()) {
    j["psd"]["window"] = psd_window;
    j["psd"]["lobe_half_width_bins"] = lobe_half_width_bins;
  }
  nlohmann::json wins = nlohmann::json::object();
  for (const WindowMetrics& w : windows) {
    nlohmann::json wj;
    WindowJson(w, &wj);
    wins[w.name] = wj;
  }
  j["windows"] = wins;
  nlohmann::json act = nlohmann::json::object();
  for (const ActuatorLevels& a : actuators) {
    act[a.name] = {{"unit", a.unit},
                   {"actuator_rms", J(a.rms)},
                   {"actuator_steady_rms", J(a.steady_rms)},
                   {"actuator_peak", J(a.peak)},
                   {"saturated_fraction", J(a.saturated_fraction)}};
  }
  j["actuators"] = act;
  j["actuator_rms"] = J(actuator_overall.rms);
  j["actuator_steady_rms"] = J(actuator_overall.steady_rms);
  j["actuator_peak"] = J(actuator_overall.peak);
  j["saturated_fraction"] = J(actuator_overall.saturated_fraction);
  return j;
}

std::string AttenuationReport::BriefReport() const {
  std::ostringstream o;
  auto sensor_table = [&](const WindowMetrics& w) {
    o << "  " << Pad("sensor", 12) << Pad("unit", 8) << Pad("before rms", 12, true)
      << Pad("after rms", 12, true) << Pad("atten. dB", 10, true) << Pad("over noise dB", 14, true)
      << "\n";
    auto row = [&](const SensorLevels& s) {
      o << "  " << Pad(s.name, 12) << Pad(s.unit, 8) << Pad(Sci(s.before_rms), 12, true)
        << Pad(Sci(s.after_rms), 12, true) << Pad(Fixed(s.attenuation_db, 2), 10, true)
        << Pad(Fixed(s.residual_over_noise_db, 2), 14, true) << "\n";
    };
    for (const SensorLevels& s : w.sensors) row(s);
    if (w.sensors.size() > 1) row(w.overall);
    if (!w.tones.empty()) {
      o << "  tones (PSD bin " << Num(w.psd_bin_hz) << " Hz, " << w.psd_segments
        << " averages; floor: " << w.floor_source << ")\n";
      o << "  " << Pad("Hz", 12) << Pad("reduction dB", 14, true)
        << Pad("after over floor dB", 20, true) << "\n";
      for (const ToneMetrics& t : w.tones) {
        o << "  " << Pad(Num(t.frequency_hz), 12)
          << Pad(Fixed(t.overall.tone_reduction_db, 2), 14, true)
          << Pad(Fixed(t.overall.after_over_floor_db, 2), 20, true)
          << (t.lobe_overlaps_other ? " (lobes overlap)" : "") << "\n";
      }
    }
  };
  o << "Steady window " << Fixed(steady.start_s, 2) << " - " << Fixed(steady.end_s, 2) << " s ("
    << steady_source << ", " << steady.samples << " samples)";
  if (band_lo_hz > 0.0 || band_hi_hz < fs / 2) {
    o << "; broadband figures over " << Num(band_lo_hz) << " - " << Num(band_hi_hz) << " Hz";
    if (!band_source.empty()) o << " (" << band_source << ")";
  }
  if (!noise_source.empty() && noise_source != "noise record") o << "; noise: " << noise_source;
  o << "\n";
  sensor_table(steady);
  o << "Convergence: ";
  if (std::isfinite(convergence_time_s)) {
    o << Fixed(convergence_time_s, 3) << " s";
  } else {
    o << "never";
  }
  o << " to within " << Num(convergence_margin_db) << " dB of the final level (mean square from "
    << Fixed(final_span_start_s, 2) << " s to the end)\n";
  if (model_error.estimated) {
    const std::string unit = steady.overall.unit.empty() ? "" : " " + steady.overall.unit;
    o << "Model error on the excitation: " << Sci(model_error.overall_total_rms) << unit << " RMS, "
      << Sci(model_error.overall_band_rms) << unit
      << " in the band = " << Fixed(100.0 * model_error.share_of_residual, 1)
      << " % of the controlled residual's mean square there\n";
  }
  for (const WindowMetrics& w : windows) {
    o << "Window " << w.name << " " << Fixed(w.start_s, 2) << " - " << Fixed(w.end_s, 2) << " s\n";
    sensor_table(w);
  }
  if (!actuators.empty()) {
    o << "Actuators" << (actuators.size() > 1 ? " (largest: the largest actuator's figure)" : "")
      << "\n";
    o << "  " << Pad("actuator", 12) << Pad("unit", 8) << Pad("rms", 12, true)
      << Pad("steady rms", 12, true) << Pad("peak", 12, true) << Pad("saturated %", 12, true)
      << "\n";
    auto row = [&](const ActuatorLevels& a) {
      o << "  " << Pad(a.name, 12) << Pad(a.unit, 8) << Pad(Sci(a.rms), 12, true)
        << Pad(Sci(a.steady_rms), 12, true) << Pad(Sci(a.peak), 12, true)
        << Pad(Fixed(100.0 * a.saturated_fraction, 2), 12, true) << "\n";
    };
    for (const ActuatorLevels& a : actuators) row(a);
    if (actuators.size() > 1) row(actuator_overall);
  }
  return o.str();
}

}  // namespace vibiso
