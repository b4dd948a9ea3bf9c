#include "vibiso/files/export/controller_json.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "vibiso/core/fields.h"
#include "vibiso/files/schemas.h"

namespace vibiso {
namespace {

using nlohmann::json;

// JSON has no NaN or infinity: those become null (a reader sees "no value").
json ExportNumber(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

json ExportRows(const Eigen::MatrixXd& a) {
  json rows = json::array();
  for (Eigen::Index r = 0; r < a.rows(); ++r) {
    json row = json::array();
    for (Eigen::Index c = 0; c < a.cols(); ++c) row.push_back(ExportNumber(a(r, c)));
    rows.push_back(std::move(row));
  }
  return rows;
}

json ExportMatrix(const std::string& name, const std::string& unit, const Eigen::MatrixXd& a) {
  return {{"name", name},
          {"unit", unit},
          {"rows", a.rows()},
          {"cols", a.cols()},
          {"data", ExportRows(a)}};
}

json ExportComplexMatrix(const std::string& name, const std::string& unit,
                         const Eigen::MatrixXcd& a) {
  return {{"name", name},
          {"unit", unit},
          {"rows", a.rows()},
          {"cols", a.cols()},
          {"real", ExportRows(a.real())},
          {"imag", ExportRows(a.imag())}};
}

json ExportVector(const Eigen::VectorXd& v) {
  json out = json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) out.push_back(ExportNumber(v(i)));
  return out;
}

json ExportChannels(const std::vector<std::string>& names, const std::vector<std::string>& units) {
  json out = json::array();
  for (std::size_t i = 0; i < names.size(); ++i) {
    out.push_back({{"name", names[i]}, {"unit", i < units.size() ? units[i] : std::string()}});
  }
  return out;
}

// The unit of a q x m gain from actuator to sensor; one per design (all channels alike) when
// they agree, else "mixed: see actuators and sensors".
std::string ExportPlantUnit(const FeedforwardDesign& d) {
  auto same = [](const std::vector<std::string>& u) {
    for (const std::string& s : u) {
      if (s != u.front()) return false;
    }
    return true;
  };
  if (d.sensor_units.empty() || d.actuator_units.empty()) return "";
  if (!same(d.sensor_units) || !same(d.actuator_units)) {
    return "sensor unit / actuator unit (per channel pair; see actuators and sensors)";
  }
  return RatioUnit(d.sensor_units.front(), d.actuator_units.front());
}

json ExportFir(const FirModel& fir, const std::string& unit) {
  json taps = json::array();
  for (std::size_t j = 0; j < fir.taps.size(); ++j) {
    taps.push_back(ExportMatrix("G_" + std::to_string(j), unit, fir.taps[j]));
  }
  return {{"taps", taps}, {"dt_s", fir.dt}, {"length", fir.length()}};
}

json ExportArx(const ArxModel& model, const std::string& plant_unit) {
  json alpha = json::array(), beta = json::array();
  for (int i = 0; i < model.order(); ++i) {
    alpha.push_back(ExportMatrix("alpha_bar_" + std::to_string(i + 1), "", model.alpha[i]));
    beta.push_back(ExportMatrix("beta_bar_" + std::to_string(i + 1), plant_unit, model.beta[i]));
  }
  return {{"order", model.order()}, {"dt_s", model.dt}, {"alpha", alpha}, {"beta", beta}};
}

json ExportIteration(const IterationAnalysis& a) {
  return {{"spectral_radius", ExportNumber(a.spectral_radius)},
          {"norm", ExportNumber(a.norm)},
          {"contraction", ExportVector(a.contraction)},
          {"repetitions_to_20db", ExportVector(a.repetitions_to_20db)},
          {"repetitions_to_40db", ExportVector(a.repetitions_to_40db)}};
}

json ExportMethod(const FeedforwardDesign& d, const MeLmsDesign& m) {
  json j = {{"options", FieldsToJson(m.options)},
            {"mu", ExportNumber(m.mu)},
            {"mu_unit", "1/(filtered-reference unit)^2"},
            {"model_scale", m.model_scale},
            {"model_delay_samples", m.model_delay},
            {"plant_fir_source", m.plant_fir_source},
            {"plant_fir", ExportFir(m.plant_fir, ExportPlantUnit(d))},
            {"references", ExportChannels(m.reference_names, m.reference_units)},
            {"coefficients",
             {{"name", "w"},
              {"count",
               (m.plant_fir.taps.empty() ? 0 : m.plant_fir.taps[0].cols()) *
                   std::max<Eigen::Index>(1, static_cast<Eigen::Index>(m.reference_names.size())) *
                   m.options.taps},
              {"note", "w starts at zero and adapts (eq. 6); the design holds no w"}}}};
  if (m.bound) {
    j["step_bound"] = FieldsToJson(*m.bound);
    j["step_bound_log"] = m.bound_log;
  }
  return j;
}

json ExportMethod(const FeedforwardDesign& d, const SineCosineDesign& m) {
  return {
      {"options", FieldsToJson(m.options)},
      {"reset_threshold_hz", m.options.reset_threshold_hz},
      {"disturbance_free_arx", ExportArx(m.disturbance_free, ExportPlantUnit(d))},
      {"coefficients",
       {{"name", "Psi"}, {"note", "vec(Psi) starts at zero and is estimated by RLS (eq. 17)"}}}};
}

json ExportMethod(const FeedforwardDesign& d, const AdaptiveBasisDesign& m) {
  return {
      {"options", FieldsToJson(m.options)},
      {"disturbance_free_arx", ExportArx(m.disturbance_free, ExportPlantUnit(d))},
      {"coefficients",
       {{"name", "Psi"}, {"note", "vec(Psi) starts at zero and is estimated by RLS (eq. 17)"}}}};
}

json ExportMethod(const FeedforwardDesign& d, const FrequencyDomainClearBoxDesign& m) {
  json g = json::array();
  for (std::size_t i = 0; i < m.plant_response.size(); ++i) {
    json e =
        ExportComplexMatrix("G_" + std::to_string(i + 1), ExportPlantUnit(d), m.plant_response[i]);
    if (i < m.options.frequencies_hz.size()) e["frequency_hz"] = m.options.frequencies_hz[i];
    g.push_back(std::move(e));
  }
  json options = FieldsToJson(m.options);
  options["u_max"] = ExportVector(m.options.u_max);
  return {{"options", options},
          {"plant_response_source", m.plant_response_source},
          {"model_scale", m.model_scale},
          {"model_delay_samples", m.model_delay},
          {"plant_response", g}};
}

json ExportMethod(const FeedforwardDesign& d, const AdjointRcDesign& m) {
  json j = {{"options", FieldsToJson(m.options)},
            {"plant_fir_source", m.plant_fir_source},
            {"model_scale", m.model_scale},
            {"model_delay_samples", m.model_delay},
            {"plant_fir", ExportFir(m.plant_fir, ExportPlantUnit(d))}};
  if (m.proposition1) j["proposition1"] = FieldsToJson(*m.proposition1);
  return j;
}

json ExportMethod(const FeedforwardDesign&, const LqffDesign& m) {
  json parameters = json::object();
  for (const auto& [k, v] : m.parameters) parameters[k] = ExportNumber(v);
  const LqffControllerData& c = m.controller;
  json states = ExportChannels(m.state_names, m.state_units);
  // lqff has no options struct: its design choices and the predictor's noise model.
  const json options = {{"discrete_design", m.discrete_design},
                        {"derivatives", m.controller.g.size() - 1},
                        {"process_noise", m.process_noise},
                        {"input_noise", m.input_noise},
                        {"sensor_noise", ExportVector(m.sensor_noise)}};
  return {{"options", options},
          {"model", m.model},
          {"model_description", m.model_description},
          {"parameters_si", parameters},
          {"states", states},
          {"input", {{"name", m.input_name}, {"unit", m.input_unit}}},
          {"disturbance", {{"name", m.disturbance_name}, {"unit", m.disturbance_unit}}},
          {"discrete_design", m.discrete_design},
          {"A", ExportMatrix("A", "SI (state units per state unit per s)", m.A)},
          {"B", ExportMatrix("B", "SI", m.B)},
          {"E", ExportMatrix("E", "SI", m.E)},
          {"K", ExportMatrix("K", m.input_unit + " per state unit", m.K)},
          {"feedforward_count", m.feedforward.size()},
          {"dc_gain_reduction", ExportNumber(m.dc_gain_reduction)},
          {"controller",
           {{"dt_s", c.dt},
            {"Ad", ExportMatrix("Ad", "", c.Ad)},
            {"Bd", ExportMatrix("Bd", "state units per " + m.input_unit, c.Bd)},
            {"Ed", ExportMatrix("Ed", "state units per " + m.disturbance_unit, c.Ed)},
            {"K", ExportMatrix("K", m.input_unit + " per state unit", c.K)},
            {"g", ExportVector(c.g)},
            {"L", ExportMatrix("L", "state units per sensor unit", c.L)},
            {"Cy", ExportMatrix("Cy", "sensor units per state unit", c.Cy)},
            {"Dy", ExportVector(c.Dy)},
            {"Fy", ExportVector(c.Fy)},
            {"current_state", c.current_state}}}};
}

}  // namespace

std::string RatioUnit(const std::string& numerator, const std::string& denominator) {
  if (denominator.empty()) return numerator;
  const std::string den =
      denominator.find_first_of("/* ") == std::string::npos ? denominator : "(" + denominator + ")";
  if (numerator.empty()) return "1/" + den;
  if (numerator == denominator) return "";
  return numerator + "/" + den;
}

json ControllerToJson(const FeedforwardDesign& d, const ControllerSource& source,
                      const json* cost) {
  json j;
  j["schema"] = {{"name", "vibiso.controller.json"},
                 {"version", 1},
                 {"design_schema", kFeedforwardSchema.name},
                 {"design_schema_version", kFeedforwardSchema.version}};
  j["method"] = ToString(d.method());
  j["sample_rate_hz"] = d.fs;
  j["model_method"] = d.model_method;
  j["actuators"] = ExportChannels(d.actuator_names, d.actuator_units);
  j["sensors"] = ExportChannels(d.sensor_names, d.sensor_units);
  if (const auto* melms = std::get_if<MeLmsDesign>(&d.method_design)) {
    j["references"] = ExportChannels(melms->reference_names, melms->reference_units);
  } else if (const auto* lq = std::get_if<LqffDesign>(&d.method_design)) {
    j["references"] =
        json::array({{{"name", lq->disturbance_name}, {"unit", lq->disturbance_unit}}});
  } else {
    j["references"] = json::array();
  }
  j["design"] = std::visit([&d](const auto& m) { return ExportMethod(d, m); }, d.method_design);
  json predictions = json::array();
  for (const ConvergencePrediction& p : d.predictions) {
    json e = ExportIteration(p.iteration);
    e["frequency_hz"] = p.frequency_hz;
    if (p.plant_eigenvalues.size() > 0) {
      json ev = json::array();
      for (Eigen::Index i = 0; i < p.plant_eigenvalues.size(); ++i) {
        ev.push_back(ExportNumber(p.plant_eigenvalues(i)));
      }
      e["plant_eigenvalues"] = ev;
    }
    predictions.push_back(std::move(e));
  }
  j["predictions"] = predictions;
  json inputs = json::array();
  for (const Provenance::Input& in : d.provenance.inputs) {
    inputs.push_back({{"path", in.path}, {"sha256", in.sha256}});
  }
  j["provenance"] = {{"source_file", source.path},
                     {"source_sha256", source.sha256},
                     {"vibiso_version", d.provenance.vibiso_version},
                     {"created_utc", d.provenance.created_utc},
                     {"command_line", d.provenance.command_line},
                     {"options", d.provenance.options},
                     {"inputs", inputs}};
  j["cost"] = cost != nullptr ? *cost : json(nullptr);
  return j;
}

}  // namespace vibiso
