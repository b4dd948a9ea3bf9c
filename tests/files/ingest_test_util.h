// Helpers for the ingest tests: write text, MAT-files (matio) and WAV files (libsndfile) to a
// scratch directory, and parse text independently of vibiso (glibc strtod).
#pragma once

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <matio.h>
#include <sndfile.h>

#include <Eigen/Core>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "test_util.h"

namespace vibiso::testing {

inline std::string DataFile(const std::string& name) {
  return std::string(VIBISO_DATA_DIR) + "/" + name;
}
inline std::string SharedFile(const std::string& rel) {
  return std::string(VIBISO_SHARED_DATA_DIR) + "/" + rel;
}
inline bool Exists(const std::string& p) { return std::filesystem::exists(p); }

inline void WriteText(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  if (!out) throw std::runtime_error("cannot write " + path);
}

inline std::string ReadText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Whitespace/comma-separated numbers parsed with strtod (correctly rounded in glibc), skipping
// `header_lines`: a parser that shares no code with TableReader.
inline Eigen::MatrixXd StrtodTable(const std::string& path, int header_lines) {
  std::istringstream in(ReadText(path));
  std::string line;
  std::vector<std::vector<double>> rows;
  for (int i = 0; i < header_lines; ++i) std::getline(in, line);
  while (std::getline(in, line)) {
    for (char& c : line) {
      if (c == ',' || c == ';' || c == '\t' || c == '\r') c = ' ';
    }
    std::vector<double> row;
    const char* p = line.c_str();
    while (true) {
      char* end = nullptr;
      const double v = std::strtod(p, &end);
      if (end == p) break;
      row.push_back(v);
      p = end;
    }
    if (!row.empty()) rows.push_back(row);
  }
  Eigen::MatrixXd m(static_cast<Eigen::Index>(rows.size()),
                    rows.empty() ? 0 : static_cast<Eigen::Index>(rows[0].size()));
  for (size_t r = 0; r < rows.size(); ++r) {
    for (size_t c = 0; c < rows[r].size(); ++c) m(r, c) = rows[r][c];
  }
  return m;
}

// Bit-for-bit equality (so -0.0 != 0.0 and the test can fail on any rounding difference).
inline ::testing::AssertionResult BitEqual(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  if (a.rows() != b.rows() || a.cols() != b.cols()) {
    return ::testing::AssertionFailure()
           << "shape " << a.rows() << "x" << a.cols() << " vs " << b.rows() << "x" << b.cols();
  }
  for (Eigen::Index c = 0; c < a.cols(); ++c) {
    for (Eigen::Index r = 0; r < a.rows(); ++r) {
      if (std::memcmp(&a(r, c), &b(r, c), sizeof(double)) != 0) {
        return ::testing::AssertionFailure()
               << "entry (" << r << "," << c << "): " << a(r, c) << " vs " << b(r, c);
      }
    }
  }
  return ::testing::AssertionSuccess();
}

// One variable of a MAT-file to write: column-major data of `rows` x `cols`.
struct MatVar {
  std::string name;
  size_t rows = 0;
  size_t cols = 0;
  matio_classes cls = MAT_C_DOUBLE;
  std::vector<double> data;  // converted to `cls` on write
};

inline void WriteMat(const std::string& path, mat_ft version, const std::vector<MatVar>& vars,
                     matio_compression compression = MAT_COMPRESSION_NONE) {
  mat_t* mat = Mat_CreateVer(path.c_str(), nullptr, version);
  if (!mat) throw std::runtime_error("matio cannot create " + path);
  for (const auto& v : vars) {
    size_t dims[2] = {v.rows, v.cols};
    std::vector<double> d = v.data;
    std::vector<float> f(d.begin(), d.end());
    std::vector<int16_t> i16(d.size());
    std::vector<int32_t> i32(d.size());
    // Only the class written is converted: a value out of another type's range (a float test's
    // 3.4e38) must not be cast to it (undefined behaviour).
    for (size_t i = 0; i < d.size(); ++i) {
      if (v.cls == MAT_C_INT16) i16[i] = static_cast<int16_t>(d[i]);
      if (v.cls == MAT_C_INT32) i32[i] = static_cast<int32_t>(d[i]);
    }
    matvar_t* mv = nullptr;
    switch (v.cls) {
      case MAT_C_SINGLE:
        mv = Mat_VarCreate(v.name.c_str(), MAT_C_SINGLE, MAT_T_SINGLE, 2, dims, f.data(),
                           MAT_F_DONT_COPY_DATA);
        break;
      case MAT_C_INT16:
        mv = Mat_VarCreate(v.name.c_str(), MAT_C_INT16, MAT_T_INT16, 2, dims, i16.data(),
                           MAT_F_DONT_COPY_DATA);
        break;
      case MAT_C_INT32:
        mv = Mat_VarCreate(v.name.c_str(), MAT_C_INT32, MAT_T_INT32, 2, dims, i32.data(),
                           MAT_F_DONT_COPY_DATA);
        break;
      default:
        mv = Mat_VarCreate(v.name.c_str(), MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims, d.data(),
                           MAT_F_DONT_COPY_DATA);
    }
    if (!mv || Mat_VarWrite(mat, mv, compression) != 0) {
      Mat_Close(mat);
      throw std::runtime_error("matio cannot write variable " + v.name);
    }
    Mat_VarFree(mv);
  }
  Mat_Close(mat);
}

inline void WriteMatString(const std::string& path, mat_ft version, const std::string& name,
                           const std::string& text) {
  mat_t* mat = Mat_CreateVer(path.c_str(), nullptr, version);
  size_t dims[2] = {1, text.size()};
  std::string copy = text;
  matvar_t* mv = Mat_VarCreate(name.c_str(), MAT_C_CHAR, MAT_T_UINT8, 2, dims, copy.data(),
                               MAT_F_DONT_COPY_DATA);
  Mat_VarWrite(mat, mv, MAT_COMPRESSION_NONE);
  Mat_VarFree(mv);
  Mat_Close(mat);
}

// Writes frames x channels samples (row k = frame k) with the given libsndfile subtype.
inline void WriteWav(const std::string& path, int fs, const Eigen::MatrixXd& frames,
                     int subtype = SF_FORMAT_PCM_16) {
  SF_INFO info{};
  info.samplerate = fs;
  info.channels = static_cast<int>(frames.cols());
  info.format = SF_FORMAT_WAV | subtype;
  SNDFILE* sf = sf_open(path.c_str(), SFM_WRITE, &info);
  if (!sf) throw std::runtime_error(std::string("libsndfile: ") + sf_strerror(nullptr));
  // Exact integers for PCM: no normalisation on write, so values are the stored codes.
  if (subtype != SF_FORMAT_FLOAT && subtype != SF_FORMAT_DOUBLE) {
    sf_command(sf, SFC_SET_NORM_DOUBLE, nullptr, SF_FALSE);
  }
  std::vector<double> inter(static_cast<size_t>(frames.size()));
  for (Eigen::Index k = 0; k < frames.rows(); ++k) {
    for (Eigen::Index c = 0; c < frames.cols(); ++c) inter[k * frames.cols() + c] = frames(k, c);
  }
  sf_writef_double(sf, inter.data(), frames.rows());
  sf_close(sf);
}

// A reader of one recorded-data format refuses what is not in that format: a text file `text`
// written as `name` is not taken for the format by `looks_like`, and opening it is an error whose
// message contains `refusal`; opening the absent file `missing` is "<missing>: cannot open".
template <typename Reader>
void ExpectTextAndMissingFilesRefused(bool (*looks_like)(const std::string&),
                                      const std::string& name, const std::string& text,
                                      const std::string& refusal, const std::string& missing) {
  ScratchDir dir;
  WriteText(dir.File(name), text);
  EXPECT_FALSE(looks_like(dir.File(name)));
  EXPECT_THAT(ErrorOf([&] { Reader r(dir.File(name)); }), ::testing::HasSubstr(refusal));
  EXPECT_THAT(ErrorOf([&] { Reader r(dir.File(missing)); }),
              ::testing::HasSubstr(missing + ": cannot open"));
}

}  // namespace vibiso::testing
