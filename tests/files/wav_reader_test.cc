#include "vibiso/files/ingest/wav_reader.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "ingest_test_util.h"
#include "test_util.h"
#include "vibiso/core/error.h"

namespace vibiso {
namespace {

using testing::BitEqual;
using testing::ErrorOf;
using ::testing::HasSubstr;
using testing::ScratchDir;
using testing::WriteWav;

// 16-bit PCM code k reads as k / 32768, exact in double; float WAV values pass unchanged.
constexpr double kWavExactTol = 0.0;

Eigen::MatrixXd Pcm16Codes(Eigen::Index frames, int channels, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<int> d(-32768, 32767);
  Eigen::MatrixXd m(frames, channels);
  for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = d(rng);
  m(0, 0) = -32768;  // full-scale extremes included
  m(1, 0) = 32767;
  return m;
}

Eigen::MatrixXd ReadAll(WavReader& r, Eigen::Index block_rows) {
  std::vector<int> dest(static_cast<size_t>(r.channels()));
  for (int c = 0; c < r.channels(); ++c) dest[c] = c;
  Eigen::MatrixXd block(block_rows, r.channels());
  Eigen::MatrixXd out(0, r.channels());
  while (Eigen::Index n = r.ReadBlock(block, dest)) {
    out.conservativeResize(out.rows() + n, Eigen::NoChange);
    out.bottomRows(n) = block.topRows(n);
  }
  return out;
}

TEST(WavReader, ReportsRateChannelsAndFrames) {
  ScratchDir dir;
  WriteWav(dir.File("a.wav"), 8000, Pcm16Codes(1000, 3, 1));
  WavReader r(dir.File("a.wav"));
  EXPECT_EQ(r.fs(), 8000.0);
  EXPECT_EQ(r.channels(), 3);
  EXPECT_EQ(r.frames(), 1000);
  EXPECT_THAT(r.format_name(), HasSubstr("WAV"));
  EXPECT_THAT(r.encoding_name(), HasSubstr("16 bit"));
}

TEST(WavReader, Pcm16ReadsAsExactFractionsOfFullScale) {
  ScratchDir dir;
  const Eigen::MatrixXd codes = Pcm16Codes(1000, 3, 2);
  WriteWav(dir.File("a.wav"), 8000, codes);
  WavReader r(dir.File("a.wav"));
  EXPECT_TRUE(BitEqual(ReadAll(r, 4096), codes / 32768.0));
  EXPECT_EQ(kWavExactTol, 0.0);
}

TEST(WavReader, FloatWavValuesPassUnchanged) {
  ScratchDir dir;
  std::mt19937_64 rng(3);
  std::normal_distribution<float> d(0.0f, 0.3f);
  Eigen::MatrixXd v(500, 2);
  for (Eigen::Index i = 0; i < v.size(); ++i) v.data()[i] = d(rng);  // float-representable
  WriteWav(dir.File("f.wav"), 48000, v, SF_FORMAT_FLOAT);
  WavReader r(dir.File("f.wav"));
  EXPECT_TRUE(BitEqual(ReadAll(r, 128), v));
}

TEST(WavReader, BlockSizeDoesNotChangeTheSamples) {
  ScratchDir dir;
  WriteWav(dir.File("a.wav"), 8000, Pcm16Codes(1000, 2, 4));
  WavReader a(dir.File("a.wav"));
  WavReader b(dir.File("a.wav"));
  const Eigen::MatrixXd whole = ReadAll(a, 1000);
  EXPECT_TRUE(BitEqual(ReadAll(b, 7), whole));
  EXPECT_EQ(b.frames_read(), 1000);
}

TEST(WavReader, SkippedChannelsAreNotWritten) {
  ScratchDir dir;
  const Eigen::MatrixXd codes = Pcm16Codes(10, 3, 5);
  WriteWav(dir.File("a.wav"), 8000, codes);
  WavReader r(dir.File("a.wav"));
  Eigen::MatrixXd block = Eigen::MatrixXd::Constant(10, 1, -7.0);
  ASSERT_EQ(r.ReadBlock(block, {-1, -1, 0}), 10);
  EXPECT_TRUE(BitEqual(block, codes.col(2) / 32768.0));
}

TEST(WavReader, NanInAFloatWavIsRejectedWithFrameAndChannel) {
  ScratchDir dir;
  Eigen::MatrixXd v = Eigen::MatrixXd::Zero(20, 2);
  v(17, 1) = std::numeric_limits<double>::quiet_NaN();
  WriteWav(dir.File("n.wav"), 1000, v, SF_FORMAT_FLOAT);
  WavReader r(dir.File("n.wav"));
  EXPECT_THAT(ErrorOf([&] { ReadAll(r, 8); }),
              HasSubstr("n.wav: frame 17, channel 2: NaN is not allowed"));
}

TEST(WavReader, NonSoundFileIsRejectedWithLibsndfilesReason) {
  testing::ExpectTextAndMissingFilesRefused<WavReader>(
      LooksLikeSoundFile, "fake.wav", "not a wav\n", "fake.wav: libsndfile cannot read it",
      "none.wav");
}

}  // namespace
}  // namespace vibiso
