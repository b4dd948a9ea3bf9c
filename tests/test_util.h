// Shared test helpers: one matrix comparison (absolute near zero, relative elsewhere), seeded
// random matrices, a check that a call throws the right kind of one-line error naming what is
// wrong (and ways to catch that error for a closer look), and a scratch directory that cleans up
// after itself.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/Core>
#include <cmath>
#include <filesystem>
#include <functional>
#include <random>
#include <string>

#include "vibiso/core/error.h"

namespace vibiso::testing {

constexpr double kPi = 3.14159265358979323846;

// |a - b| <= tol * max(1, |b|) element-wise: absolute for entries near zero, relative elsewhere.
template <typename A, typename B>
::testing::AssertionResult MatrixNear(const Eigen::MatrixBase<A>& a, const Eigen::MatrixBase<B>& b,
                                      double tol) {
  if (a.rows() != b.rows() || a.cols() != b.cols()) {
    return ::testing::AssertionFailure()
           << "shape " << a.rows() << "x" << a.cols() << " vs " << b.rows() << "x" << b.cols();
  }
  for (Eigen::Index j = 0; j < a.cols(); ++j) {
    for (Eigen::Index i = 0; i < a.rows(); ++i) {
      const double diff = std::abs(a(i, j) - b(i, j));
      const double scale = std::max(1.0, static_cast<double>(std::abs(b(i, j))));
      if (!(diff <= tol * scale)) {
        return ::testing::AssertionFailure() << "entry (" << i << "," << j << "): " << a(i, j)
                                             << " vs " << b(i, j) << " (tol " << tol << ")";
      }
    }
  }
  return ::testing::AssertionSuccess();
}

// A rows x cols matrix of draws from `dist`, filled column by column (the order fixes which
// entry each draw of a seeded generator lands in).
template <typename Distribution>
Eigen::MatrixXd RandomMatrix(Eigen::Index rows, Eigen::Index cols, Distribution dist,
                             std::mt19937_64& rng) {
  Eigen::MatrixXd x(rows, cols);
  for (Eigen::Index j = 0; j < cols; ++j) {
    for (Eigen::Index i = 0; i < rows; ++i) x(i, j) = dist(rng);
  }
  return x;
}

// Standard normal entries.
inline Eigen::MatrixXd RandomNormal(Eigen::Index rows, Eigen::Index cols, std::mt19937_64& rng) {
  return RandomMatrix(rows, cols, std::normal_distribution<double>(0.0, 1.0), rng);
}

// Entries uniform on [0, 1).
inline Eigen::MatrixXd RandomUniform(Eigen::Index rows, Eigen::Index cols, std::mt19937_64& rng) {
  return RandomMatrix(rows, cols, std::uniform_real_distribution<double>(0.0, 1.0), rng);
}

// f() throws a vibiso::Error of `kind` whose one-line message contains `naming` and every one of
// `more`.
template <typename F, typename... More>
void ExpectErrorNaming(F&& f, ErrorKind kind, const std::string& naming, const More&... more) {
  try {
    f();
    ADD_FAILURE() << "no error thrown; expected one naming " << naming;
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), kind) << e.what();
    for (const std::string& name : {naming, std::string(more)...}) {
      EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
    }
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << "message must be one line";
  }
}

// The vibiso::Error that f() throws; a test failure (and an empty usage error) when none is.
inline Error CaughtFrom(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e;
  }
  ADD_FAILURE() << "no vibiso::Error thrown";
  return Error(ErrorKind::kUsage, "<nothing thrown>");
}

// The message of the vibiso::Error that f() throws (its kind in *kind), or "(no error)".
inline std::string ErrorOf(const std::function<void()>& f, ErrorKind* kind = nullptr) {
  try {
    f();
  } catch (const Error& e) {
    if (kind != nullptr) *kind = e.kind();
    return e.what();
  }
  return "(no error)";
}

// A fresh directory under the system temp dir, removed with everything in it at scope exit.
class ScratchDir {
 public:
  ScratchDir() {
    std::string tmpl = (std::filesystem::temp_directory_path() / "vibiso-test-XXXXXX").string();
    char* made = mkdtemp(tmpl.data());
    if (made == nullptr) throw std::runtime_error("mkdtemp failed");
    path_ = made;
  }
  ~ScratchDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  std::string File(const std::string& name) const { return (path_ / name).string(); }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

}  // namespace vibiso::testing
