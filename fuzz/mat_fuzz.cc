// Fuzz harness: the MAT-file reader (files/ingest/mat_reader.h, through matio). The input is the
// file. Every variable is listed; each signal variable is read, and each 1 x 1 one is read as a
// scalar too. Inputs whose first byte is odd are also ingested end to end (the first signal
// variable as y, fs 1000 Hz) into a scratch log.
// Every vibiso::Error is the documented answer to a bad file; anything else is a defect.
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz/fuzz_util.h"
#include "vibiso/core/error.h"
#include "vibiso/files/ingest/ingest.h"
#include "vibiso/files/ingest/mat_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  vibiso::fuzz::ShortReadCheckLimit();
  static const std::string path = vibiso::fuzz::ScratchPath("input.mat");
  static const std::string log_path = vibiso::fuzz::ScratchPath("mat-log.h5");
  vibiso::fuzz::WriteScratch(path, data, size);
  std::string first_signal;
  try {
    (void)vibiso::LooksLikeMatFile(path);
    vibiso::MatReader reader(path);
    (void)reader.ListVariables();
    for (const auto& v : reader.variables()) {
      (void)v.Describe();
      (void)reader.Find(v.name);
      if (!v.IsSignal()) continue;
      try {
        (void)reader.ReadSignal(v.name);
        if (first_signal.empty()) first_signal = v.name;
        if (v.rows == 1 && v.cols == 1) (void)reader.ReadScalar(v.name);
      } catch (const vibiso::Error&) {
      }
    }
  } catch (const vibiso::Error&) {
  }
  if (!first_signal.empty() && size > 0 && (data[0] & 1) != 0) {
    vibiso::IngestOptions o;
    o.input = path;
    o.output = log_path;
    o.outputs = first_signal;
    o.fs = "1000";
    vibiso::fuzz::IngestToScratch(o);
  }
  return 0;
}
