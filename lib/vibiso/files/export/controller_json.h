// A feedforward design (control/feedforward_design.h) as one JSON document: `vibiso export
// controller --format json`. Every method's coefficients with their names, shapes and units, the
// method's resolved options (core/fields.h field lists), fs, the actuator / sensor / reference
// names and units, the schema and the design file's provenance. The keys are listed in
// docs/cli.md, section "vibiso export controller".
//
// Matrices are {"name", "unit", "rows", "cols", "data"} with data row-major (a list of rows);
// complex matrices carry "real" and "imag" in place of "data".
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "vibiso/control/feedforward_design.h"

namespace vibiso {

// Where the design came from: the path as given and the SHA-256 of its bytes ("" when unknown).
struct ControllerSource {
  std::string path;
  std::string sha256;
};

// The document. "cost" holds *cost (the C generator's figures, files/export/controller_c.h), or
// null when `cost` is null (a design the C export does not support).
nlohmann::json ControllerToJson(const FeedforwardDesign& design, const ControllerSource& source,
                                const nlohmann::json* cost = nullptr);

// "a/b" for the unit of a gain from b to a ("" when both are dimensionless; "a" when b is ""; and
// "1/b" when a is "").
std::string RatioUnit(const std::string& numerator, const std::string& denominator);

}  // namespace vibiso
