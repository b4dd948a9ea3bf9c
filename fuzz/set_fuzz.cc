// Fuzz harness: the `--set key.path=value` override parser (files/toml_tree.h ApplyOverride, as
// `vibiso simulate --set` uses it through files/scenario_file.h). The input's first byte picks a
// built-in scenario; every following line is one override. The overrides are applied to the
// parsed built-in text one by one, then the scenario is resolved with all of them.
// Every vibiso::Error is the documented answer to a bad override; anything else is a defect.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "vibiso/core/error.h"
#include "vibiso/files/scenario_file.h"
#include "vibiso/files/toml_tree.h"
#include "vibiso/scenario/builtin_scenarios.h"
#include "vibiso/scenario/scenario.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  static const std::vector<std::string> names = vibiso::BuiltinScenarioNames();
  const std::string& name = names[data[0] % names.size()];
  std::vector<vibiso::ScenarioOverride> overrides;
  const std::string text(reinterpret_cast<const char*>(data + 1), size - 1);
  size_t start = 0;
  while (start <= text.size() && overrides.size() < 64) {
    size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    const std::string line = text.substr(start, end - start);
    overrides.push_back({line, "--set " + line});
    start = end + 1;
  }
  try {
    toml::table root =
        vibiso::scenario_internal::ParseToml(vibiso::BuiltinScenarioText(name), "builtin");
    for (const auto& o : overrides) {
      try {
        vibiso::scenario_internal::ApplyOverride(root, o);
      } catch (const vibiso::Error&) {
      }
    }
  } catch (const vibiso::Error&) {
  }
  try {
    (void)vibiso::ResolveBuiltinScenario(name, overrides);
  } catch (const vibiso::Error&) {
  }
  return 0;
}
