// Fuzz harness: the delimited-text reader (files/ingest/table_reader.h) and, for some inputs,
// the whole text ingest path (files/ingest/ingest.h) into a scratch log.
//
// Input: two option bytes, then the file's bytes.
//   byte 0  bits 0-2  delimiter (value % 5: auto, comma, semicolon, tab, whitespace)
//           bits 3-4  header mode (value % 3: auto, yes, no)
//           bit 5     decimal comma
//           bits 6-7  comment character: '#', none, '%', '!'
//   byte 1  bits 0-1  skipped rows
//           bit 2     64-byte read buffer and 4 kB line limit (exercises the refill paths)
//           bit 3     also ingest the file (output-only log, y = the last column, fs 1000 Hz)
//           bit 4     ... with column 1 as the time column (no --fs)
//           bit 5     ... resampled onto a uniform grid
//           bit 6     ... gaps allowed
// Every vibiso::Error is the reader's documented answer to a bad file; anything else that
// escapes (another exception, a signal, a sanitizer report) is a defect.
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz/fuzz_util.h"
#include "vibiso/core/error.h"
#include "vibiso/files/ingest/ingest.h"
#include "vibiso/files/ingest/table_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 2) return 0;
  const uint8_t b0 = data[0];
  const uint8_t b1 = data[1];
  static const std::string path = vibiso::fuzz::ScratchPath("table.csv");
  static const std::string log_path = vibiso::fuzz::ScratchPath("table-log.h5");
  vibiso::fuzz::WriteScratch(path, data + 2, size - 2);

  vibiso::TableReadOptions t;
  constexpr vibiso::Delimiter kDelimiters[] = {
      vibiso::Delimiter::kAuto, vibiso::Delimiter::kComma, vibiso::Delimiter::kSemicolon,
      vibiso::Delimiter::kTab, vibiso::Delimiter::kWhitespace};
  constexpr vibiso::HeaderMode kHeaders[] = {vibiso::HeaderMode::kAuto, vibiso::HeaderMode::kYes,
                                             vibiso::HeaderMode::kNo};
  constexpr char kComments[] = {'#', '\0', '%', '!'};
  t.delimiter = kDelimiters[(b0 & 7) % 5];
  t.header = kHeaders[((b0 >> 3) & 3) % 3];
  t.decimal_comma = (b0 & 0x20) != 0;
  t.comment = kComments[(b0 >> 6) & 3];
  t.skip_rows = b1 & 3;
  if ((b1 & 4) != 0) {
    t.buffer_bytes = 64;
    t.max_line_bytes = 4096;
  }
  try {
    std::vector<std::string> names;
    (void)vibiso::ReadTable(path, t, &names);
  } catch (const vibiso::Error&) {
  }

  if ((b1 & 8) != 0) {
    vibiso::IngestOptions o;
    o.input = path;
    o.output = log_path;
    o.table = t;
    if ((b1 & 0x10) != 0) {
      o.time_column = "1";
      o.outputs = "2";
    } else {
      o.fs = "1000";
      o.outputs = "1";
    }
    o.resample = (b1 & 0x20) != 0;
    o.allow_gaps = (b1 & 0x40) != 0;
    vibiso::fuzz::IngestToScratch(o);
  }
  return 0;
}
