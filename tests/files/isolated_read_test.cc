// ReadIsolated / CheckReadInChild: a reader that would crash or hang on a file is met first in a
// child process, so the caller gets one InputError naming the file; a reader that succeeds or
// throws vibiso's own error behaves exactly as without the check. And the HDF5 layer's own
// defences against damage that the checksums of vibiso's files catch: no silent absence.
#include "vibiso/files/isolated_read.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <stdlib.h>

#include <csignal>
#include <fstream>
#include <vector>

#include "test_util.h"
#include "vibiso/core/error.h"
#include "vibiso/files/hdf5_util.h"

namespace vibiso {
namespace {

using testing::ErrorOf;
using ::testing::HasSubstr;
using vibiso::testing::ScratchDir;

// Sets an environment variable for one test.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const char* value) : name_(name) { setenv(name, value, 1); }
  ~ScopedEnv() { unsetenv(name_); }

 private:
  const char* name_;
};

// Appends a line to `path`: a trace both processes write to, counting the reader's runs.
void Trace(const std::string& path) { std::ofstream(path, std::ios::app) << "read\n"; }

int TraceLines(const std::string& path) {
  std::ifstream in(path);
  int n = 0;
  for (std::string line; std::getline(in, line);) ++n;
  return n;
}

TEST(ReadIsolated, RunsTheReaderInAChildThenHereAndReturnsItsValue) {
  ScratchDir dir;
  const std::string trace = dir.File("trace");
  int here = 0;
  const int v = ReadIsolated("no-such-file", kHdf5Library, [&] {
    Trace(trace);
    ++here;
    return 41 + (InCheckedRead() ? 1 : 0);
  });
  EXPECT_EQ(v, 42);
  EXPECT_EQ(TraceLines(trace), 2);  // once in the child, once here
  EXPECT_EQ(here, 1);               // the child's increment stayed in the child
  EXPECT_FALSE(InCheckedRead());
}

TEST(ReadIsolated, AReaderThatCrashesGivesOneInputErrorNamingTheFile) {
  ErrorKind kind = ErrorKind::kUsage;
  const std::string e = ErrorOf(
      [] {
        ReadIsolated("run.h5", kHdf5Library, [] {
          std::raise(SIGSEGV);
          return 0;
        });
      },
      &kind);
  EXPECT_EQ(kind, ErrorKind::kInput);
  EXPECT_THAT(e, HasSubstr("run.h5: damaged file: the HDF5 library crashed reading it"));
  EXPECT_THAT(e, HasSubstr("SIGSEGV"));
}

TEST(ReadIsolated, AReaderThatHangsIsStoppedAtTheTimeLimit) {
  ScopedEnv limit("VIBISO_READ_CHECK_TIMEOUT_S", "0.3");
  ErrorKind kind = ErrorKind::kUsage;
  const std::string e = ErrorOf(
      [] {
        ReadIsolated("loop.h5", kHdf5Library, [] {
          for (volatile unsigned spin = 0;; spin = spin + 1u) {
          }
          return 0;
        });
      },
      &kind);
  EXPECT_EQ(kind, ErrorKind::kInput);
  EXPECT_THAT(e, HasSubstr("loop.h5: damaged file: reading it did not finish in 0.3 s"));
}

TEST(ReadIsolated, TheReadersOwnErrorComesFromTheReadHereUnchanged) {
  ErrorKind kind = ErrorKind::kUsage;
  const std::string e = ErrorOf(
      [] {
        ReadIsolated("bad.h5", kHdf5Library,
                     []() -> int { throw InputError("bad.h5:/y: expected a 2-D dataset"); });
      },
      &kind);
  EXPECT_EQ(kind, ErrorKind::kInput);
  EXPECT_EQ(e, "bad.h5:/y: expected a 2-D dataset");
}

TEST(ReadIsolated, NestedReadersAreNotCheckedAgain) {
  int inner_checked = -1;
  ReadIsolated("outer.h5", kHdf5Library, [&inner_checked] {
    return ReadIsolated("inner.h5", kHdf5Library, [&inner_checked] {
      inner_checked = InCheckedRead() ? 1 : 0;
      return 0;
    });
  });
  EXPECT_EQ(inner_checked, 1);
}

TEST(ReadIsolated, OffInTheEnvironmentSkipsTheChild) {
  ScopedEnv off("VIBISO_READ_CHECK", "off");
  ScratchDir dir;
  const std::string trace = dir.File("trace");
  ReadIsolated("x.h5", kHdf5Library, [&trace] {
    Trace(trace);
    return 0;
  });
  EXPECT_EQ(TraceLines(trace), 1);
}

// A float64 dataset in a file vibiso wrote, with one byte of its stored data changed: the
// Fletcher-32 checksum every vibiso dataset carries makes the read an error, not a wrong value.
TEST(DamagedHdf5, AChangedByteOfStoredDataIsAnErrorNotAWrongNumber) {
  ScratchDir dir;
  const std::string path = dir.File("m.h5");
  Eigen::MatrixXd m(64, 3);
  for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = 0.125 * static_cast<double>(i);
  {
    h5::File f(path, h5::File::Mode::kCreate);
    f.WriteMatrix("A", m);
    f.Close();
  }
  std::vector<char> bytes;
  {
    std::ifstream in(path, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  // The stored value 0.125 * 100 = 12.5 (row-major element 100), found by its bytes.
  const double probe = 12.5;
  const char* p = reinterpret_cast<const char*>(&probe);
  const auto at = std::search(bytes.begin(), bytes.end(), p, p + sizeof(probe));
  ASSERT_NE(at, bytes.end());
  *(at + 3) = static_cast<char>(*(at + 3) ^ 0x10);
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  }
  const h5::File f(path, h5::File::Mode::kRead);
  ErrorKind kind = ErrorKind::kUsage;
  const std::string e = ErrorOf([&f] { (void)f.ReadMatrix("A"); }, &kind);
  EXPECT_EQ(kind, ErrorKind::kInput);
  EXPECT_THAT(e, HasSubstr("m.h5:/A: cannot read the dataset"));
}

TEST(DamagedHdf5, VibisoFilesAreWrittenInTheChecksummedFormat) {
  ScratchDir dir;
  const std::string path = dir.File("v.h5");
  {
    h5::File f(path, h5::File::Mode::kCreate);
    f.WriteMatrix("A", Eigen::MatrixXd::Ones(3, 3));
    f.WriteVector("v", Eigen::VectorXd::Ones(4));
    f.Close();
  }
  const h5::File f(path, h5::File::Mode::kRead);
  // Superblock version 2 and later checksum the superblock and every object header.
  H5F_info2_t info;
  ASSERT_GE(H5Fget_info2(f.id(), &info), 0);
  EXPECT_GE(info.super.version, 2u);
  EXPECT_THAT(f.OpenDataset("A").Filters(), ::testing::Contains("fletcher32"));
  EXPECT_THAT(f.OpenDataset("v").Filters(), ::testing::Contains("fletcher32"));
}

}  // namespace
}  // namespace vibiso
