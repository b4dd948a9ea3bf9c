#include "vibiso/files/ingest/wav_reader.h"

#include <sndfile.h>
#include <sys/stat.h>

#include <cassert>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>

#include "vibiso/core/error.h"

namespace vibiso {

struct WavReader::Handle {
  SNDFILE* sf = nullptr;
  ~Handle() {
    if (sf) sf_close(sf);
  }
};

namespace {

std::string FormatName(int format) {
  SF_FORMAT_INFO info{};
  info.format = format;
  if (sf_command(nullptr, SFC_GET_FORMAT_INFO, &info, sizeof(info)) != 0 || !info.name) {
    return "format 0x" + std::to_string(format);
  }
  return info.name;
}

}  // namespace

bool LooksLikeSoundFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  char h[12] = {};
  in.read(h, sizeof(h));
  if (in.gcount() < 4) return false;
  if ((std::memcmp(h, "RIFF", 4) == 0 || std::memcmp(h, "RF64", 4) == 0) && in.gcount() >= 12 &&
      std::memcmp(h + 8, "WAVE", 4) == 0) {
    return true;
  }
  return std::memcmp(h, "FORM", 4) == 0 || std::memcmp(h, "fLaC", 4) == 0 ||
         std::memcmp(h, "OggS", 4) == 0;
}

WavReader::WavReader(const std::string& path) : path_(path), sf_(std::make_unique<Handle>()) {
  struct stat st {};
  if (stat(path.c_str(), &st) != 0) {
    throw InputError(path + ": cannot open: " + std::strerror(errno));
  }
  if (S_ISDIR(st.st_mode)) throw InputError(path + ": is a directory, expected a sound file");
  SF_INFO info{};
  sf_->sf = sf_open(path.c_str(), SFM_READ, &info);
  if (sf_->sf == nullptr) {
    throw InputError(path + ": libsndfile cannot read it: " + sf_strerror(nullptr));
  }
  channels_ = info.channels;
  fs_ = static_cast<double>(info.samplerate);
  frames_ = static_cast<int64_t>(info.frames);
  format_ = FormatName(info.format & SF_FORMAT_TYPEMASK);
  encoding_ = FormatName(info.format & SF_FORMAT_SUBMASK);
  if (channels_ < 1) throw InputError(path + ": the sound file has no channels");
  // Integer PCM scaled to [-1, 1) exactly (k / 2^(bits-1)); float data passed through.
  sf_command(sf_->sf, SFC_SET_NORM_DOUBLE, nullptr, SF_TRUE);
}

WavReader::~WavReader() = default;

Eigen::Index WavReader::ReadBlock(Eigen::Ref<Eigen::MatrixXd> block, const std::vector<int>& dest) {
  assert(static_cast<int>(dest.size()) == channels_);
  const size_t need = static_cast<size_t>(block.rows()) * static_cast<size_t>(channels_);
  if (interleaved_.size() < need) interleaved_.resize(need);
  const sf_count_t got = sf_readf_double(sf_->sf, interleaved_.data(), block.rows());
  if (got < 0) throw InputError(path_ + ": read error: " + sf_strerror(sf_->sf));
  const Eigen::Index n = static_cast<Eigen::Index>(got);
  for (Eigen::Index k = 0; k < n; ++k) {
    const double* frame = interleaved_.data() + static_cast<size_t>(k) * channels_;
    for (int c = 0; c < channels_; ++c) {
      if (dest[c] < 0) continue;
      const double v = frame[c];
      if (!std::isfinite(v)) {
        throw InputError(path_ + ": frame " + std::to_string(frames_read_ + k) + ", channel " +
                         std::to_string(c + 1) + ": " + (std::isnan(v) ? "NaN" : "Inf") +
                         " is not allowed");
      }
      block(k, dest[c]) = v;
    }
  }
  frames_read_ += n;
  return n;
}

}  // namespace vibiso
