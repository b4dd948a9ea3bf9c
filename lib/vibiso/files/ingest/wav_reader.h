// WavReader: streaming reader of sound files (WAV, and whatever else libsndfile reads: FLAC,
// AIFF, RF64, ...).
//
// Channel c of the file is column c (1-based on the command line). Samples come as doubles the
// way libsndfile normalises them: integer PCM of b bits is divided by 2^(b-1), so 16-bit PCM
// gives k / 32768 exactly, in [-1, 1); float and double files give their stored values. The
// unit is therefore "fraction of full scale" unless the user knows the transducer's scale.
// The sample rate is the file's (an integer number of Hz).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace vibiso {

class WavReader {
 public:
  // Opens `path` read-only. InputError naming the file if it is missing or libsndfile cannot
  // read it (with libsndfile's reason).
  explicit WavReader(const std::string& path);
  ~WavReader();
  WavReader(const WavReader&) = delete;
  WavReader& operator=(const WavReader&) = delete;

  const std::string& path() const { return path_; }
  int channels() const { return channels_; }
  double fs() const { return fs_; }
  int64_t frames() const { return frames_; }
  // libsndfile's names for container and encoding, e.g. "WAV (Microsoft)", "Signed 16 bit PCM".
  const std::string& format_name() const { return format_; }
  const std::string& encoding_name() const { return encoding_; }

  // Reads up to block.rows() frames; channel c goes to column dest[c] of the block (dest[c] =
  // -1 skips it). dest.size() must equal channels(). Returns frames read, 0 at the end.
  // InputError naming the frame (0-based) and channel (1-based) on a NaN/Inf sample in a
  // float file.
  Eigen::Index ReadBlock(Eigen::Ref<Eigen::MatrixXd> block, const std::vector<int>& dest);
  int64_t frames_read() const { return frames_read_; }

 private:
  std::string path_;
  struct Handle;
  std::unique_ptr<Handle> sf_;
  int channels_ = 0;
  double fs_ = 0.0;
  int64_t frames_ = 0;
  int64_t frames_read_ = 0;
  std::string format_;
  std::string encoding_;
  std::vector<double> interleaved_;  // reused between blocks
};

// True when the file starts with a RIFF/RF64 WAVE, AIFF ("FORM"), FLAC ("fLaC") or OGG
// signature, i.e. something to hand to libsndfile.
bool LooksLikeSoundFile(const std::string& path);

}  // namespace vibiso
