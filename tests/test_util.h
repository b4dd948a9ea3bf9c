// Shared test helpers: one matrix comparison (absolute near zero, relative elsewhere), a check
// that a call throws the right kind of one-line error naming what is wrong, and a scratch
// directory that cleans up after itself.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/Core>
#include <cmath>
#include <filesystem>
#include <string>

#include "vibiso/core/error.h"

namespace vibiso::testing {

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

// f() throws a vibiso::Error of `kind` whose one-line message contains `naming`.
template <typename F>
void ExpectErrorNaming(F&& f, ErrorKind kind, const std::string& naming) {
  try {
    f();
    ADD_FAILURE() << "no error thrown; expected one naming " << naming;
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), kind) << e.what();
    EXPECT_NE(std::string(e.what()).find(naming), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << "message must be one line";
  }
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
