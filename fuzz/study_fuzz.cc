// Fuzz harness: the study-file TOML readers. The input is the text of a study file, given to
// the scenario resolver (files/scenario_file.h: parse, check, resolve; docs/scenarios.md) and to
// the [identify] table reader of `vibiso identify --config` (stages/identify_stage.h). A
// scenario that resolves is written back as TOML and described, and the TOML it writes must
// resolve again (ScenarioToToml promises a text that reads back).
// Every vibiso::Error is the documented answer to a bad file; anything else is a defect.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "vibiso/core/error.h"
#include "vibiso/files/scenario_file.h"
#include "vibiso/scenario/scenario.h"
#include "vibiso/stages/identify_stage.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::string written;
  try {
    const vibiso::Scenario s = vibiso::ResolveScenario(text, "fuzz.toml", {}, "fuzz");
    written = vibiso::ScenarioToToml(s);
    (void)vibiso::DescribeScenario(s);
  } catch (const vibiso::Error&) {
  }
  if (!written.empty()) {
    try {
      (void)vibiso::ResolveScenario(written, "written.toml", {}, "fuzz");
    } catch (const vibiso::Error& e) {
      std::fprintf(stderr, "a resolved scenario's own TOML does not resolve: %s\n%s\n", e.what(),
                   written.c_str());
      std::abort();
    }
  }
  try {
    vibiso::IdentifyOptions o;
    vibiso::ApplyIdentifyToml(text, "fuzz.toml", &o);
  } catch (const vibiso::Error&) {
  }
  return 0;
}
