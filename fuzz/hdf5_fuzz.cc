// Fuzz harness: every reader of vibiso's HDF5 files on the same bytes: DescribeFile (what
// `vibiso info` prints, files/file_info.h), ReadLog, ReadModelFile, ReadFeedforwardFile, and the
// report's readers of replay, model and ff files (report/report_inputs.h), which are how replay
// files are read. The input is the file.
//
// A crash or hang inside libhdf5 on a damaged file (H5HG_read, H5T__conv_vlen, H5O_*, H5B_*) is
// met by each reader's checking child (files/isolated_read.h) and becomes an InputError; the
// inputs that showed them are regression inputs (tests/fuzz/hdf5/, tests/files/damaged/).
// Every vibiso::Error is the documented answer to a bad file; anything else is a defect.
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz/fuzz_util.h"
#include "vibiso/core/error.h"
#include "vibiso/files/feedforward_file.h"
#include "vibiso/files/file_info.h"
#include "vibiso/files/log_file.h"
#include "vibiso/files/model_file.h"
#include "vibiso/report/report_inputs.h"

namespace {

template <typename F>
void Try(F&& read) {
  try {
    read();
  } catch (const vibiso::Error&) {
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  vibiso::fuzz::ShortReadCheckLimit();
  static const std::string path = vibiso::fuzz::ScratchPath("input.h5");
  vibiso::fuzz::WriteScratch(path, data, size);
  Try([] {
    vibiso::FileInfoOptions o;
    o.block_rows = 7;  // several blocks even for a small file
    const vibiso::FileInfo info = vibiso::DescribeFile(path, o);
    (void)info.ToText();
    (void)info.ToJson().dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  });
  Try([] { (void)vibiso::ReadLog(path); });
  Try([] { (void)vibiso::ReadModelFile(path); });
  Try([] { (void)vibiso::ReadFeedforwardFile(path); });
  Try([] { (void)vibiso::ClassifyReportInput(path); });
  Try([] { (void)vibiso::ReadReplayInput(path, /*series=*/true); });
  Try([] { (void)vibiso::ReadModelInput(path); });
  Try([] { (void)vibiso::ReadFeedforwardInput(path); });
  return 0;
}
