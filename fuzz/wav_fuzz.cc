// Fuzz harness: the sound-file reader (files/ingest/wav_reader.h, through libsndfile). The input
// is the file; it is read to the end in blocks of 256 frames, every channel kept. Inputs that
// open are also ingested end to end (channel 1 as y, the file's own rate) into a scratch log
// when their last byte is odd.
// Every vibiso::Error is the documented answer to a bad file; anything else is a defect.
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <numeric>
#include <string>
#include <vector>

#include "fuzz/fuzz_util.h"
#include "vibiso/core/error.h"
#include "vibiso/files/ingest/ingest.h"
#include "vibiso/files/ingest/wav_reader.h"

namespace {
constexpr int kWavFuzzMaxChannels = 1024;  // more columns than this are not worth the memory
constexpr Eigen::Index kWavFuzzBlockFrames = 256;
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::string path = vibiso::fuzz::ScratchPath("input.wav");
  static const std::string log_path = vibiso::fuzz::ScratchPath("wav-log.h5");
  vibiso::fuzz::WriteScratch(path, data, size);
  bool opened = false;
  try {
    (void)vibiso::LooksLikeSoundFile(path);
    vibiso::WavReader reader(path);
    opened = true;
    (void)reader.format_name();
    (void)reader.encoding_name();
    if (reader.channels() < 1 || reader.channels() > kWavFuzzMaxChannels) return 0;
    std::vector<int> dest(static_cast<size_t>(reader.channels()));
    std::iota(dest.begin(), dest.end(), 0);
    Eigen::MatrixXd block(kWavFuzzBlockFrames, reader.channels());
    while (reader.ReadBlock(block, dest) > 0) {
    }
  } catch (const vibiso::Error&) {
  }
  if (opened && size > 0 && (data[size - 1] & 1) != 0) {
    vibiso::IngestOptions o;
    o.input = path;
    o.output = log_path;
    o.outputs = "1";
    vibiso::fuzz::IngestToScratch(o);
  }
  return 0;
}
