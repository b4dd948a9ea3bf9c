// FIR model from an FRF: tap recovery, truncation error, NaN filling, simulation and response.
#include "vibiso/dsp/fir.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "dsp_test_util.h"
#include "test_util.h"
#include "vibiso/core/error.h"

namespace vibiso {
namespace {

using testing::CaughtFrom;
using testing::Convolve;
using testing::ExamplePlantTaps;
using testing::FirResponse;
using ::testing::HasSubstr;
using testing::MatrixNear;
using testing::RandomNormal;
using cd = std::complex<double>;

// Inverse real FFT of an exact DFT grid: the taps come back to a few eps (|g| <= 1, L <= 64).
constexpr double kGridTol = 1e-14;
// Left-out energy of an exactly recovered plant is rounding squared: ~(1e-16)^2 relative.
constexpr double kZeroTruncation = 1e-26;
// Energy fractions from taps accurate to kGridTol: a few eps relative.
constexpr double kEnergyTol = 1e-13;
// End to end through the burst-excited H1 estimate (exact up to rounding, ~1e-15 seen) and the
// IFFT: 1e-12 leaves three orders of margin.
constexpr double kEstimateTol = 1e-12;
// Direct convolution vs per-tap GEMM: the same products summed in another order.
constexpr double kConvolutionTol = 1e-13;
// Polar-form sums of 2..64 terms of size ~1: a few eps.
constexpr double kResponseTol = 1e-13;

// An FRF "estimate" holding the exact response of the taps on the L-point grid.
FrfEstimate ExactFrf(const std::vector<Eigen::MatrixXd>& g, Eigen::Index L, double fs) {
  FrfEstimate e;
  e.segment_length = L;
  e.segments = 1;
  e.fs = fs;
  e.frequency_hz.resize(L / 2 + 1);
  e.coherence = Eigen::MatrixXd::Ones(L / 2 + 1, g[0].rows());
  e.input_rcond = Eigen::VectorXd::Ones(L / 2 + 1);
  for (Eigen::Index j = 0; j <= L / 2; ++j) {
    e.frequency_hz(j) = j * fs / L;
    e.response.push_back(FirResponse(g, e.frequency_hz(j), fs));
  }
  return e;
}

TEST(FirFromFrf, RecoversTapsOfShortPlantFromExactGrid) {
  const auto g = ExamplePlantTaps();  // 4 taps
  for (Eigen::Index L : {32, 33}) {
    const FrfEstimate frf = ExactFrf(g, L, 200.0);
    for (int J : {4, 9, static_cast<int>(L)}) {
      const FirModel fir = FirFromFrf(frf, J);
      ASSERT_EQ(fir.length(), J);
      EXPECT_DOUBLE_EQ(fir.dt, 1.0 / 200.0);
      EXPECT_EQ(fir.filled_bins, 0);
      for (int j = 0; j < J; ++j) {
        const Eigen::MatrixXd expect = j < 4 ? g[j] : Eigen::MatrixXd::Zero(2, 2);
        EXPECT_TRUE(MatrixNear(fir.taps[j], expect, kGridTol)) << "L " << L << " tap " << j;
      }
      EXPECT_LT(fir.truncation_error.maxCoeff(), kZeroTruncation) << "L " << L << " J " << J;
    }
  }
}

TEST(FirFromFrf, TruncationErrorIsTheLeftOutEnergyFraction) {
  const auto g = ExamplePlantTaps();
  const FirModel fir = FirFromFrf(ExactFrf(g, 32, 1.0), 2);
  ASSERT_EQ(fir.length(), 2);
  for (int a = 0; a < 2; ++a) {
    for (int b = 0; b < 2; ++b) {
      double total = 0.0, tail = 0.0;
      for (int j = 0; j < 4; ++j) {
        total += g[j](a, b) * g[j](a, b);
        if (j >= 2) tail += g[j](a, b) * g[j](a, b);
      }
      EXPECT_NEAR(fir.truncation_error(a, b), tail / total, kEnergyTol) << a << b;
      EXPECT_GT(fir.truncation_error(a, b), 0.01);  // every pair loses real energy
    }
  }
  EXPECT_TRUE(MatrixNear(fir.taps[1], g[1], kGridTol));
}

TEST(FirFromFrf, RecoversTapsFromBurstExcitedEstimate) {
  std::mt19937_64 rng(31);
  const auto g = ExamplePlantTaps();
  const Eigen::Index L = 64, K = 30;
  Eigen::MatrixXd u = RandomNormal(L * K, 2, rng);
  for (Eigen::Index k = 0; k < K; ++k) u.middleRows(k * L + L - 3, 3).setZero();
  WelchOptions opt;
  opt.segment_length = L;
  opt.overlap = 0.0;
  opt.window = WindowKind::kRectangular;
  opt.remove_mean = false;
  const FirModel fir = FirFromFrf(EstimateFrf(Convolve(g, u), u, 10.0, opt), 6);
  for (int j = 0; j < 6; ++j) {
    const Eigen::MatrixXd expect = j < 4 ? g[j] : Eigen::MatrixXd::Zero(2, 2);
    EXPECT_TRUE(MatrixNear(fir.taps[j], expect, kEstimateTol)) << "tap " << j;
  }
  EXPECT_LT(fir.truncation_error.maxCoeff(), kEstimateTol);
}

TEST(FirFromFrf, FillsNonFiniteBinsByInterpolation) {
  // A pure gain plus a one-sample delay has H(f) = G0 + G1 e^{-i w}; with a pure gain G0 the
  // FRF is constant, which linear interpolation and end extrapolation reproduce exactly.
  std::vector<Eigen::MatrixXd> gain(1, Eigen::MatrixXd(1, 2));
  gain[0] << 0.7, -1.3;
  FrfEstimate frf = ExactFrf(gain, 16, 1.0);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (int j : {0, 3, 4, 8}) frf.response[j].setConstant(cd(nan, nan));  // DC, a run, Nyquist
  const FirModel fir = FirFromFrf(frf, 3);
  EXPECT_EQ(fir.filled_bins, 4);
  EXPECT_TRUE(MatrixNear(fir.taps[0], gain[0], kGridTol));
  EXPECT_TRUE(MatrixNear(fir.taps[1], Eigen::MatrixXd::Zero(1, 2), kGridTol));
  EXPECT_LT(fir.truncation_error.maxCoeff(), kZeroTruncation);
}

TEST(FirFromFrf, InterpolatesALinearRunExactly) {
  // Interior bins filled between finite neighbours take the straight line between them: set
  // bins 2..4 of a real FRF that is linear in f there, and the IFFT matches the untouched FRF.
  FrfEstimate frf = ExactFrf(std::vector<Eigen::MatrixXd>(1, Eigen::MatrixXd::Ones(1, 1)), 16, 1.0);
  for (int j = 0; j <= 8; ++j) frf.response[j](0, 0) = cd(1.0 + 0.25 * j, 0.0);
  FrfEstimate holed = frf;
  for (int j : {2, 3, 4}) holed.response[j](0, 0) = cd(NAN, 0.0);
  const FirModel a = FirFromFrf(frf, 16), b = FirFromFrf(holed, 16);
  EXPECT_EQ(b.filled_bins, 3);
  for (int j = 0; j < 16; ++j) EXPECT_NEAR(b.taps[j](0, 0), a.taps[j](0, 0), kGridTol);
}

TEST(FirFromFrf, TapsOutsideOneToLAreUsageErrors) {
  const FrfEstimate frf = ExactFrf(ExamplePlantTaps(), 32, 1.0);
  for (int J : {0, -1, 33}) {
    const Error e = CaughtFrom([&] { FirFromFrf(frf, J); });
    EXPECT_EQ(e.kind(), ErrorKind::kUsage);
    EXPECT_THAT(e.what(), HasSubstr("taps must be in [1, segment_length = 32]"));
  }
  EXPECT_NO_THROW(FirFromFrf(frf, 1));
  EXPECT_NO_THROW(FirFromFrf(frf, 32));
}

TEST(FirFromFrf, EmptyOrAllButOneNonFiniteEstimateIsInputError) {
  Error e = CaughtFrom([] { FirFromFrf(FrfEstimate(), 4); });
  EXPECT_EQ(e.kind(), ErrorKind::kInput);
  EXPECT_THAT(e.what(), HasSubstr("empty"));
  FrfEstimate frf = ExactFrf(ExamplePlantTaps(), 8, 1.0);
  for (int j = 1; j <= 4; ++j) frf.response[j](1, 0) = cd(NAN, NAN);
  e = CaughtFrom([&] { FirFromFrf(frf, 4); });
  EXPECT_EQ(e.kind(), ErrorKind::kInput);
  EXPECT_THAT(e.what(), HasSubstr("1 finite bin(s) of 5"));
}

TEST(SimulateFir, EqualsDirectConvolution) {
  std::mt19937_64 rng(32);
  FirModel fir;
  fir.dt = 0.01;
  for (int j = 0; j < 7; ++j) fir.taps.push_back(RandomNormal(2, 3, rng));
  const Eigen::MatrixXd u = RandomNormal(200, 3, rng);
  EXPECT_TRUE(MatrixNear(SimulateFir(fir, u), Convolve(fir.taps, u), kConvolutionTol));
  // A record shorter than the model.
  const Eigen::MatrixXd u_short = u.topRows(4);
  EXPECT_TRUE(MatrixNear(SimulateFir(fir, u_short), Convolve(fir.taps, u_short), kConvolutionTol));
}

TEST(SimulateFir, WrongInputWidthIsInputError) {
  FirModel fir;
  fir.dt = 1.0;
  fir.taps.assign(2, Eigen::MatrixXd::Ones(2, 3));
  const Error e = CaughtFrom([&] { SimulateFir(fir, Eigen::MatrixXd::Ones(10, 2)); });
  EXPECT_EQ(e.kind(), ErrorKind::kInput);
  EXPECT_THAT(e.what(), HasSubstr("u has 2 columns but the FIR model has 3 inputs"));
}

TEST(FirFrequencyResponse, MatchesClosedFormAtQuarterSampleRate) {
  // e^{-i 2 pi (fs/4) j dt} = (-i)^j: H = G0 - i G1 - G2.
  FirModel fir;
  fir.dt = 1.0 / 40.0;
  fir.taps = {Eigen::MatrixXd::Constant(1, 1, 2.0), Eigen::MatrixXd::Constant(1, 1, 3.0),
              Eigen::MatrixXd::Constant(1, 1, 0.5)};
  EXPECT_LT(std::abs(FirFrequencyResponse(fir, 10.0)(0, 0) - cd(1.5, -3.0)), kResponseTol);
  EXPECT_LT(std::abs(FirFrequencyResponse(fir, 0.0)(0, 0) - cd(5.5, 0.0)), kResponseTol);
}

TEST(FirFrequencyResponse, FullLengthModelReproducesTheFrfGrid) {
  // J = L keeps every IDFT sample, so the FIR's DFT is the (Hermitian-extended) FRF itself.
  std::mt19937_64 rng(33);
  const Eigen::Index L = 64;
  FrfEstimate frf = ExactFrf(ExamplePlantTaps(), L, 50.0);
  for (Eigen::Index j = 0; j <= L / 2; ++j) {
    const Eigen::MatrixXd re = RandomNormal(2, 2, rng), im = RandomNormal(2, 2, rng);
    frf.response[j] = re.cast<cd>() + cd(0.0, 1.0) * im.cast<cd>();
    if (j == 0 || j == L / 2) frf.response[j] = re.cast<cd>();  // real at DC and Nyquist
  }
  const FirModel fir = FirFromFrf(frf, static_cast<int>(L));
  for (Eigen::Index j = 0; j <= L / 2; ++j) {
    EXPECT_TRUE(
        MatrixNear(FirFrequencyResponse(fir, frf.frequency_hz(j)), frf.response[j], kResponseTol))
        << "bin " << j;
  }
}

TEST(FirFrequencyResponse, EmptyModelIsInputError) {
  const Error e = CaughtFrom([] { FirFrequencyResponse(FirModel(), 1.0); });
  EXPECT_EQ(e.kind(), ErrorKind::kInput);
}

}  // namespace
}  // namespace vibiso
