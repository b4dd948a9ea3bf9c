// Registry of built-in plants: uqp, naval-mount, sdof, two-mass, random-mimo.
#pragma once

#include <string>
#include <vector>

#include "vibiso/plant/plant_model.h"

namespace vibiso {

struct BuiltinPlantInfo {
  std::string name;
  std::string summary;  // one line
};

std::vector<BuiltinPlantInfo> ListBuiltinPlants();

// Builds the named plant with defaults overridden by `params`. Throws UsageError for an unknown
// name (listing the valid ones) or an unknown / out-of-range parameter.
PlantModel MakeBuiltinPlant(const std::string& name, const ParamMap& params = {});

}  // namespace vibiso
