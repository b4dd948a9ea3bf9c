#include "vibiso/stages/export_controller_stage.h"

#include <cstdio>
#include <fstream>
#include <sstream>
#include <utility>

#include "vibiso/control/feedforward_design.h"
#include "vibiso/core/error.h"
#include "vibiso/files/atomic_output.h"
#include "vibiso/files/checksum.h"
#include "vibiso/files/export/controller_c.h"
#include "vibiso/files/export/controller_json.h"
#include "vibiso/files/feedforward_file.h"

namespace vibiso {
namespace {

void ExportWriteText(const AtomicOutput& out, const std::string& text) {
  std::ofstream f(out.temp_path(), std::ios::binary);
  f << text;
  f.close();
  if (!f) throw OutputError(out.target() + ": cannot write (disk full or no permission?)");
}

std::string ExportBaseName(const std::string& path) {
  const std::size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

}  // namespace

std::string ExportControllerSummary::BriefReport() const {
  std::ostringstream s;
  s << "export controller: " << method << " design " << design << " as " << format;
  if (format == "c") s << " (" << precision << ", prefix " << name << ")";
  s << "\n";
  if (cost.is_object()) {
    const auto& ps = cost["per_sample"];
    s << "  per sample: " << ps["multiply_adds"].get<long long>() << " multiply-adds, "
      << ps["divisions"].get<long long>() << " divisions, " << ps["square_roots"].get<long long>()
      << " square roots, " << ps["trig"].get<long long>() << " cos/sin, "
      << ps["powers"].get<long long>() << " pow\n";
    if (cost["repetition_samples"].get<long long>() > 0) {
      const auto& pr = cost["per_repetition"];
      s << "  per repetition (" << cost["repetition_samples"].get<long long>()
        << " samples): " << pr["multiply_adds"].get<long long>() << " multiply-adds, "
        << pr["divisions"].get<long long>() << " divisions, " << pr["trig"].get<long long>()
        << " cos/sin\n";
    }
    s << "  memory: state " << cost["state_bytes"].get<long long>() << " bytes, constants "
      << cost["constant_bytes"].get<long long>() << " bytes\n";
  }
  return s.str();
}

nlohmann::json ExportControllerSummary::ToJson() const {
  return {{"design", design}, {"method", method}, {"format", format}, {"precision", precision},
          {"name", name},     {"files", files},   {"cost", cost}};
}

ExportControllerSummary RunExportController(const ExportControllerRequest& q) {
  if (q.format != "json" && q.format != "c") {
    throw UsageError("--format: expected json or c, got '" + q.format + "'");
  }
  const CPrecision precision = CPrecisionFromString(q.precision, "--precision");
  if (q.output.empty()) throw UsageError("-o: an output path is required");
  std::string name;
  std::vector<std::string> targets;
  if (q.format == "c") {
    name = q.name ? *q.name : ExportBaseName(q.output);
    if (!IsCIdentifier(name)) {
      throw UsageError(
          std::string("--name: expected a C identifier ([A-Za-z_][A-Za-z0-9_]*, at most 48 "
                      "characters, not a C keyword), got '") +
          name + "'" + (q.name ? "" : " (the base name of -o; give --name)"));
    }
    targets = {q.output + ".h", q.output + ".c"};
  } else {
    targets = {q.output};
  }
  for (const std::string& t : targets) CheckOutputPath(t, {q.design});

  const FeedforwardDesign design = ReadFeedforwardFile(q.design);
  ExportControllerSummary s;
  s.design = q.design;
  s.method = ToString(design.method());
  s.format = q.format;
  s.precision = ToString(precision);
  s.name = name;

  if (q.format == "json") {
    // The cost figures when the C export supports the design (the same generator's counts).
    nlohmann::json cost;
    try {
      CExportOptions c;
      c.precision = precision;
      cost = GenerateControllerC(design, c).cost.ToJson();
    } catch (const Error& e) {
      if (e.kind() != ErrorKind::kUsage) throw;
      cost = nullptr;  // a method or option the C export does not support
    }
    const nlohmann::json doc = ControllerToJson(design, {q.design, Sha256File(q.design)},
                                                cost.is_null() ? nullptr : &cost);
    AtomicOutput out(q.output, {q.design});
    ExportWriteText(out, doc.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n");
    out.Commit();
    s.cost = cost;
    s.files = {q.output};
    return s;
  }

  CExportOptions c;
  c.name = name;
  c.precision = precision;
  c.header_name = ExportBaseName(q.output) + ".h";
  const GeneratedC generated = GenerateControllerC(design, c);
  AtomicOutput header(targets[0], {q.design});
  AtomicOutput source(targets[1], {q.design});
  ExportWriteText(header, generated.header);
  ExportWriteText(source, generated.source);
  header.Commit();
  try {
    source.Commit();
  } catch (const Error&) {
    std::remove(targets[0].c_str());  // neither is left
    throw;
  }
  s.cost = generated.cost.ToJson();
  s.files = targets;
  return s;
}

}  // namespace vibiso
