#include "vibiso/files/ingest/mat_reader.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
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
using testing::MatVar;
using testing::ScratchDir;
using testing::WriteMat;

// Doubles go through matio unchanged, and integer/single classes widen to double exactly.
constexpr double kMatExactTol = 0.0;

std::vector<double> RandomValues(size_t n, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> d(0.0, 3.0);
  std::vector<double> v(n);
  for (auto& x : v) x = d(rng);
  return v;
}

struct Version {
  mat_ft ft;
  matio_compression compression;
  const char* label;
  const char* version;
};
const Version kVersions[] = {{MAT_FT_MAT5, MAT_COMPRESSION_NONE, "v5", "5"},
                             {MAT_FT_MAT5, MAT_COMPRESSION_ZLIB, "v7 (compressed v5)", "5"},
                             {MAT_FT_MAT73, MAT_COMPRESSION_NONE, "v7.3", "7.3"}};

TEST(MatReader, ListsVariablesWithShapeAndClassWithoutLoadingThem) {
  ScratchDir dir;
  for (const auto& ver : kVersions) {
    const std::string p = dir.File(std::string("l") + ver.version + ".mat");
    WriteMat(p, ver.ft,
             {{"y", 100, 2, MAT_C_DOUBLE, RandomValues(200, 1)},
              {"Fs", 1, 1, MAT_C_DOUBLE, {2048.0}},
              {"counts", 50, 1, MAT_C_INT16, std::vector<double>(50, 3.0)}},
             ver.compression);
    MatReader r(p);
    EXPECT_EQ(r.version(), ver.version) << ver.label;
    ASSERT_EQ(r.variables().size(), 3u) << ver.label;
    const MatVariable* y = r.Find("y");
    ASSERT_NE(y, nullptr);
    EXPECT_EQ(y->rows, 100);
    EXPECT_EQ(y->cols, 2);
    EXPECT_EQ(y->class_name, "double");
    EXPECT_TRUE(y->IsSignal());
    EXPECT_EQ(r.Find("counts")->class_name, "int16") << ver.label;
    EXPECT_EQ(r.Find("nope"), nullptr);
    EXPECT_THAT(r.ListVariables(), HasSubstr("y (100x2 double)"));
  }
}

TEST(MatReader, DoubleMatrixReadsBackBitExactInEveryVersion) {
  ScratchDir dir;
  const std::vector<double> v = RandomValues(3 * 500, 2);
  const Eigen::MatrixXd want = Eigen::Map<const Eigen::MatrixXd>(v.data(), 500, 3);
  for (const auto& ver : kVersions) {
    const std::string p = dir.File(std::string(ver.label).substr(0, 2) + ver.version + ".mat");
    WriteMat(p, ver.ft, {{"data", 500, 3, MAT_C_DOUBLE, v}}, ver.compression);
    EXPECT_TRUE(BitEqual(MatReader(p).ReadSignal("data"), want)) << ver.label;
  }
  EXPECT_EQ(kMatExactTol, 0.0);
}

TEST(MatReader, RowVectorIsReadAsOneColumn) {
  ScratchDir dir;
  const std::vector<double> v = RandomValues(64, 3);
  WriteMat(dir.File("r.mat"), MAT_FT_MAT5, {{"u", 1, 64, MAT_C_DOUBLE, v}});
  MatReader r(dir.File("r.mat"));
  EXPECT_EQ(r.Find("u")->samples(), 64);
  EXPECT_EQ(r.Find("u")->channels(), 1);
  const Eigen::MatrixXd m = r.ReadSignal("u");
  ASSERT_EQ(m.rows(), 64);
  ASSERT_EQ(m.cols(), 1);
  EXPECT_TRUE(BitEqual(m, Eigen::Map<const Eigen::MatrixXd>(v.data(), 64, 1)));
}

TEST(MatReader, IntegerAndSingleClassesWidenExactly) {
  ScratchDir dir;
  std::vector<double> ints = {-32768, -1, 0, 1, 12345, 32767};
  std::vector<double> singles = {0.1f, -2.5f, 1e-20f, 3.4e38f, 0.0f, 7.0f};
  for (const auto& ver : {kVersions[0], kVersions[2]}) {
    const std::string p = dir.File(std::string("c") + ver.version + ".mat");
    WriteMat(p, ver.ft,
             {{"i16", 6, 1, MAT_C_INT16, ints},
              {"i32", 6, 1, MAT_C_INT32, ints},
              {"f32", 6, 1, MAT_C_SINGLE, singles}});
    MatReader r(p);
    EXPECT_TRUE(BitEqual(r.ReadSignal("i16"), Eigen::Map<Eigen::MatrixXd>(ints.data(), 6, 1)))
        << ver.label;
    EXPECT_TRUE(BitEqual(r.ReadSignal("i32"), Eigen::Map<Eigen::MatrixXd>(ints.data(), 6, 1)))
        << ver.label;
    EXPECT_TRUE(BitEqual(r.ReadSignal("f32"), Eigen::Map<Eigen::MatrixXd>(singles.data(), 6, 1)))
        << ver.label;
  }
}

TEST(MatReader, ScalarReadsItsValue) {
  ScratchDir dir;
  WriteMat(dir.File("s.mat"), MAT_FT_MAT73, {{"Fs", 1, 1, MAT_C_DOUBLE, {12000.0}}});
  EXPECT_EQ(MatReader(dir.File("s.mat")).ReadScalar("Fs"), 12000.0);
}

