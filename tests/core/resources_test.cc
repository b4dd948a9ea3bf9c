// core/resources: sizes parse and print as documented, the environment limits replace what the
// machine reports, and the checks refuse exactly the work that exceeds them, naming the option,
// the estimate and what is available.
#include "vibiso/core/resources.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <stdlib.h>

#include <fstream>
#include <optional>
#include <string>

#include "vibiso/core/error.h"

namespace vibiso {
namespace {

using ::testing::HasSubstr;

// Sets an environment variable for one scope and restores it afterwards.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const char* value) : name_(name) {
    if (const char* old = getenv(name)) old_ = old;
    setenv(name, value, 1);
  }
  ~ScopedEnv() {
    if (old_) {
      setenv(name_, old_->c_str(), 1);
    } else {
      unsetenv(name_);
    }
  }

 private:
  const char* name_;
  std::optional<std::string> old_;
};

TEST(ParseByteSize, TakesPlainNumbersAndDecimalSuffixes) {
  EXPECT_EQ(ParseByteSize("123"), 123.0);
  EXPECT_EQ(ParseByteSize("50M"), 50e6);
  EXPECT_EQ(ParseByteSize("2G"), 2e9);
  EXPECT_EQ(ParseByteSize("1.5T"), 1.5e12);
  EXPECT_EQ(ParseByteSize("4kB"), 4e3);
  EXPECT_EQ(ParseByteSize("2e9"), 2e9);
}

TEST(ParseByteSize, RefusesWhatIsNotASize) {
  for (const char* bad : {"", "abc", "-5M", "5X", "nan", "inf", "5 M", "M"}) {
    EXPECT_FALSE(ParseByteSize(bad).has_value()) << bad;
  }
}

TEST(FormatBytes, UsesPowersOfAThousandWithThreeDigits) {
  EXPECT_EQ(FormatBytes(12), "12 B");
  EXPECT_EQ(FormatBytes(512e3), "512 kB");
  EXPECT_EQ(FormatBytes(22.9e9), "22.9 GB");
  EXPECT_EQ(FormatBytes(2.1e12), "2.1 TB");
}

TEST(AvailableMemoryBytes, ReportsSomethingPlausibleOnLinux) {
  ScopedEnv none("VIBISO_MEMORY_LIMIT", "");
  const std::optional<double> bytes = AvailableMemoryBytes();
  ASSERT_TRUE(bytes.has_value());  // /proc/meminfo exists on every Linux
  EXPECT_GT(*bytes, 1e6);          // a machine that runs the tests has more than 1 MB free
  EXPECT_LT(*bytes, 1e16);
}

TEST(AvailableMemoryBytes, TheEnvironmentLimitReplacesTheMachines) {
  ScopedEnv limit("VIBISO_MEMORY_LIMIT", "50M");
  EXPECT_EQ(AvailableMemoryBytes(), 50e6);
}

TEST(AvailableMemoryBytes, ABadEnvironmentLimitIsAUsageErrorNamingIt) {
  ScopedEnv limit("VIBISO_MEMORY_LIMIT", "lots");
  try {
    AvailableMemoryBytes();
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kUsage);
    EXPECT_THAT(e.what(), HasSubstr("VIBISO_MEMORY_LIMIT"));
    EXPECT_THAT(e.what(), HasSubstr("lots"));
  }
}

TEST(FreeDiskBytes, StatsTheDirectoryOfAFileNotYetWritten) {
  ScopedEnv none("VIBISO_DISK_LIMIT", "");
  const std::optional<double> here = FreeDiskBytes(".");
  const std::optional<double> new_file = FreeDiskBytes("./not-written-yet.h5");
  ASSERT_TRUE(here.has_value());
  ASSERT_TRUE(new_file.has_value());
  EXPECT_GT(*here, 0.0);
  EXPECT_GT(*new_file, 0.0);
  EXPECT_FALSE(FreeDiskBytes("/no/such/dir/out.h5").has_value());
}

TEST(FreeDiskBytes, TheEnvironmentLimitReplacesTheFileSystems) {
  ScopedEnv limit("VIBISO_DISK_LIMIT", "3G");
  EXPECT_EQ(FreeDiskBytes("."), 3e9);
}

TEST(CheckMemoryFor, RefusesMoreThanIsAvailableWithTheEstimateAndTheAdvice) {
  ScopedEnv limit("VIBISO_MEMORY_LIMIT", "22.9G");
  EXPECT_NO_THROW(CheckMemoryFor(22.9e9, "simulate: --duration 10", "shorten it"));
  try {
    CheckMemoryFor(2.1e12, "simulate: --duration 1e7 at 2000 Hz", "shorten --duration");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kUsage);
    EXPECT_STREQ(e.what(),
                 "simulate: --duration 1e7 at 2000 Hz needs about 2.1 TB of memory; 22.9 GB is "
                 "available (shorten --duration)");
  }
  EXPECT_EQ(MemoryShortfall(1e9, "x", "y"), std::nullopt);
  EXPECT_THAT(MemoryShortfall(23e9, "x", "y").value_or(""), HasSubstr("23 GB of memory"));
}

TEST(CheckDiskFor, RefusesMoreThanIsFreeAsAnOutputErrorNamingThePath) {
  ScopedEnv limit("VIBISO_DISK_LIMIT", "10M");
  EXPECT_NO_THROW(CheckDiskFor(10e6, "out.h5", "ingest", "write elsewhere"));
  try {
    CheckDiskFor(160e6, "out.h5", "ingest: --resample", "lower --fs");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kOutput);
    EXPECT_STREQ(e.what(),
                 "ingest: --resample needs about 160 MB of disk for out.h5; 10 MB is free on its "
                 "file system (lower --fs)");
  }
}

}  // namespace
}  // namespace vibiso
