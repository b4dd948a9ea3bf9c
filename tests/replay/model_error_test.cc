#include "vibiso/replay/model_error.h"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <random>

#include "test_util.h"
#include "vibiso/core/error.h"
#include "vibiso/dsp/fir.h"

namespace vibiso {
namespace {

constexpr double kMeFs = 1000.0;
// Welch estimates of a power over ~100 bins of ~60 averages: a few per cent of scatter, and the
// coherent estimate's bias of r / K of the incoherent part; 10 % holds both with room.
constexpr double kModelErrorPowerTol = 0.10;
// Near the edge the error is a tenth of the noise, and the bins the coherence gate passes there
// carry r / K of the noise besides (bias up), so the estimated edge sits above the true one, by
// 16-23 Hz here: 30 Hz is the margin allowed, one bin (0.98 Hz) the other way.
constexpr double kTrustedEdgeMarginHz = 30.0;
constexpr double kBinHz = 1.0;

// A 2nd-order resonance at 30 Hz (damping 0.05), h(k) = scale r^k sin(w k): a model error that
// lives mostly below 60 Hz, as a mis-modelled suspension mode does, rolling off as 1/f^2 above.
constexpr double kResonanceHz = 30.0;
Eigen::VectorXd ErrorResonance(double scale) {
  const double w = 2 * testing::kPi * kResonanceHz / kMeFs, r = std::exp(-0.05 * w);
  Eigen::VectorXd h(600);
  for (Eigen::Index k = 0; k < h.size(); ++k) {
    h(k) = scale * std::pow(r, static_cast<double>(k)) * std::sin(w * static_cast<double>(k));
  }
  return h;
}

// The one-sided PSD |H(f)|^2 2 / fs of h driven by unit white noise, at the centres of a 0.05 Hz
// grid over [0, fs/2]: the closed form the estimate is checked against.
constexpr double kGridHz = 0.05;
Eigen::VectorXd WhiteThroughFirPsd(const Eigen::VectorXd& h) {
  const Eigen::Index points = static_cast<Eigen::Index>(kMeFs / 2 / kGridHz);
  Eigen::VectorXd psd(points);
  for (Eigen::Index i = 0; i < points; ++i) {
    const double f = (static_cast<double>(i) + 0.5) * kGridHz;
    const std::complex<double> step = std::polar(1.0, -2 * testing::kPi * f / kMeFs);
    std::complex<double> H = 0.0, z = 1.0;
    for (Eigen::Index k = 0; k < h.size(); ++k, z *= step) H += h(k) * z;
    psd(i) = std::norm(H) * 2.0 / kMeFs;
  }
  return psd;
}

// Its mean square over [f1, f2].
double GridPower(const Eigen::VectorXd& psd, double f1, double f2) {
  const auto i1 = static_cast<Eigen::Index>(f1 / kGridHz);
  const auto i2 = std::min<Eigen::Index>(psd.size(), static_cast<Eigen::Index>(f2 / kGridHz));
  return i2 > i1 ? psd.segment(i1, i2 - i1).sum() * kGridHz : 0.0;
}

Eigen::VectorXd FilterByFir(const Eigen::VectorXd& h, const Eigen::VectorXd& u) {
  Eigen::VectorXd y = Eigen::VectorXd::Zero(u.size());
  for (Eigen::Index k = 0; k < u.size(); ++k) {
    for (Eigen::Index j = 0; j < h.size() && j <= k; ++j) y(k) += h(j) * u(k - j);
  }
  return y;
}

struct ModelErrorRecord {
  Eigen::MatrixXd u, y0, error, noise;
};

// y0 = e + tone + noise with e = h1 * u1 + h2 * u2 (u white, or u2 a delayed copy of u1).
ModelErrorRecord MakeModelErrorRecord(bool shifted_copies) {
  std::mt19937_64 rng(11);
  const Eigen::Index n = 60000;
  ModelErrorRecord r;
  r.u = testing::RandomNormal(n, 2, rng);
  if (shifted_copies) {
    for (Eigen::Index k = 0; k < n; ++k) r.u(k, 1) = r.u((k + n - 300) % n, 0);
  }
  r.error.resize(n, 1);
  r.error.col(0) =
      FilterByFir(ErrorResonance(0.2), r.u.col(0)) + FilterByFir(ErrorResonance(-0.1), r.u.col(1));
  r.noise = 0.05 * testing::RandomNormal(n, 1, rng);
  r.y0 = r.error + r.noise;
  for (Eigen::Index k = 0; k < n; ++k) {
    r.y0(k, 0) += 3.0 * std::cos(2 * testing::kPi * 120.0 * static_cast<double>(k) / kMeFs);
  }
  return r;
}

TEST(NullCoherenceLevel, IsTheSingleInputClosedFormForOneInput) {
  for (Eigen::Index k : {8, 20, 100}) {
    EXPECT_NEAR(NullCoherenceLevel(1, k, 0.01), 1.0 - std::pow(0.01, 1.0 / (k - 1.0)), 1e-12);
  }
}

TEST(NullCoherenceLevel, SolvesTheBetaTailForTwoInputs) {
  // I_x(2, K - 2) = 1 - (1 - x)^(K-1) - (K - 1) x (1 - x)^(K-2).
  const Eigen::Index k = 30;
  const double x = NullCoherenceLevel(2, k, 0.05);
  const double cdf = 1.0 - std::pow(1 - x, k - 1.0) - (k - 1.0) * x * std::pow(1 - x, k - 2.0);
  EXPECT_NEAR(cdf, 0.95, 1e-9);
  EXPECT_DOUBLE_EQ(NullCoherenceLevel(4, 4, 0.05), 1.0);  // no degrees of freedom left
}

void ExpectTheModelErrorFound(bool shifted_copies) {
  const ModelErrorRecord r = MakeModelErrorRecord(shifted_copies);
  const ModelErrorSpectrum s =
      EstimateModelErrorSpectrum(r.y0, r.u, kMeFs, {120.0}, ModelErrorOptions{});
  // The truth, from the responses (independent inputs: their powers add; shifted copies: the
  // sum's response at the delay, h1 + h2 delayed by 300 samples).
  Eigen::VectorXd h1 = ErrorResonance(0.2), h2 = ErrorResonance(-0.1);
  Eigen::VectorXd combined = Eigen::VectorXd::Zero(900);
  combined.head(600) += h1;
  combined.segment(300, 600) += h2;
  const Eigen::VectorXd psd =
      shifted_copies ? WhiteThroughFirPsd(combined)
                     : Eigen::VectorXd(WhiteThroughFirPsd(h1) + WhiteThroughFirPsd(h2));
  auto true_power = [&](double f1, double f2) { return GridPower(psd, f1, f2); };
  const double noise_ms = 0.05 * 0.05;
  const double total = true_power(0.0, kMeFs / 2);
  EXPECT_NEAR(BandPower(s, s.error_psd, 0.0, kMeFs / 2, true)(0) / total, 1.0, kModelErrorPowerTol);
  // Between the lines the record is the error and the noise: the tone is left out.
  EXPECT_NEAR(BandPower(s, s.record_psd, 0.0, kMeFs / 2, true)(0) / (total + noise_ms), 1.0,
              kModelErrorPowerTol);
  // The trusted band starts where the true error above the edge falls to a tenth of the noise
  // there, or a little above: the estimate is conservative.
  double true_edge = 0.0;
  for (double f = 1.0; f < kMeFs / 2; f += 1.0) {
    if (true_power(f, kMeFs / 2) <= 0.1 * noise_ms * (kMeFs / 2 - f) / (kMeFs / 2)) {
      true_edge = f;
      break;
    }
  }
  const double edge = TrustedBandLow(s, 1.0, kMeFs / 2, 0.1);
  EXPECT_GE(edge, true_edge - kBinHz) << "shifted copies " << shifted_copies;
  EXPECT_LE(edge, true_edge + kTrustedEdgeMarginHz) << "shifted copies " << shifted_copies;
}

TEST(EstimateModelErrorSpectrum, FindsTheCoherentPartBesideAToneAndNoise) {
  ExpectTheModelErrorFound(false);
}

TEST(EstimateModelErrorSpectrum, FindsItWhenTheInputsAreShiftedCopiesOfOneSequence) {
  // A multi-channel PRBS made of shifts of one sequence has a rank-deficient S_uu within a
  // segment; the pseudo-inverse still finds the coherent power.
  ExpectTheModelErrorFound(true);
}

TEST(EstimateModelErrorSpectrum, NoInputMeansNoErrorAndTheRecordsSpectrum) {
  const ModelErrorRecord r = MakeModelErrorRecord(false);
  const ModelErrorSpectrum s = EstimateModelErrorSpectrum(r.y0, Eigen::MatrixXd(r.y0.rows(), 0),
                                                          kMeFs, {120.0}, ModelErrorOptions{});
  EXPECT_EQ(s.error_psd.cwiseAbs().maxCoeff(), 0.0);
  const double all = BandPower(s, s.record_psd, 0.0, kMeFs / 2, false)(0);
  const double ms = r.y0.squaredNorm() / static_cast<double>(r.y0.rows());
  EXPECT_NEAR(all / ms, 1.0, kModelErrorPowerTol);
}

TEST(EstimateModelErrorSpectrum, NoErrorMeansTheWholeBandIsTrusted) {
  ModelErrorRecord r = MakeModelErrorRecord(false);
  r.y0 -= r.error;
  const ModelErrorSpectrum s =
      EstimateModelErrorSpectrum(r.y0, r.u, kMeFs, {120.0}, ModelErrorOptions{});
  EXPECT_DOUBLE_EQ(TrustedBandLow(s, 1.0, kMeFs / 2, 0.1), 1.0);
}

TEST(EstimateModelErrorSpectrum, ATooShortRecordIsAnInputErrorTheReplayTurnsIntoANote) {
  const Eigen::MatrixXd y0 = Eigen::MatrixXd::Ones(200, 1), u = Eigen::MatrixXd::Ones(200, 1);
  testing::ExpectErrorNaming(
      [&] { EstimateModelErrorSpectrum(y0, u, kMeFs, {}, ModelErrorOptions{}); },
      ErrorKind::kInput, "model error estimate", "200 samples");
}

}  // namespace
}  // namespace vibiso
