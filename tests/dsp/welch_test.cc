// Welch spectra: scipy reference values, Parseval, white-noise variance, a bin-centred sinusoid.
//
// The scipy reference is tests/dsp/reference/welch_reference.txt, regenerated from the repository
// root with
//   /usr/bin/python3 tests/dsp/reference/welch_reference.py >
//   tests/dsp/reference/welch_reference.txt
#include "vibiso/dsp/welch.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <fstream>
#include <functional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "dsp_test_util.h"
#include "vibiso/core/error.h"

namespace vibiso {
namespace {

using ::testing::HasSubstr;
using cd = std::complex<double>;
using testing::CaughtFrom;
using testing::RandomNormal;

// FFTW vs scipy's pocketfft on 15..32-point segments, and the parsed %.17g text: both round to a
// few eps of the segment's energy, so |S_ab - ref| <= 1e-12 sqrt(S_aa S_bb) (the Cauchy-Schwarz
// bound on |S_ab|) leaves three orders of margin.
constexpr double kScipyTol = 1e-12;
// Parseval is an identity between two sums of the same K L products: a few eps times L.
constexpr double kParsevalTol = 1e-12;
// Direct O(L^2) DFT in the test vs FFTW: a few eps relative to the bin scale.
constexpr double kDirectDftTol = 1e-12;
// The white-noise estimate is a weighted mean of x(n)^2, with standard deviation
// sigma^2 sqrt(2 sum omega(n)^2) (Gaussian x, weights omega computed in the test): 5 standard
// deviations fail a correct implementation with probability < 1e-6.
constexpr double kWhiteNoiseSigmas = 5.0;
// A bin-centred sinusoid through a periodic Hann window: closed-form bins up to rounding.
constexpr double kSinusoidTol = 1e-12;
// Bins other than k0 - 1 .. k0 + 1 get exactly no Hann leakage; rounding leaves ~eps^2 relative.
constexpr double kLeakageFloor = 1e-20;

// The signal of welch_reference.py, bit for bit (integer arithmetic, one division, one addition).
Eigen::MatrixXd TestSignal() {
  Eigen::MatrixXd x(96, 2);
  for (int a = 0; a < 2; ++a) {
    for (int n = 0; n < 96; ++n) {
      const long k = (7919L * (a + 1) * n + 13L * a * a + 5) % 1009;
      x(n, a) = static_cast<double>(k) / 1009.0 - 0.5 + 0.75 * (a + 1);
    }
  }
  return x;
}

struct ReferenceCase {
  WindowKind window;
  Eigen::Index nperseg = 0, noverlap = 0;
  bool remove_mean = false;
  std::vector<double> f;
  std::vector<Eigen::Matrix2cd> s;
};

std::vector<ReferenceCase> ReadReference() {
  const std::string path = std::string(VIBISO_DSP_REFERENCE_DIR) + "/welch_reference.txt";
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << "cannot open " << path;
  std::vector<ReferenceCase> cases;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream s(line);
    if (line.rfind("case ", 0) == 0) {
      std::string tag, window;
      int remove_mean = 0;
      ReferenceCase c;
      s >> tag >> window >> c.nperseg >> c.noverlap >> remove_mean;
      c.window = WindowKindFromString(window, path);
      c.remove_mean = remove_mean != 0;
      cases.push_back(c);
      continue;
    }
    int j = 0;
    double f = 0, v[6];
    s >> j >> f;
    for (double& x : v) s >> x;
    EXPECT_FALSE(s.fail()) << "bad line in " << path << ": " << line;
    Eigen::Matrix2cd m;
    m(0, 0) = cd(v[0], v[1]);
    m(0, 1) = cd(v[2], v[3]);
    m(1, 0) = std::conj(m(0, 1));
    m(1, 1) = cd(v[4], v[5]);
    cases.back().f.push_back(f);
    cases.back().s.push_back(m);
  }
  return cases;
}

TEST(WelchCrossSpectra, MatchesScipyCsdReference) {
  const std::vector<ReferenceCase> cases = ReadReference();
  ASSERT_EQ(cases.size(), 4u);
  const Eigen::MatrixXd x = TestSignal();
  for (const ReferenceCase& c : cases) {
    WelchOptions opt;
    opt.segment_length = c.nperseg;
    opt.overlap = static_cast<double>(c.noverlap) / static_cast<double>(c.nperseg);
    opt.window = c.window;
    opt.remove_mean = c.remove_mean;
    const CrossSpectra s = WelchCrossSpectra(x, 250.0, opt);
    const std::string label = ToString(c.window) + " L " + std::to_string(c.nperseg);
    ASSERT_EQ(s.frequency_hz.size(), static_cast<Eigen::Index>(c.f.size())) << label;
    EXPECT_EQ(s.segments, 1 + (96 - c.nperseg) / (c.nperseg - c.noverlap)) << label;
    for (std::size_t j = 0; j < c.f.size(); ++j) {
      EXPECT_NEAR(s.frequency_hz(j), c.f[j], 1e-12 * 125.0) << label;
      const Eigen::Matrix2cd& ref = c.s[j];
      for (int a = 0; a < 2; ++a) {
        for (int b = 0; b < 2; ++b) {
          const double scale = std::sqrt(ref(a, a).real() * ref(b, b).real());
          EXPECT_LE(std::abs(s.matrix[j](a, b) - ref(a, b)), kScipyTol * scale)
              << label << " bin " << j << " S" << a << b << ": " << s.matrix[j](a, b) << " vs "
              << ref(a, b);
        }
      }
    }
  }
}

// Straightforward Welch from the definition in welch.h, with an O(L^2) DFT per segment.
std::vector<Eigen::MatrixXcd> DirectWelch(const Eigen::MatrixXd& x, double fs, Eigen::Index L,
                                          Eigen::Index D, WindowKind kind, bool remove_mean) {
  const Eigen::VectorXd w = MakeWindow(kind, L);
  const Eigen::Index K = 1 + (x.rows() - L) / D, F = L / 2 + 1, c = x.cols();
  std::vector<Eigen::MatrixXcd> s(F, Eigen::MatrixXcd::Zero(c, c));
  for (Eigen::Index k = 0; k < K; ++k) {
    Eigen::MatrixXd seg = x.middleRows(k * D, L);
    if (remove_mean) seg.rowwise() -= seg.colwise().mean();
    seg = w.asDiagonal() * seg;
    for (Eigen::Index j = 0; j < F; ++j) {
      Eigen::VectorXcd X = Eigen::VectorXcd::Zero(c);
      for (Eigen::Index n = 0; n < L; ++n) {
        X += std::polar(1.0, -2.0 * M_PI * static_cast<double>(j * n % L) / L) *
             seg.row(n).transpose().cast<cd>();
      }
      s[j] += X.conjugate() * X.transpose();
    }
  }
  for (Eigen::Index j = 0; j < F; ++j) {
    const bool single = j == 0 || (L % 2 == 0 && j == L / 2);
    s[j] *= (single ? 1.0 : 2.0) / (fs * w.squaredNorm() * K);
  }
  return s;
}

TEST(WelchCrossSpectra, MatchesDirectDftOverManyBatchesOfSegments) {
  // K = 150 segments: more than one gather batch (64), with a partial last batch, and a tail of
  // 5 samples that fills no segment.
  std::mt19937_64 rng(3);
  const Eigen::Index L = 20, D = 15, K = 150;
  const Eigen::MatrixXd x = RandomNormal(L + (K - 1) * D + 5, 3, rng);
  WelchOptions opt;
  opt.segment_length = L;
  opt.overlap = 0.25;
  opt.window = WindowKind::kHamming;
  const CrossSpectra s = WelchCrossSpectra(x, 2.0, opt);
  ASSERT_EQ(s.segments, K);
  const std::vector<Eigen::MatrixXcd> ref = DirectWelch(x, 2.0, L, D, opt.window, true);
  for (Eigen::Index j = 0; j < L / 2 + 1; ++j) {
    const double scale = ref[j].diagonal().real().maxCoeff();
    EXPECT_LE((s.matrix[j] - ref[j]).cwiseAbs().maxCoeff(), kDirectDftTol * scale) << "bin " << j;
  }
}

TEST(WelchCrossSpectra, MatrixIsExactlyHermitianWithRealDiagonal) {
  std::mt19937_64 rng(4);
  const Eigen::MatrixXd x = RandomNormal(4096, 4, rng);
  WelchOptions opt;
  opt.segment_length = 256;
  const CrossSpectra s = WelchCrossSpectra(x, 1.0, opt);
  for (const Eigen::MatrixXcd& m : s.matrix) {
    EXPECT_EQ(m, m.adjoint().eval());
    EXPECT_EQ(m.diagonal().imag(), Eigen::VectorXd::Zero(4));
  }
}

// The power of column 0 of x from its Welch spectrum (default window, segments of L, no mean
// removal), with what the time-domain side needs: the squared window and the segment step.
struct SpectralPower {
  CrossSpectra s;
  double power = 0.0;  // sum_j S_00(f_j) fs / L
  Eigen::VectorXd w2;
  Eigen::Index step = 0;
};

SpectralPower PowerOf(const Eigen::MatrixXd& x, double fs, Eigen::Index L) {
  WelchOptions opt;
  opt.segment_length = L;
  opt.remove_mean = false;
  SpectralPower p;
  p.s = WelchCrossSpectra(x, fs, opt);
  for (const Eigen::MatrixXcd& m : p.s.matrix) p.power += m(0, 0).real() * fs / L;
  p.w2 = MakeWindow(opt.window, L).array().square();
  p.step = opt.SegmentStepFor(L);
  return p;
}

TEST(WelchCrossSpectra, ParsevalHoldsForEvenAndOddSegmentLengths) {
  // sum_j S_aa(f_j) fs / L equals the window-weighted mean square
  //   (1/K) sum_k sum_n w(n)^2 x(kD + n)^2 / sum_n w(n)^2   (no mean removal).
  std::mt19937_64 rng(5);
  const Eigen::MatrixXd x = RandomNormal(3000, 1, rng);
  const double fs = 800.0;
  for (Eigen::Index L : {256, 255}) {
    const SpectralPower p = PowerOf(x, fs, L);
    double temporal = 0.0;
    for (Eigen::Index k = 0; k < p.s.segments; ++k) {
      temporal += p.w2.dot(x.col(0).segment(k * p.step, L).array().square().matrix());
    }
    temporal /= p.w2.sum() * p.s.segments;
    EXPECT_NEAR(p.power, temporal, kParsevalTol * temporal) << "L " << L;
  }
}

TEST(WelchCrossSpectra, WhiteNoisePowerEqualsVarianceWithinStatisticalError) {
  std::mt19937_64 rng(6);
  const double sigma = 2.5, fs = 1000.0;
  const Eigen::Index N = 1 << 15, L = 256;
  const Eigen::MatrixXd x = sigma * RandomNormal(N, 1, rng);
  const SpectralPower p = PowerOf(x, fs, L);
  const CrossSpectra& s = p.s;
  const double power = p.power;
  // The estimate is sum_n omega(n) x(n)^2 with the weights below; for Gaussian white x its mean
  // is sigma^2 (weights sum to 1) and its variance 2 sigma^4 sum omega^2.
  Eigen::VectorXd omega = Eigen::VectorXd::Zero(N);
  for (Eigen::Index k = 0; k < s.segments; ++k) {
    omega.segment(k * p.step, L) += p.w2 / (p.w2.sum() * s.segments);
  }
  ASSERT_NEAR(omega.sum(), 1.0, 1e-12);
  const double sd = sigma * sigma * std::sqrt(2.0 * omega.squaredNorm());
  EXPECT_NEAR(power, sigma * sigma, kWhiteNoiseSigmas * sd) << "sd " << sd;
  // And the density is flat: the mean over bins 1 .. L/2-1 is 2 sigma^2 / fs.
  double mean_density = 0.0;
  for (Eigen::Index j = 1; j < L / 2; ++j) mean_density += s.matrix[j](0, 0).real();
  mean_density /= (L / 2 - 1);
  EXPECT_NEAR(mean_density, 2.0 * sigma * sigma / fs, kWhiteNoiseSigmas * 2.0 * sd / fs);
}

TEST(WelchCrossSpectra, BinCentredSinusoidHasClosedFormPeak) {
  const double fs = 512.0, A = 3.0, phase = 0.7;
  const Eigen::Index L = 128, k0 = 20, N = 4096;
  Eigen::MatrixXd x(N, 1);
  for (Eigen::Index n = 0; n < N; ++n) {
    x(n, 0) = A * std::sin(2.0 * M_PI * k0 * static_cast<double>(n) / L + phase);
  }
  WelchOptions opt;
  opt.segment_length = L;  // Hann, 50 %, mean removed (the mean of whole periods is 0)
  const CrossSpectra s = WelchCrossSpectra(x, fs, opt);
  Eigen::VectorXd p(L / 2 + 1);
  for (Eigen::Index j = 0; j <= L / 2; ++j) p(j) = s.matrix[j](0, 0).real();
  Eigen::Index peak = 0;
  p.maxCoeff(&peak);
  EXPECT_EQ(peak, k0);
  EXPECT_NEAR(s.frequency_hz(peak), k0 * fs / L, 1e-12);
  // |X(k0)| = (A/2) sum w = A L / 4, so S(k0) = 2 (A L / 4)^2 / (fs 3L/8) = A^2 L / (3 fs).
  EXPECT_NEAR(p(k0), A * A * L / (3.0 * fs), kSinusoidTol * p(k0));
  // The three bins the Hann main lobe covers carry the whole power A^2 / 2.
  EXPECT_NEAR(p.segment(k0 - 1, 3).sum() * fs / L, A * A / 2.0, kSinusoidTol * A * A);
  for (Eigen::Index j = 0; j <= L / 2; ++j) {
    if (std::abs(j - k0) > 1) {
      EXPECT_LT(p(j), kLeakageFloor * p(k0)) << "bin " << j;
    }
  }
}

TEST(WelchOptions, AutomaticSegmentLengthIsPowerOfTwoWithEightAverages) {
  WelchOptions opt;                           // segment_length = 0
  EXPECT_EQ(opt.SegmentLengthFor(1000), 64);  // largest 2^k <= 125
  EXPECT_EQ(opt.SegmentLengthFor(1024), 128);
  EXPECT_EQ(opt.SegmentLengthFor(100), 16);  // the 16-sample floor
  EXPECT_EQ(opt.SegmentsFor(1000), 30);      // 1 + floor((1000 - 64) / 32)
  EXPECT_THROW(opt.SegmentLengthFor(10), Error);
  opt.segment_length = 100;
  opt.overlap = 0.0;
  EXPECT_EQ(opt.SegmentStepFor(100), 100);
  EXPECT_EQ(opt.SegmentsFor(1000), 10);
  opt.overlap = 0.999;  // rounds to a full overlap; the hop stays one sample
  EXPECT_EQ(opt.SegmentStepFor(100), 1);
}

TEST(WelchCrossSpectra, BadOptionsAreUsageErrorsNamingTheOption) {
  const Eigen::MatrixXd x = Eigen::MatrixXd::Ones(100, 1);
  WelchOptions opt;
  opt.overlap = 1.0;
  Error e = CaughtFrom([&] { WelchCrossSpectra(x, 1.0, opt); });
  EXPECT_EQ(e.kind(), ErrorKind::kUsage);
  EXPECT_THAT(e.what(), HasSubstr("overlap"));
  opt.overlap = 0.5;
  opt.segment_length = 1;
  e = CaughtFrom([&] { WelchCrossSpectra(x, 1.0, opt); });
  EXPECT_EQ(e.kind(), ErrorKind::kUsage);
  EXPECT_THAT(e.what(), HasSubstr("segment_length"));
  opt.segment_length = 101;
  e = CaughtFrom([&] { WelchCrossSpectra(x, 1.0, opt); });
  EXPECT_EQ(e.kind(), ErrorKind::kUsage);
  EXPECT_THAT(e.what(), HasSubstr("segment_length = 101 exceeds the record length of 100"));
}

TEST(WelchCrossSpectra, BadDataAreInputErrorsNamingTheData) {
  Eigen::MatrixXd x = Eigen::MatrixXd::Ones(100, 2);
  x(42, 1) = std::nan("");
  WelchOptions opt;
  opt.segment_length = 32;
  Error e = CaughtFrom([&] { WelchCrossSpectra(x, 1.0, opt); });
  EXPECT_EQ(e.kind(), ErrorKind::kInput);
  EXPECT_THAT(e.what(), HasSubstr("column 1 has a non-finite value at sample 42"));
  e = CaughtFrom([&] { WelchCrossSpectra(Eigen::MatrixXd(100, 0), 1.0, opt); });
  EXPECT_EQ(e.kind(), ErrorKind::kInput);
  EXPECT_THAT(e.what(), HasSubstr("0 columns"));
  e = CaughtFrom([&] { WelchCrossSpectra(Eigen::MatrixXd::Ones(100, 1), 0.0, opt); });
  EXPECT_EQ(e.kind(), ErrorKind::kInput);
  EXPECT_THAT(e.what(), HasSubstr("fs"));
}

}  // namespace
}  // namespace vibiso
