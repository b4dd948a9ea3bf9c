#include "vibiso/dsp/real_fft.h"

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <complex>
#include <random>

#include "test_util.h"
#include "vibiso/core/error.h"

namespace vibiso {
namespace {

using testing::RandomNormal;

// FFTW against a direct O(n^2) DFT in double precision: rounding of sums of n terms of size 1.
constexpr double kDftTol = 1e-12;
// Inverse(Forward(x)) = x: two transforms' rounding.
constexpr double kRoundTripTol = 1e-13;

Eigen::MatrixXcd DirectDft(const Eigen::MatrixXd& x) {
  const int n = static_cast<int>(x.rows());
  Eigen::MatrixXcd X = Eigen::MatrixXcd::Zero(n / 2 + 1, x.cols());
  for (int k = 0; k <= n / 2; ++k) {
    for (int t = 0; t < n; ++t) {
      const double w = -2.0 * M_PI * k * t / n;
      X.row(k) +=
          std::complex<double>(std::cos(w), std::sin(w)) * x.row(t).cast<std::complex<double>>();
    }
  }
  return X;
}

TEST(RealFft, ForwardMatchesDirectDftForEvenAndOddLengths) {
  std::mt19937_64 rng(11);
  for (int n : {1, 2, 7, 16, 45}) {
    const Eigen::MatrixXd x = RandomNormal(n, 3, rng);
    RealFft fft(n, 3);
    ASSERT_EQ(fft.bins(), n / 2 + 1);
    Eigen::MatrixXcd X(fft.bins(), 3);
    fft.Forward(x, X);
    const Eigen::MatrixXcd ref = DirectDft(x);
    EXPECT_TRUE(testing::MatrixNear(X.real(), ref.real(), kDftTol * n)) << "n = " << n;
    EXPECT_TRUE(testing::MatrixNear(X.imag(), ref.imag(), kDftTol * n)) << "n = " << n;
  }
}

TEST(RealFft, InverseUndoesForward) {
  std::mt19937_64 rng(12);
  for (int n : {2, 9, 40}) {
    const Eigen::MatrixXd x = RandomNormal(n, 4, rng);
    RealFft fft(n, 4);
    Eigen::MatrixXcd X(fft.bins(), 4);
    Eigen::MatrixXd back(n, 4);
    fft.Forward(x, X);
    fft.Inverse(X, back);
    EXPECT_TRUE(testing::MatrixNear(back, x, kRoundTripTol)) << "n = " << n;
  }
}

TEST(RealFft, InverseIgnoresImaginaryPartsOfRealBins) {
  RealFft fft(8, 1);
  Eigen::MatrixXcd X = Eigen::MatrixXcd::Zero(5, 1);
  X(0, 0) = {8.0, 5.0};  // DC 1 with a spurious imaginary part
  X(4, 0) = {0.0, 3.0};  // Nyquist: imaginary part only, ignored
  Eigen::MatrixXd x(8, 1);
  fft.Inverse(X, x);
  EXPECT_TRUE(testing::MatrixNear(x, Eigen::MatrixXd::Ones(8, 1), kRoundTripTol));
}

TEST(RealFft, RejectsNonPositiveSizes) {
  EXPECT_THROW(RealFft(0, 1), Error);
  EXPECT_THROW(RealFft(4, 0), Error);
}

}  // namespace
}  // namespace vibiso
