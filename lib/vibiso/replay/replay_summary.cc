#include "vibiso/replay/replay_summary.h"

#include <cmath>
#include <sstream>

#include "vibiso/core/format.h"

namespace vibiso {
namespace {

std::string Repetitions(double r) {
  return std::isfinite(r) ? std::to_string(static_cast<long long>(r)) : "never";
}

// For people: the error norm per repetition (0-9, then 10, 20, ..., 100, 200, ..., and the last),
// the final per-tone attenuation, and per frequency and direction the predicted beside the
// measured contraction and repetitions to -20 dB.
std::string RepetitionReport(const RepetitionMetrics& r, const std::vector<DirectionDecay>& dirs) {
  std::ostringstream o;
  o << "repetitions: " << r.repetitions << " of " << r.repetition_samples << " samples ("
    << ShortNumber(r.repetition_samples / r.fs) << " s); error RMS by repetition (uncontrolled "
    << ShortNumber(r.uncontrolled_rms.size() ? r.uncontrolled_rms(0) : 0.0) << "):\n";
  for (int k = 0; k < r.repetitions; ++k) {
    long long step = 1;
    while (step * 10 <= k) step *= 10;
    if (k % step == 0 || k == r.repetitions - 1) {
      const double db = 20 * std::log10(r.error_rms(k) / r.uncontrolled_rms(k));
      o << "  " << k << ": " << ShortNumber(r.error_rms(k)) << " (" << ShortNumber(db) << " dB)\n";
    }
  }
  o << "  -20 dB from repetition "
    << (r.repetitions_to_20db >= 0 ? std::to_string(r.repetitions_to_20db) : "never") << "\n";
  for (size_t i = 0; i < r.frequencies_hz.size(); ++i) {
    o << "tone " << ShortNumber(r.frequencies_hz[i]) << " Hz: final attenuation "
      << ShortNumber(r.final_tone_attenuation_db(static_cast<Eigen::Index>(i))) << " dB\n";
  }
  for (const auto& d : dirs) {
    o << "directions at " << ShortNumber(d.frequency_hz)
      << " Hz (predicted / measured contraction per repetition, repetitions to -20 dB):\n";
    for (Eigen::Index i = 0; i < d.predicted_contraction.size(); ++i) {
      o << "  " << i + 1 << ":";
      if (d.plant_eigenvalues.size() == d.predicted_contraction.size()) {
        o << " lambda " << ShortNumber(d.plant_eigenvalues(i)) << ",";
      }
      o << " " << ShortNumber(d.predicted_contraction(i)) << " / "
        << (std::isfinite(d.measured_contraction(i)) ? ShortNumber(d.measured_contraction(i))
                                                     : std::string("-"))
        << ", " << Repetitions(d.predicted_repetitions_to_20db(i)) << " / "
        << Repetitions(d.measured_repetitions_to_20db(i)) << "\n";
    }
  }
  return o.str();
}

}  // namespace

std::string ReplaySummary::BriefReport() const {
  std::ostringstream o;
  o << "replay: " << method << " on " << plant_source << ", " << samples << " samples at "
    << ShortNumber(fs) << " Hz\n";
  o << controller;
  if (!controller.empty() && controller.back() != '\n') o << "\n";
  if (status == "diverged") o << "DIVERGED: " << divergence << "\n";
  o << metrics.BriefReport();
  if (repetitions) o << RepetitionReport(*repetitions, directions);
  for (const auto& n : notes) o << "note: " << n << "\n";
  return o.str();
}

nlohmann::json ReplaySummary::ToJson() const {
  nlohmann::json j = metrics.ToJson();
  j["method"] = method;
  j["plant"] = plant_source;
  j["output"] = output;
  j["status"] = status;
  j["divergence"] = divergence.empty() ? nlohmann::json(nullptr) : nlohmann::json(divergence);
  j["diverged_at_s"] =
      status == "diverged" ? nlohmann::json(diverged_at_s) : nlohmann::json(nullptr);
  j["notes"] = notes;
  j["options"] = {{"loop", FieldsToJson(loop_options)}, {"metrics", FieldsToJson(metrics_options)}};
  if (repetitions) {
    j["repetitions"] = repetitions->ToJson();
    nlohmann::json d = nlohmann::json::array();
    for (const auto& x : directions) d.push_back(x.ToJson());
    j["directions"] = d;
  }
  return j;
}

}  // namespace vibiso
