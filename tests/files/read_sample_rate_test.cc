// h5::ReadSampleRate, the sample-rate check the model and feedforward file readers share.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <limits>
#include <string>

#include "test_util.h"
#include "vibiso/core/error.h"
#include "vibiso/files/hdf5_util.h"

namespace vibiso::h5 {
namespace {

using testing::ErrorOf;
using ::testing::HasSubstr;
using vibiso::testing::ScratchDir;

// A file whose only root attribute is sample_rate_hz = `fs`.
std::string FileWithSampleRate(const ScratchDir& dir, const std::string& name, double fs) {
  const std::string path = dir.File(name);
  File f(path, File::Mode::kCreate);
  f.SetDouble("sample_rate_hz", fs);
  return path;
}

TEST(ReadSampleRate, GivesAPositiveFiniteRateAsStored) {
  ScratchDir dir;
  const File f(FileWithSampleRate(dir, "ok.h5", 2000.0), File::Mode::kRead);
  EXPECT_EQ(ReadSampleRate(f), 2000.0);  // float64 in, float64 out: exact
}

TEST(ReadSampleRate, RejectsZeroNegativeAndNonFiniteRatesNamingTheAttribute) {
  ScratchDir dir;
  const double bad[] = {0.0, -50.0, std::numeric_limits<double>::infinity(),
                        std::numeric_limits<double>::quiet_NaN()};
  int i = 0;
  for (const double fs : bad) {
    const std::string name = "bad" + std::to_string(i++) + ".h5";
    const File f(FileWithSampleRate(dir, name, fs), File::Mode::kRead);
    EXPECT_THAT(ErrorOf([&] { ReadSampleRate(f); }),
                HasSubstr(name + ": root attribute 'sample_rate_hz' must be a positive number of "
                                 "Hz"))
        << "fs = " << fs;
  }
}

TEST(ReadSampleRate, AMissingRateIsAnInputErrorNamingTheAttribute) {
  ScratchDir dir;
  const std::string path = dir.File("none.h5");
  { File f(path, File::Mode::kCreate); }
  const File f(path, File::Mode::kRead);
  EXPECT_THAT(ErrorOf([&] { ReadSampleRate(f); }), HasSubstr("sample_rate_hz"));
}

}  // namespace
}  // namespace vibiso::h5
