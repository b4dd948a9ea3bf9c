#include "vibiso/stages/lines_stage.h"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "vibiso/core/error.h"
#include "vibiso/core/format.h"
#include "vibiso/core/progress.h"
#include "vibiso/core/resources.h"
#include "vibiso/core/version.h"
#include "vibiso/dsp/envelope.h"
#include "vibiso/files/log_file.h"

namespace vibiso {
namespace {

using nlohmann::json;

// The y columns --channels selects: names or 1-based numbers, in the order given.
std::vector<Eigen::Index> SelectLinesChannels(const std::vector<std::string>& wanted,
                                              const Signals& y) {
  std::vector<Eigen::Index> out;
  if (wanted.empty()) {
    for (Eigen::Index c = 0; c < y.channels(); ++c) out.push_back(c);
    return out;
  }
  for (const std::string& w : wanted) {
    Eigen::Index found = -1;
    for (Eigen::Index c = 0; c < y.channels(); ++c) {
      if (y.names[static_cast<size_t>(c)] == w) found = c;
    }
    if (found < 0 && !w.empty() && w.size() <= 9 &&
        w.find_first_not_of("0123456789") == std::string::npos) {
      const long k = std::stol(w);
      if (k >= 1 && k <= y.channels()) found = k - 1;
    }
    if (found < 0) {
      std::string names;
      for (const std::string& n : y.names) names += (names.empty() ? "" : ", ") + n;
      throw UsageError("--channels: '" + w + "' is neither a sensor name (" + names +
                       ") nor a number 1.." + std::to_string(y.channels()));
    }
    out.push_back(found);
  }
  return out;
}

// NaN is null in the JSON (nlohmann writes it so); a fixed number of significant digits keeps
// summaries comparable run to run.
json Num(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

}  // namespace

LinesSummary RunLines(const LinesRequest& q) {
  if (q.log.empty()) throw UsageError("lines: the log file (LOG.h5) is required");
  LineSearchOptions o;
  if (q.max_lines) o.max_peaks = *q.max_lines;
  if (q.threshold_db) o.threshold_db = *q.threshold_db;
  if (q.segment_length) {
    if (*q.segment_length < 2) {
      throw UsageError("--segment-length: expected >= 2 samples, got " +
                       std::to_string(*q.segment_length));
    }
    o.welch.segment_length = *q.segment_length;
  }
  std::string why;
  if (!o.IsValid(&why)) throw UsageError(why);
  if (q.envelope && !(q.envelope->first > 0.0 && q.envelope->first < q.envelope->second)) {
    throw UsageError("--envelope: expected LO:HI in Hz with 0 < LO < HI, got " +
                     ShortNumber(q.envelope->first) + ":" + ShortNumber(q.envelope->second));
  }

  const Log log = ReadLog(q.log);
  LinesSummary s;
  s.log = q.log;
  s.fs_hz = log.fs();
  s.samples = log.samples();
  s.envelope = q.envelope;
  s.options = o;
  if (q.envelope && !(q.envelope->second < 0.5 * s.fs_hz)) {
    throw UsageError("--envelope: HI = " + ShortNumber(q.envelope->second) +
                     " Hz must be below fs/2 = " + ShortNumber(0.5 * s.fs_hz) + " Hz of " + q.log);
  }
  if (o.welch.segment_length > s.samples) {
    throw UsageError("--segment-length: " + std::to_string(o.welch.segment_length) +
                     " exceeds the " + std::to_string(s.samples) + " samples of " + q.log);
  }
  const std::vector<Eigen::Index> cols = SelectLinesChannels(q.channels, log.y);
  // The envelopes of all selected sensors at once: one FFT plan pair for every channel.
  Eigen::MatrixXd envelopes;
  if (q.envelope) {
    // The selected record, its analytic signal (complex, forward and back) and the envelopes.
    const double values = static_cast<double>(s.samples) * static_cast<double>(cols.size());
    CheckMemoryFor(values * (8.0 + 32.0 + 8.0),
                   "lines: --envelope on " + std::to_string(cols.size()) + " sensor(s) of " +
                       std::to_string(s.samples) + " samples",
                   "select fewer sensors with --channels");
    Eigen::MatrixXd selected(s.samples, static_cast<Eigen::Index>(cols.size()));
    for (size_t i = 0; i < cols.size(); ++i) {
      selected.col(static_cast<Eigen::Index>(i)) = log.y.data.col(cols[i]);
    }
    envelopes = BandEnvelope(selected, s.fs_hz, q.envelope->first, q.envelope->second);
    envelopes.rowwise() -= envelopes.colwise().mean();
  }
  Progress progress("lines", static_cast<int64_t>(cols.size()), q.progress);
  for (size_t i = 0; i < cols.size(); ++i) {
    const Eigen::Index c = cols[i];
    const Eigen::VectorXd x = q.envelope
                                  ? Eigen::VectorXd(envelopes.col(static_cast<Eigen::Index>(i)))
                                  : Eigen::VectorXd(log.y.data.col(c));
    LinesSummary::Channel ch;
    ch.name = log.y.names[static_cast<size_t>(c)];
    ch.unit = log.y.units[static_cast<size_t>(c)];
    try {
      ch.result = FindLines(x, s.fs_hz, o);
    } catch (const Error& e) {
      if (e.kind() != ErrorKind::kInput) throw;
      throw InputError(q.log + ": sensor " + ch.name + ": " + e.what());
    }
    s.channels.push_back(std::move(ch));
    progress.Update(static_cast<int64_t>(i + 1));
  }
  progress.Finish();
  return s;
}

json LinesSummary::ToJson() const {
  json j;
  j["log"] = log;
  j["sample_rate_hz"] = fs_hz;
  j["n_samples"] = samples;
  j["envelope"] =
      envelope ? json{{"lo_hz", envelope->first}, {"hi_hz", envelope->second}} : json(nullptr);
  j["threshold_db"] = options.threshold_db;
  j["window"] = ToString(options.welch.window);
  j["line_width_ratio"] = options.line_width_ratio;
  json chans = json::array(), lines = json::array(), families = json::array();
  for (const Channel& ch : channels) {
    const LineSearchResult& r = ch.result;
    chans.push_back({{"name", ch.name},
                     {"unit", ch.unit},
                     {"segment_length", r.segment_length},
                     {"segments", r.segments},
                     {"resolution_hz", r.resolution_hz},
                     {"window_width_hz", r.window_width_hz},
                     {"floor_halfwidth_bins", r.floor_halfwidth_bins}});
    const int line0 = static_cast<int>(lines.size());
    const int family0 = static_cast<int>(families.size());
    for (const SpectralPeak& p : r.peaks) {
      lines.push_back({{"channel", ch.name},
                       {"kind", ToString(p.kind)},
                       {"frequency_hz", p.frequency_hz},
                       {"frequency_se_hz", Num(p.frequency_se_hz)},
                       {"amplitude", Num(p.amplitude)},
                       {"amplitude_se", Num(p.amplitude_se)},
                       {"phase_rad", Num(p.phase_rad)},
                       {"phase_se_rad", Num(p.phase_se_rad)},
                       {"refined", p.refined},
                       {"snr_db", p.snr_db},
                       {"width_hz", p.width_hz},
                       {"width_ratio", p.width_ratio},
                       {"damping", Num(p.damping)},
                       {"band_rms", p.band_rms},
                       {"family", p.family >= 0 ? json(family0 + p.family) : json(nullptr)},
                       {"harmonic", p.family >= 0 ? json(p.harmonic) : json(nullptr)}});
    }
    for (const LineFamily& f : r.families) {
      std::vector<int> members;
      for (int m : f.members) members.push_back(line0 + m);
      families.push_back({{"channel", ch.name},
                          {"fundamental_hz", f.fundamental_hz},
                          {"fundamental_se_hz", Num(f.fundamental_se_hz)},
                          {"members", members},
                          {"harmonics", f.harmonics}});
    }
  }
  j["channels"] = chans;
  j["lines"] = lines;
  j["families"] = families;
  j["vibiso_version"] = kVersion;
  return j;
}

std::string LinesSummary::BriefReport() const {
  std::ostringstream o;
  o << "lines: " << log << ", " << samples << " samples at " << ShortNumber(fs_hz) << " Hz";
  if (envelope) {
    o << ", envelope of " << ShortNumber(envelope->first) << ":" << ShortNumber(envelope->second)
      << " Hz";
  }
  o << "; threshold " << ShortNumber(options.threshold_db) << " dB over the median floor\n";
  char buf[256];
  for (const Channel& ch : channels) {
    const LineSearchResult& r = ch.result;
    std::snprintf(buf, sizeof buf,
                  "%s%s: %zu peak(s), Welch %lld x %lld (%.4g Hz bins), window width %.4g Hz\n",
                  ch.name.c_str(), ch.unit.empty() ? "" : (" [" + ch.unit + "]").c_str(),
                  r.peaks.size(), static_cast<long long>(r.segments),
                  static_cast<long long>(r.segment_length), r.resolution_hz, r.window_width_hz);
    o << buf;
    if (r.peaks.empty()) continue;
    o << "     kind       frequency Hz     +- se    amplitude       +- se   SNR dB  width/win  "
         "damping  family/k\n";
    for (const SpectralPeak& p : r.peaks) {
      std::string fam = "-";
      if (p.family >= 0) fam = std::to_string(p.family + 1) + "/" + std::to_string(p.harmonic);
      std::snprintf(
          buf, sizeof buf, "  %-10s %12.4f  %9.2e  %11.4e  %9.2e  %6.1f  %9.2f  %7s  %s\n",
          ToString(p.kind).c_str(), p.frequency_hz, p.frequency_se_hz, p.amplitude, p.amplitude_se,
          p.snr_db, p.width_ratio,
          std::isfinite(p.damping) ? ShortNumber(p.damping, 3).c_str() : "-", fam.c_str());
      o << buf;
    }
    for (size_t f = 0; f < r.families.size(); ++f) {
      const LineFamily& fam = r.families[f];
      std::string ks;
      for (int k : fam.harmonics) ks += (ks.empty() ? "" : ",") + std::to_string(k);
      std::snprintf(buf, sizeof buf, "  family %zu: f0 = %.4f +- %.2e Hz, harmonics %s\n", f + 1,
                    fam.fundamental_hz, fam.fundamental_se_hz, ks.c_str());
      o << buf;
    }
  }
  return o.str();
}

}  // namespace vibiso
