#include "vibiso/plant/builtin.h"

#include <functional>

#include "vibiso/core/error.h"
#include "vibiso/plant/hampton.h"
#include "vibiso/plant/naval_mount.h"
#include "vibiso/plant/random_mimo.h"
#include "vibiso/plant/uqp.h"

namespace vibiso {
namespace {

struct Entry {
  BuiltinPlantInfo info;
  std::function<PlantModel(const ParamMap&)> make;
};

const std::vector<Entry>& BuiltinRegistry() {
  static const std::vector<Entry> entries = {
      {{"uqp",
        "Ultra Quiet Platform (Agrawal & Chen 2004): cubic Stewart hexapod, 6 piezo struts (V), "
        "6 strut geophones (V), bass shaker on the bus (N)"},
       [](const ParamMap& p) { return MakeUqp(UqpParamsWithOverrides(p)); }},
      {{"naval-mount",
        "Active naval mount (Hatonen et al. 2007): raft on a 60 Hz elastomeric mount with 6 "
        "electrodynamic shakers, 6 accelerometers, machinery force/torque disturbance"},
       [](const ParamMap& p) { return MakeNavalMount(NavalMountParamsWithOverrides(p)); }},
      {{"sdof",
        "Hampton et al. 1992 single-mass microgravity isolator: magnetic actuator (A), "
        "absolute acceleration and relative position outputs, wall acceleration disturbance"},
       [](const ParamMap& p) { return MakeHamptonSdof(HamptonSdofParamsWithOverrides(p)); }},
      {{"two-mass",
        "Hampton et al. 1992 experiment plus accelerometer (two-mass) model: magnetic actuator "
        "(A), accelerometer and relative position outputs, wall acceleration disturbance"},
       [](const ParamMap& p) { return MakeHamptonTwoMass(HamptonTwoMassParamsWithOverrides(p)); }},
      {{"random-mimo",
        "Random stable MIMO plant (modal form behind a random similarity), sizes and seed set by "
        "parameters"},
       [](const ParamMap& p) { return MakeRandomMimo(RandomMimoParamsWithOverrides(p)); }},
  };
  return entries;
}

}  // namespace

std::vector<BuiltinPlantInfo> ListBuiltinPlants() {
  std::vector<BuiltinPlantInfo> out;
  for (const Entry& e : BuiltinRegistry()) out.push_back(e.info);
  return out;
}

PlantModel MakeBuiltinPlant(const std::string& name, const ParamMap& params) {
  for (const Entry& e : BuiltinRegistry()) {
    if (e.info.name == name) return e.make(params);
  }
  std::string valid;
  for (const Entry& e : BuiltinRegistry()) valid += (valid.empty() ? "" : ", ") + e.info.name;
  throw UsageError("unknown built-in plant '" + name + "'; valid plants: " + valid);
}

}  // namespace vibiso
