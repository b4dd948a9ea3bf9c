#include "vibiso/ident/lines.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "files/ingest_test_util.h"
#include "test_util.h"
#include "vibiso/core/error.h"
#include "vibiso/dsp/envelope.h"

namespace vibiso {
namespace {

using testing::ExpectErrorNaming;

constexpr double kLinesTestPi = 3.141592653589793238462643383280;
// A fitted frequency within this many of its standard errors of the truth: for Gaussian errors
// 4 sigma is exceeded with probability 6e-5 per line (the seeds are fixed, so a pass is
// reproducible, but a wrong standard error by a factor 2 would fail it at once).
constexpr double kSeBound = 4.0;
// Reported frequency standard errors against the Cramer-Rao bound of a tone in white noise
// (tone_fit.h): the noise estimate from the residual and the other tones' cross terms move it
// by a few per cent; 20 % also covers the 0.4 % of the residual-variance scatter many times.
constexpr double kCrbRel = 0.2;
// Resonance damping from a Lorentzian fitted to a noisy Welch PSD (18 averages: each bin's PSD
// scatters by ~25 %) and the quadrature correction for the window: 25 %. Measured over seeds
// 1-8 of this record: 0.80 .. 1.14 times zeta (mean 0.91; the floor's median window holds some
// of the resonance, which narrows it a little).
constexpr double kDampingRel = 0.25;
// A resonance's centre (the middle of its half-power band, 2 zeta fn wide) within this fraction
// of zeta fn: the same scatter moves each edge by a fraction of a bin (0.24 zeta fn here).
constexpr double kCentreRel = 0.5;
// Half-power (3 dB) widths of |W(f)|^2 in bins, as tabulated by Harris (1978), "On the use of
// windows for harmonic analysis with the discrete Fourier transform", Proc. IEEE 66(1), Table
// I, to the table's two decimals.
constexpr double kHarrisTableTol = 0.006;
// The CWRU outer-race fault: BPFO over the shaft frequency from the bearing's geometry
// (SKF 6205-2RS JEM: 9 balls, d = 0.3126 in, D = 1.537 in, contact angle 0), and how far the
// measured ratio may sit from it: the kinematic formula assumes rolling without slip
// (measured here: +0.33 %); 1 % is well inside the 1-2 % slip a bearing can show and far
// tighter than the ratio of any other bearing frequency (BPFI / f_r = 5.42, BSF / f_r = 2.36).
constexpr double kBpfoOverShaft = 4.5 * (1.0 - 0.3126 / 1.537);
constexpr double kBpfoRel = 0.01;

// Independent-phase tones plus white noise of standard deviation sigma.
struct TestTone {
  double f, a;
};
Eigen::VectorXd Tones(Eigen::Index n, double fs, const std::vector<TestTone>& tones, double sigma,
                      unsigned seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, sigma);
  std::uniform_real_distribution<double> phase(-kLinesTestPi, kLinesTestPi);
  Eigen::VectorXd x(n);
  for (Eigen::Index k = 0; k < n; ++k) x(k) = noise(rng);
  for (const TestTone& t : tones) {
    const double p = phase(rng);
    for (Eigen::Index k = 0; k < n; ++k) {
      x(k) += t.a * std::cos(2.0 * kLinesTestPi * t.f * static_cast<double>(k) / fs + p);
    }
  }
  return x;
}

// White noise through a discrete resonance with poles r e^{+-i w}: r = exp(-zeta wn / fs),
// w = wd / fs. Its half-power bandwidth is 2 zeta fn to first order in zeta.
Eigen::VectorXd Resonance(Eigen::Index n, double fs, double fn, double zeta, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  const double wn = 2.0 * kLinesTestPi * fn;
  const double r = std::exp(-zeta * wn / fs);
  const double w = wn * std::sqrt(1.0 - zeta * zeta) / fs;
  Eigen::VectorXd y = Eigen::VectorXd::Zero(n);
  double y1 = 0.0, y2 = 0.0;
  for (Eigen::Index k = 0; k < n; ++k) {
    const double v = 2.0 * r * std::cos(w) * y1 - r * r * y2 + noise(rng);
    y(k) = v;
    y2 = y1;
    y1 = v;
  }
  return y;
}

const SpectralPeak* Nearest(const LineSearchResult& r, double f) {
  const SpectralPeak* best = nullptr;
  for (const SpectralPeak& p : r.peaks) {
    if (!best || std::abs(p.frequency_hz - f) < std::abs(best->frequency_hz - f)) best = &p;
  }
  return best;
}

TEST(FindLines, SeparatesTwoHarmonicFamiliesInNoise) {
  const double fs = 1000.0, sigma = 0.5;
  const Eigen::Index n = 40000;
  // Family A: 23.7 Hz and harmonics 2, 3; family B: 61.3 Hz and harmonic 2. No member of one
  // family is within many tolerances of a harmonic of the other.
  const std::vector<TestTone> tones = {
      {23.7, 1.0}, {47.4, 0.5}, {71.1, 0.3}, {61.3, 0.8}, {122.6, 0.4}};
  const Eigen::VectorXd x = Tones(n, fs, tones, sigma, 11);
  const LineSearchResult r = FindLines(x, fs, LineSearchOptions{});
  ASSERT_EQ(r.peaks.size(), tones.size());
  for (const TestTone& t : tones) {
    const SpectralPeak* p = Nearest(r, t.f);
    ASSERT_NE(p, nullptr);
    SCOPED_TRACE(t.f);
    EXPECT_EQ(p->kind, PeakKind::kLine);
    EXPECT_TRUE(p->refined);
    EXPECT_LT(std::abs(p->frequency_hz - t.f), kSeBound * p->frequency_se_hz);
    EXPECT_LT(std::abs(p->amplitude - t.a), kSeBound * p->amplitude_se);
    // Cramer-Rao bound for one tone in white noise (Kay 1993, sec. 3.7).
    const double crb = std::sqrt(24.0 * sigma * sigma * fs * fs /
                                 (std::pow(2.0 * kLinesTestPi, 2) * std::pow(n, 3) * t.a * t.a));
    EXPECT_NEAR(p->frequency_se_hz / crb, 1.0, kCrbRel);
  }
  ASSERT_EQ(r.families.size(), 2u);
  const LineFamily& a = r.families[0];
  const LineFamily& b = r.families[1];
  EXPECT_LT(std::abs(a.fundamental_hz - 23.7), kSeBound * a.fundamental_se_hz);
  EXPECT_LT(std::abs(b.fundamental_hz - 61.3), kSeBound * b.fundamental_se_hz);
  EXPECT_EQ(a.harmonics, (std::vector<int>{1, 2, 3}));
  EXPECT_EQ(b.harmonics, (std::vector<int>{1, 2}));
  EXPECT_EQ(Nearest(r, 122.6)->family, 1);
  EXPECT_EQ(Nearest(r, 122.6)->harmonic, 2);
  EXPECT_EQ(Nearest(r, 71.1)->family, 0);
  EXPECT_EQ(Nearest(r, 71.1)->harmonic, 3);
}

TEST(FindLines, CallsALightlyDampedResonanceAResonanceAndATonesALine) {
  const double fs = 1000.0, fn = 100.0, zeta = 0.01;
  const Eigen::Index n = 40000;
  const Eigen::VectorXd x = Resonance(n, fs, fn, zeta, 5) + Tones(n, fs, {{300.0, 2.0}}, 0.0, 6);
  const LineSearchResult r = FindLines(x, fs, LineSearchOptions{});
  const SpectralPeak* res = Nearest(r, fn);
  ASSERT_NE(res, nullptr);
  EXPECT_EQ(res->kind, PeakKind::kResonance);
  EXPECT_NEAR(res->frequency_hz, fn, kCentreRel * zeta * fn);
  EXPECT_NEAR(res->damping / zeta, 1.0, kDampingRel);
  EXPECT_EQ(res->family, -1);
  const SpectralPeak* line = Nearest(r, 300.0);
  EXPECT_EQ(line->kind, PeakKind::kLine);
  EXPECT_LT(line->width_ratio, 1.3);  // the window's own width, to interpolation error
  // Only these two features: the resonance's skirts are not reported as further peaks.
  EXPECT_EQ(r.peaks.size(), 2u);
}

// Impacts at a repetition rate f_rep with independent timing jitter (a standard deviation of
// jitter / f_rep per impact), each ringing a resonance fn, zeta, plus white noise: the
// signature of a localised bearing fault (Randall & Antoni 2011, sec. 2).
Eigen::VectorXd Impacts(Eigen::Index n, double fs, double f_rep, double jitter, double fn,
                        double zeta, double sigma, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  Eigen::VectorXd y(n);
  for (Eigen::Index k = 0; k < n; ++k) y(k) = sigma * gauss(rng);
  const double wn = 2.0 * kLinesTestPi * fn, decay = zeta * wn;
  const double wd = wn * std::sqrt(1.0 - zeta * zeta);
  const double ring_s = 12.0 / decay;  // e^-12 after this
  const double duration = static_cast<double>(n) / fs;
  for (int i = 0;; ++i) {
    const double t0 = i / f_rep + jitter / f_rep * gauss(rng);
    if (t0 > duration) break;
    const Eigen::Index k0 =
        std::max<Eigen::Index>(0, static_cast<Eigen::Index>(std::ceil(t0 * fs)));
    for (Eigen::Index k = k0; k < n && k / fs < t0 + ring_s; ++k) {
      const double t = static_cast<double>(k) / fs - t0;
      if (t < 0.0) continue;
      y(k) += std::exp(-decay * t) * std::sin(wd * t);
    }
  }
  return y;
}

TEST(FindLines, TheEnvelopeFindsTheRepetitionRateOfImpactsOnAResonance) {
  const double fs = 12000.0, f_rep = 107.4, fn = 3000.0, zeta = 0.02;
  const Eigen::Index n = 60000;  // 5 s, as the CWRU excerpt
  // 2 % timing jitter (rolling-element slip is typically 1-2 %): it smears the high harmonics
  // around fn into a continuous spectrum but leaves the first few of f_rep coherent.
  const Eigen::VectorXd y = Impacts(n, fs, f_rep, 0.02, fn, zeta, 0.1, 3);

  const LineSearchResult raw = FindLines(y, fs, LineSearchOptions{});
  const SpectralPeak* res = Nearest(raw, fn);
  ASSERT_NE(res, nullptr);
  EXPECT_EQ(res->kind, PeakKind::kResonance);
  EXPECT_NEAR(res->frequency_hz, fn, 0.02 * fn);  // within the half-power band (2 zeta)
  EXPECT_TRUE(raw.families.empty());

  const Eigen::MatrixXd e = BandEnvelope(y, fs, 2400.0, 3600.0);
  const Eigen::VectorXd env = (e.col(0).array() - e.col(0).mean()).matrix();
  const LineSearchResult r = FindLines(env, fs, LineSearchOptions{});
  ASSERT_FALSE(r.families.empty());
  const LineFamily& fam = r.families[0];
  // Within its standard error, far inside the record's resolution fs / N = 0.2 Hz (seeds 1-6:
  // |error| / se = 0.2 .. 2.4; the error of the mean impact period, about 6e-4 Hz here).
  EXPECT_LT(std::abs(fam.fundamental_hz - f_rep), kSeBound * fam.fundamental_se_hz)
      << fam.fundamental_hz << " +- " << fam.fundamental_se_hz;
  EXPECT_GE(fam.harmonics.size(), 3u);
  EXPECT_EQ(std::vector<int>(fam.harmonics.begin(), fam.harmonics.begin() + 3),
            (std::vector<int>{1, 2, 3}));
}

TEST(GroupHarmonicFamilies, NeedsAtLeastTwoMembersAndOneLinePerHarmonic) {
  std::vector<SpectralPeak> p(4);
  const double f[] = {50.0, 100.001, 100.05, 173.0};
  for (int i = 0; i < 4; ++i) {
    p[i].frequency_hz = f[i];
    p[i].frequency_se_hz = 0.002;
    p[i].snr_db = 20.0;
  }
  const std::vector<LineFamily> fams = GroupHarmonicFamilies(&p, 4.0, 0.0);
  ASSERT_EQ(fams.size(), 1u);
  EXPECT_EQ(fams[0].members, (std::vector<int>{0, 1}));  // 100.05 is 2.8 tolerances off
  EXPECT_EQ(p[2].family, -1);
  EXPECT_EQ(p[3].family, -1);
  // f0 = (50 / se^2 + 2 x 100.001 / se^2) / (1 + 4) / se^-2; se = the best se_k / k.
  EXPECT_NEAR(fams[0].fundamental_hz, (50.0 + 2.0 * 100.001) / 5.0, 1e-12);
  EXPECT_NEAR(fams[0].fundamental_se_hz, 0.002 / 2.0, 1e-15);
}

TEST(WindowHalfPowerWidthBins, MatchesHarrisTable) {
  EXPECT_NEAR(WindowHalfPowerWidthBins(WindowKind::kRectangular, 4096), 0.89, kHarrisTableTol);
  EXPECT_NEAR(WindowHalfPowerWidthBins(WindowKind::kHann, 4096), 1.44, kHarrisTableTol);
  EXPECT_NEAR(WindowHalfPowerWidthBins(WindowKind::kHamming, 4096), 1.30, kHarrisTableTol);
  EXPECT_NEAR(WindowHalfPowerWidthBins(WindowKind::kBlackmanHarris, 4096), 1.90, kHarrisTableTol);
}

TEST(RunningMedian, IsTheMedianOfTheClippedWindow) {
  Eigen::VectorXd v(7);
  v << 5.0, 1.0, 100.0, 2.0, 3.0, -4.0, 0.5;
  Eigen::VectorXd want(7);
  // Windows: {5,1}, {5,1,100}, {1,100,2}, {100,2,3}, {2,3,-4}, {3,-4,0.5}, {-4,0.5}.
  want << 3.0, 5.0, 2.0, 3.0, 2.0, 0.5, -1.75;
  EXPECT_EQ(RunningMedian(v, 1), want);
  EXPECT_EQ(RunningMedian(v, 0), v);
}

TEST(FindLines, FindsTheOuterRaceFaultOfTheCwruRecordInItsEnvelope) {
  const std::string path = testing::SharedFile(
      "external/cwru-bearing-or007/cwru_130_OR007at6_0hp_12k_DE_FE_first60000.csv");
  if (!testing::Exists(path)) GTEST_SKIP() << path << " not present";
  const Eigen::MatrixXd m = testing::StrtodTable(path, 1);
  ASSERT_EQ(m.rows(), 60000);
  const double fs = 12000.0;
  const Eigen::MatrixXd e = BandEnvelope(m.col(0), fs, 2400.0, 3800.0);  // drive end
  const Eigen::VectorXd env = (e.col(0).array() - e.col(0).mean()).matrix();
  const LineSearchResult r = FindLines(env, fs, LineSearchOptions{});
  // The shaft: a line near the README's 1796 rpm, in no family.
  const SpectralPeak* shaft = Nearest(r, 1796.0 / 60.0);
  ASSERT_NE(shaft, nullptr);
  EXPECT_EQ(shaft->kind, PeakKind::kLine);
  EXPECT_NEAR(shaft->frequency_hz, 1796.0 / 60.0, 0.1);  // rpm given to 4 digits
  ASSERT_FALSE(r.families.empty());
  const LineFamily& fam = r.families[0];
  EXPECT_NEAR(fam.fundamental_hz / shaft->frequency_hz, kBpfoOverShaft, kBpfoRel * kBpfoOverShaft);
  ASSERT_GE(fam.harmonics.size(), 3u);
  EXPECT_EQ(std::vector<int>(fam.harmonics.begin(), fam.harmonics.begin() + 3),
            (std::vector<int>{1, 2, 3}));
}

TEST(FindLines, RejectsBadOptionsNamingThem) {
  const Eigen::VectorXd x = Eigen::VectorXd::Zero(1000);
  LineSearchOptions o;
  o.max_peaks = 0;
  ExpectErrorNaming([&] { FindLines(x, 100.0, o); }, ErrorKind::kUsage, "--max-lines");
  o = LineSearchOptions{};
  o.threshold_db = -1.0;
  ExpectErrorNaming([&] { FindLines(x, 100.0, o); }, ErrorKind::kUsage, "--threshold-db");
}

}  // namespace
}  // namespace vibiso