TEST(MatReader, UnknownVariableListsTheVariables) {
  ScratchDir dir;
  WriteMat(dir.File("u.mat"), MAT_FT_MAT5,
           {{"X130_DE_time", 10, 1, MAT_C_DOUBLE, RandomValues(10, 4)},
            {"X130RPM", 1, 1, MAT_C_DOUBLE, {1796}}});
  EXPECT_THAT(ErrorOf([&] { MatReader(dir.File("u.mat")).ReadSignal("X130_BA_time"); }),
              HasSubstr("u.mat: no variable 'X130_BA_time'; the file has: X130_DE_time (10x1 "
                        "double), X130RPM (1x1 double)"));
}

TEST(MatReader, CharVariableIsNotASignal) {
  ScratchDir dir;
  testing::WriteMatString(dir.File("c.mat"), MAT_FT_MAT5, "note", "hello");
  MatReader r(dir.File("c.mat"));
  EXPECT_FALSE(r.Find("note")->IsSignal());
  EXPECT_THAT(ErrorOf([&] { r.ReadSignal("note"); }),
              HasSubstr("variable note (1x5 char) is not a real, dense, 2-D numeric array"));
}

TEST(MatReader, NanIsRejectedWithItsMatlabIndex) {
  ScratchDir dir;
  std::vector<double> v(20, 1.0);
  v[13] = std::numeric_limits<double>::quiet_NaN();  // row 4, column 2 of a 10 x 2 matrix
  WriteMat(dir.File("n.mat"), MAT_FT_MAT5, {{"y", 10, 2, MAT_C_DOUBLE, v}});
  EXPECT_THAT(ErrorOf([&] { MatReader(dir.File("n.mat")).ReadSignal("y"); }),
              HasSubstr("n.mat: variable 'y' (4,2): NaN is not allowed"));
}

// A v5 file's declared sizes are checked before matio trusts them (mat5_structure.h): the
// dimensions element of the first variable claims 4 GB, which made matio allocate 8 GB for the
// dimensions and loop over a billion of them (found by fuzz/mat_fuzz.cc).
TEST(MatReader, DamagedV5DimensionsAreRefusedBeforeMatioReadsThem) {
  ScratchDir dir;
  const std::string path = dir.File("d.mat");
  WriteMat(path, MAT_FT_MAT5, {{"y", 4, 1, MAT_C_DOUBLE, {1, 2, 3, 4}}});
  {
    std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
    // 128-byte header, the miMATRIX tag (8), the array flags element (16), the dimensions
    // element's type (4): its size.
    f.seekp(128 + 8 + 16 + 4);
    const char huge[4] = {'\xff', '\xff', '\xff', '\xff'};
    f.write(huge, 4);
  }
  ErrorKind kind{};
  EXPECT_THAT(ErrorOf([&] { MatReader r(path); }, &kind),
              HasSubstr("d.mat: damaged MAT-file: an element of 4294967295 bytes"));
  EXPECT_EQ(kind, ErrorKind::kInput);
}

// The check accepts what matio writes, cells and structs included, compressed or not.
TEST(MatReader, StructureCheckAcceptsCellsAndStructsMatioWrites) {
  for (const matio_compression compression : {MAT_COMPRESSION_NONE, MAT_COMPRESSION_ZLIB}) {
    ScratchDir dir;
    const std::string path = dir.File("s.mat");
    mat_t* mat = Mat_CreateVer(path.c_str(), nullptr, MAT_FT_MAT5);
    ASSERT_NE(mat, nullptr);
    size_t one[2] = {1, 1};
    size_t two[2] = {1, 2};
    double a = 1.5;
    double b[2] = {2.5, 3.5};
    const char* fields[2] = {"a", "bb"};
    matvar_t* st = Mat_VarCreateStruct("s", 2, one, fields, 2);
    Mat_VarSetStructFieldByName(st, "a", 0,
                                Mat_VarCreate(nullptr, MAT_C_DOUBLE, MAT_T_DOUBLE, 2, one, &a, 0));
    Mat_VarSetStructFieldByName(st, "bb", 0,
                                Mat_VarCreate(nullptr, MAT_C_DOUBLE, MAT_T_DOUBLE, 2, two, b, 0));
    Mat_VarWrite(mat, st, compression);
    Mat_VarFree(st);
    matvar_t* cell = Mat_VarCreate("c", MAT_C_CELL, MAT_T_CELL, 2, two, nullptr, 0);
    Mat_VarSetCell(cell, 0, Mat_VarCreate(nullptr, MAT_C_DOUBLE, MAT_T_DOUBLE, 2, one, &a, 0));
    Mat_VarSetCell(cell, 1, Mat_VarCreate(nullptr, MAT_C_DOUBLE, MAT_T_DOUBLE, 2, two, b, 0));
    Mat_VarWrite(mat, cell, compression);
    Mat_VarFree(cell);
    Mat_Close(mat);
    const MatReader r(path);
    EXPECT_EQ(r.ListVariables(), "s (1x1 struct), c (1x2 cell)") << compression;
  }
}

TEST(MatReader, TextFileIsNotAMatFile) {
  testing::ExpectTextAndMissingFilesRefused<MatReader>(LooksLikeMatFile, "fake.mat", "1,2\n3,4\n",
                                                       "fake.mat: not a MATLAB v5/v7.3 MAT-file",
                                                       "missing.mat");
}

}  // namespace
}  // namespace vibiso
