// The HDF5 helpers every vibiso file kind is built on: attribute and matrix round trips, block
// reads and appends, existence checks and error messages.
#include "vibiso/files/hdf5_util.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstring>

#include "test_util.h"
#include "vibiso/core/error.h"
#include "vibiso/core/version.h"

namespace vibiso::h5 {
namespace {

using testing::ErrorOf;
using ::testing::HasSubstr;
using vibiso::testing::ScratchDir;

// float64 in, float64 out: exact by design.
constexpr double kExact = 0.0;

Eigen::MatrixXd Ramp(Eigen::Index r, Eigen::Index c) {
  Eigen::MatrixXd m(r, c);
  for (Eigen::Index j = 0; j < c; ++j) {
    for (Eigen::Index i = 0; i < r; ++i) m(i, j) = 1000.0 * j + i + 1.0 / 3.0;
  }
  return m;
}

TEST(Hdf5Attributes, ScalarStringRoundTripsUtf8AndEmpty) {
  ScratchDir dir;
  const std::string path = dir.File("a.h5");
  {
    File f(path, File::Mode::kCreate);
    f.SetString("unit", "\xc2\xb5m/s\xc2\xb2");
    f.SetString("empty", "");
    f.SetString("multi", "line 1\nline 2\n");
  }
  File f(path, File::Mode::kRead);
  EXPECT_EQ(f.GetString("unit"), "\xc2\xb5m/s\xc2\xb2");
  EXPECT_EQ(f.GetString("empty"), "");
  EXPECT_EQ(f.GetString("multi"), "line 1\nline 2\n");
  EXPECT_EQ(f.AttributeKind("unit"), AttrKind::kString);
}

TEST(Hdf5Attributes, StringArrayRoundTripsIncludingEmptyArrayAndEmptyEntry) {
  ScratchDir dir;
  const std::string path = dir.File("a.h5");
  {
    File f(path, File::Mode::kCreate);
    f.SetStrings("names", {"a", "", "c d"});
    f.SetStrings("none", {});
  }
  File f(path, File::Mode::kRead);
  EXPECT_EQ(f.GetStrings("names"), (std::vector<std::string>{"a", "", "c d"}));
  EXPECT_TRUE(f.GetStrings("none").empty());
}

TEST(Hdf5Attributes, FixedLengthStringsFromOtherToolsAreRead) {
  ScratchDir dir;
  const std::string path = dir.File("a.h5");
  {
    File f(path, File::Mode::kCreate);
    // Two 4-byte space-padded strings, as some tools write them.
    Handle t(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(t.get(), 4);
    H5Tset_strpad(t.get(), H5T_STR_SPACEPAD);
    Handle s = Dataspace({2}, {}, ErrorKind::kOutput, "test");
    Handle a(H5Acreate2(f.id(), "fixed", t.get(), s.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
    const char data[] = "ab  wxyz";
    ASSERT_GE(H5Awrite(a.get(), t.get(), data), 0);
  }
  File f(path, File::Mode::kRead);
  EXPECT_EQ(f.GetStrings("fixed"), (std::vector<std::string>{"ab", "wxyz"}));
}

TEST(Hdf5Attributes, NumbersRoundTripWithTheirTypes) {
  ScratchDir dir;
  const std::string path = dir.File("a.h5");
  {
    File f(path, File::Mode::kCreate);
    f.SetDouble("fs", 48000.125);
    f.SetInt("n", int64_t{1} << 40);
  }
  File f(path, File::Mode::kRead);
  EXPECT_EQ(f.GetDouble("fs"), 48000.125);
  EXPECT_EQ(f.GetInt("n"), int64_t{1} << 40);
  EXPECT_EQ(f.GetDouble("n"), static_cast<double>(int64_t{1} << 40));
  EXPECT_EQ(f.AttributeKind("fs"), AttrKind::kFloat);
  EXPECT_EQ(f.AttributeKind("n"), AttrKind::kInteger);
  EXPECT_EQ(f.AttributeKind("nothing"), AttrKind::kMissing);
}

TEST(Hdf5Attributes, SettingAgainReplacesTheValueAndType) {
  ScratchDir dir;
  File f(dir.File("a.h5"), File::Mode::kCreate);
  f.SetString("x", "text");
  f.SetDouble("x", 2.5);
  EXPECT_EQ(f.GetDouble("x"), 2.5);
  EXPECT_EQ(f.AttributeNames(), (std::vector<std::string>{"x"}));
}

TEST(Hdf5Attributes, WrongTypeOrMissingNamesTheAttribute) {
  ScratchDir dir;
  File f(dir.File("a.h5"), File::Mode::kCreate);
  f.SetString("s", "text");
  f.SetDouble("half", 2.5);
  EXPECT_THAT(ErrorOf([&] { f.GetDouble("s"); }),
              HasSubstr("root attribute 's': expected a number"));
  EXPECT_THAT(ErrorOf([&] { f.GetString("half"); }), HasSubstr("'half': expected text"));
  EXPECT_THAT(ErrorOf([&] { f.GetInt("half"); }), HasSubstr("expected an integer, got 2.5"));
  EXPECT_THAT(ErrorOf([&] { f.GetString("gone"); }), HasSubstr("'gone' is missing"));
  EXPECT_EQ(f.GetString("gone", "fallback"), "fallback");
}

TEST(Hdf5Matrix, DefaultAndChunkedRoundTripExactlyAndCarryAChecksum) {
  ScratchDir dir;
  const std::string path = dir.File("m.h5");
  const Eigen::MatrixXd m = Ramp(37, 4);
  {
    File f(path, File::Mode::kCreate);
    f.WriteMatrix("plain", m);
    f.WriteMatrix("chunked", m, {true, false, 10, 0});
    f.WriteMatrix("deflated", m, {true, false, 10, 4});
  }
  File f(path, File::Mode::kRead);
  for (const char* name : {"plain", "chunked", "deflated"}) {
    EXPECT_TRUE(vibiso::testing::MatrixNear(f.ReadMatrix(name), m, kExact)) << name;
  }
  // A small fixed matrix is one chunk, only so that it carries the Fletcher-32 checksum.
  EXPECT_EQ(f.OpenDataset("plain").ChunkRows(), 37);
  EXPECT_EQ(f.OpenDataset("plain").Filters(), (std::vector<std::string>{"fletcher32"}));
  EXPECT_EQ(f.OpenDataset("chunked").ChunkRows(), 10);
  EXPECT_EQ(f.OpenDataset("deflated").Filters(),
            (std::vector<std::string>{"shuffle", "deflate", "fletcher32"}));
}

TEST(Hdf5Matrix, BlockReadsEqualTheSameRowsOfAWholeRead) {
  ScratchDir dir;
  const std::string path = dir.File("m.h5");
  const Eigen::MatrixXd m = Ramp(100, 3);
  {
    File f(path, File::Mode::kCreate);
    f.WriteMatrix("m", m, {true, false, 16, 0});
  }
  File f(path, File::Mode::kRead);
  Dataset d = f.OpenDataset("m");
  Eigen::MatrixXd block;
  std::vector<double> buf;
  for (auto [first, count] :
       std::vector<std::pair<int64_t, int64_t>>{{0, 1}, {15, 2}, {33, 67}, {99, 1}, {50, 0}}) {
    d.ReadRows(first, count, &block, &buf);
    EXPECT_TRUE(vibiso::testing::MatrixNear(block, m.middleRows(first, count), kExact))
        << first << "+" << count;
  }
  EXPECT_THAT(ErrorOf([&] { d.ReadRows(90, 11, &block, &buf); }),
              HasSubstr("m.h5:/m: rows 90..101 are outside the dataset's 100 rows"));
}

TEST(Hdf5Matrix, AppendsGrowAnExtensibleDataset) {
  ScratchDir dir;
  const std::string path = dir.File("m.h5");
  const Eigen::MatrixXd m = Ramp(50, 2);
  {
    File f(path, File::Mode::kCreate);
    Dataset d = f.CreateMatrix("m", 0, 2, {true, true, 8, 0});
    std::vector<double> buf;
    d.AppendRows(m.topRows(3), &buf);
    d.AppendRows(m.middleRows(3, 0), &buf);
    d.AppendRows(m.middleRows(3, 47), &buf);
    EXPECT_EQ(d.rows(), 50);
    EXPECT_THAT(ErrorOf([&] { d.AppendRows(Ramp(1, 3), &buf); }),
                HasSubstr("3 columns, expected 2"));
  }
  File f(path, File::Mode::kRead);
  EXPECT_TRUE(vibiso::testing::MatrixNear(f.ReadMatrix("m"), m, kExact));
}

TEST(Hdf5Matrix, ZeroColumnDatasetKeepsItsRowCount) {
  ScratchDir dir;
  const std::string path = dir.File("m.h5");
  {
    File f(path, File::Mode::kCreate);
    Dataset d = f.CreateMatrix("grow", 0, 0, {true, true, 8, 0});
    std::vector<double> buf;
    d.AppendRows(Eigen::MatrixXd(21, 0), &buf);
    f.WriteMatrix("fixed", Eigen::MatrixXd(5, 0));
    f.WriteMatrix("empty", Eigen::MatrixXd(0, 0));
  }
  File f(path, File::Mode::kRead);
  EXPECT_EQ(f.OpenDataset("grow").dims(), (std::vector<hsize_t>{21, 0}));
  EXPECT_EQ(f.ReadMatrix("grow").rows(), 21);
  EXPECT_EQ(f.ReadMatrix("fixed").rows(), 5);
  EXPECT_EQ(f.ReadMatrix("empty").size(), 0);
}

// A shape the stored bytes cannot hold (a damaged file: found by fuzz/hdf5_fuzz.cc, whose input
// asked for 51 GB) is refused before the matrix is allocated. Here: 2^20 x 2^20 doubles declared,
// chunked and never written, so nothing is stored.
// Two defences, each tested where it is the one that answers: a shape no file of this size could
// hold (Dataset::dims, for every reader), and, within that, a shape beyond what the dataset itself
// stores (ReadMatrix). Both are errors before anything is allocated for the shape.
TEST(Hdf5Matrix, ShapeBeyondTheStoredBytesIsAnInputErrorNotAnAllocation) {
  ScratchDir dir;
  const std::string path = dir.File("m.h5");
  {
    File f(path, File::Mode::kCreate);
    // 2 MB of real data, so that the file-size bound (1100 x the file) admits "stored-bound".
    f.WriteMatrix("filler", Eigen::MatrixXd::Ones(512, 512));
    auto unwritten = [&f](const char* name, hsize_t n) {
      Handle s = Dataspace({n, n}, {}, ErrorKind::kOutput, "test");
      Handle p(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
      const hsize_t chunk[2] = {64, 64};
      ASSERT_GE(H5Pset_chunk(p.get(), 2, chunk), 0);
      Handle d(H5Dcreate2(f.id(), name, H5T_IEEE_F64LE, s.get(), H5P_DEFAULT, p.get(),
                          H5P_DEFAULT),
               H5Dclose);
      ASSERT_GE(d.get(), 0);
    };
    unwritten("file-bound", hsize_t{1} << 20);  // 8.8 TB
    unwritten("stored-bound", 10000);           // 800 MB, none of it stored
  }
  File f(path, File::Mode::kRead);
  ErrorKind kind{};
  EXPECT_THAT(ErrorOf([&] { f.ReadMatrix("file-bound"); }, &kind),
              HasSubstr("claims shape 1048576 x 1048576 (8.8e+12 bytes), more than a file of"));
  EXPECT_EQ(kind, ErrorKind::kInput);
  kind = ErrorKind::kUsage;
  EXPECT_THAT(ErrorOf([&] { f.ReadMatrix("stored-bound"); }, &kind),
              HasSubstr("declares 10000 x 10000 values but stores 0 bytes"));
  EXPECT_EQ(kind, ErrorKind::kInput);
}

TEST(Hdf5Matrix, IntegerDatasetsAreReadAsDoubles) {
  ScratchDir dir;
  const std::string path = dir.File("m.h5");
  {
    File f(path, File::Mode::kCreate);
    Handle s = Dataspace({2, 2}, {}, ErrorKind::kOutput, "test");
    Handle d(
        H5Dcreate2(f.id(), "ints", H5T_STD_I32LE, s.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
        H5Dclose);
    const int32_t v[4] = {1, 2, 3, -4};
    ASSERT_GE(H5Dwrite(d.get(), H5T_NATIVE_INT32, H5S_ALL, H5S_ALL, H5P_DEFAULT, v), 0);
  }
  File f(path, File::Mode::kRead);
  Eigen::MatrixXd want(2, 2);
  want << 1, 2, 3, -4;
  EXPECT_TRUE(vibiso::testing::MatrixNear(f.ReadMatrix("ints"), want, kExact));
  EXPECT_EQ(f.OpenDataset("ints").TypeName(), "int32");
}

TEST(Hdf5Strings, StringDatasetsRoundTripIncludingEmpty) {
  ScratchDir dir;
  const std::string path = dir.File("s.h5");
  {
    File f(path, File::Mode::kCreate);
    f.WriteStrings("some", {"x.csv", "dir/y z.mat"});
    f.WriteStrings("none", {});
  }
  File f(path, File::Mode::kRead);
  EXPECT_EQ(f.ReadStrings("some"), (std::vector<std::string>{"x.csv", "dir/y z.mat"}));
  EXPECT_TRUE(f.ReadStrings("none").empty());
  EXPECT_TRUE(f.OpenDataset("some").IsString());
}

TEST(Hdf5Location, ExistenceChecksHandleNestedAndMissingPaths) {
  ScratchDir dir;
  File f(dir.File("g.h5"), File::Mode::kCreate);
  Group g = f.CreateGroup("truth");
  g.CreateGroup("plant").WriteMatrix("A", Eigen::MatrixXd::Identity(2, 2));
  EXPECT_TRUE(f.Has("truth/plant/A"));
  EXPECT_TRUE(f.HasDataset("truth/plant/A"));
  EXPECT_FALSE(f.HasGroup("truth/plant/A"));
  EXPECT_TRUE(f.HasGroup("truth/plant"));
  EXPECT_FALSE(f.Has("nothing/plant/A"));
  EXPECT_FALSE(f.Has("truth/nothing/A"));
  EXPECT_FALSE(f.HasDataset("truth/plant/B"));
  EXPECT_EQ(f.OpenGroup("truth").OpenGroup("plant").path(), "/truth/plant");
  EXPECT_EQ(f.Children(), (std::vector<std::string>{"truth"}));
}

TEST(Hdf5Location, OpeningAMissingChildNamesItsFullPath) {
  ScratchDir dir;
  File f(dir.File("g.h5"), File::Mode::kCreate);
  Group g = f.CreateGroup("truth");
  EXPECT_THAT(ErrorOf([&] { g.OpenDataset("disturbance"); }),
              HasSubstr("g.h5: missing dataset /truth/disturbance"));
}

TEST(Hdf5Errors, FailuresAreVibisoErrorsWithPathAndNothingOnStderr) {
  ScratchDir dir;
  File f(dir.File("g.h5"), File::Mode::kCreate);
  f.CreateGroup("g");
  ::testing::internal::CaptureStderr();
  std::string msg;
  ErrorKind kind = ErrorKind::kInput;
  try {
    f.CreateGroup("g");
  } catch (const Error& e) {
    msg = e.what();
    kind = e.kind();
  }
  EXPECT_EQ(::testing::internal::GetCapturedStderr(), "");
  EXPECT_EQ(kind, ErrorKind::kOutput);
  EXPECT_THAT(msg, HasSubstr("g.h5: cannot create group 'g'"));
}

TEST(Hdf5File, OpenErrorsSayWhatIsWrong) {
  ScratchDir dir;
  EXPECT_THAT(ErrorOf([&] { File(dir.File("no.h5"), File::Mode::kRead); }),
              HasSubstr("no.h5: no such file"));
  EXPECT_THAT(ErrorOf([&] { File(dir.path().string(), File::Mode::kRead); }),
              HasSubstr("is a directory"));
  EXPECT_THAT(ErrorOf([&] { File(dir.File("no/dir/x.h5"), File::Mode::kCreate); }),
              HasSubstr("cannot create HDF5 file"));
  EXPECT_FALSE(File::IsHdf5(dir.File("no.h5")));
}

TEST(Hdf5File, CreateModeUsesTheDisplayNameInMessages) {
  ScratchDir dir;
  File f(dir.File("tmp.h5"), File::Mode::kCreate, "target.h5");
  EXPECT_EQ(f.Where(), "target.h5");
  EXPECT_THAT(ErrorOf([&] { f.OpenDataset("y"); }), HasSubstr("target.h5: missing dataset /y"));
}

TEST(Hdf5Conventions, CheckSchemaAcceptsTheSupportedRange) {
  ScratchDir dir;
  const std::string path = dir.File("s.h5");
  {
    File f(path, File::Mode::kCreate);
    WriteHeader(f, "vibiso.test", 2, CompleteProvenance({}));
  }
  File f(path, File::Mode::kRead);
  EXPECT_EQ(CheckSchema(f, "vibiso.test", 3), 2);
  EXPECT_THAT(ErrorOf([&] { CheckSchema(f, "vibiso.test", 1); }), HasSubstr("newer vibiso"));
  EXPECT_THAT(ErrorOf([&] { CheckSchema(f, "vibiso.log", 1); }),
              HasSubstr("schema is 'vibiso.test', expected 'vibiso.log'"));
}

TEST(Hdf5Conventions, HeaderFillsInTheVersionAndTimeWhenTheCallerLeftThemEmpty) {
  ScratchDir dir;
  const std::string path = dir.File("h.h5");
  {
    File f(path, File::Mode::kCreate);
    WriteHeader(f, "vibiso.test", 1, Provenance{});
  }
  File f(path, File::Mode::kRead);
  EXPECT_EQ(f.GetString("vibiso_version"), kVersion);
  const std::string t = f.GetString("created_utc");
  ASSERT_EQ(t.size(), 20u) << t;  // 2024-05-01T12:34:56Z
  EXPECT_EQ(t[10], 'T');
  EXPECT_EQ(t.back(), 'Z');
}

}  // namespace
}  // namespace vibiso::h5
