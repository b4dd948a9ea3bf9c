// `vibiso export controller`: a feedforward design (vibiso.ff) as a JSON document
// (files/export/controller_json.h) or as portable C99 (files/export/controller_c.h).
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace vibiso {

struct ExportControllerRequest {
  std::string design;                // DESIGN.h5 (vibiso.ff)
  std::string format = "json";       // --format json | c
  std::string output;                // -o: the .json file, or the C prefix path (OUT.h, OUT.c)
  std::string precision = "double";  // --precision double | float (c only)
  std::optional<std::string> name;   // --name PREFIX (c only); default: OUT's base name
  bool progress = true;
};

struct ExportControllerSummary {
  std::string design, method, format, precision, name;
  std::vector<std::string> files;  // written
  nlohmann::json cost;             // ControllerCost::ToJson(), or null (json format, no C export)

  std::string BriefReport() const;
  // {"design", "method", "format", "precision", "name", "files": [...], "cost": {...} | null}
  nlohmann::json ToJson() const;
};

// UsageError for a bad --format, --precision or --name, or a design the C export does not
// support; OutputError for an output that is the input or cannot be written (nothing is left
// behind); InputError for an unreadable design.
ExportControllerSummary RunExportController(const ExportControllerRequest& request);

}  // namespace vibiso
