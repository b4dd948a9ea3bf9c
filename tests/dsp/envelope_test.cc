#include "vibiso/dsp/envelope.h"

#include <gtest/gtest.h>

#include <cmath>

#include "test_util.h"
#include "vibiso/core/error.h"

namespace vibiso {
namespace {

using testing::ExpectErrorNaming;

constexpr double kEnvPi = 3.141592653589793238462643383280;
// Tones on FFT bins pass an ideal band-pass exactly; what is left is FFT rounding, ~1e-15 times
// log2 N for unit amplitudes. 1e-11 is far below any leakage (a tone half a bin off leaves
// errors of order 1e-2).
constexpr double kOnBinTol = 1e-11;

Eigen::VectorXd Cosine(Eigen::Index n, double fs, double f, double amplitude, double phase) {
  Eigen::VectorXd x(n);
  for (Eigen::Index k = 0; k < n; ++k) {
    x(k) = amplitude * std::cos(2.0 * kEnvPi * f * static_cast<double>(k) / fs + phase);
  }
  return x;
}

TEST(BandEnvelope, RecoversTheModulationOfAnAmSignal) {
  const double fs = 1000.0, fc = 120.0, fm = 7.0, m = 0.6;
  const Eigen::Index n = 2000;  // 2 s: fc, fc +- fm on bins (0.5 Hz)
  const Eigen::VectorXd carrier = Cosine(n, fs, fc, 1.0, 0.3);
  const Eigen::VectorXd modulation = (1.0 + m * Cosine(n, fs, fm, 1.0, -1.1).array()).matrix();
  // An out-of-band tone the band-pass must remove before the envelope is taken.
  const Eigen::VectorXd x = modulation.cwiseProduct(carrier) + Cosine(n, fs, 300.0, 2.0, 0.0);
  const Eigen::MatrixXd e = BandEnvelope(x, fs, 100.0, 140.0);
  ASSERT_EQ(e.rows(), n);
  ASSERT_EQ(e.cols(), 1);
  EXPECT_LT((e.col(0) - modulation).cwiseAbs().maxCoeff(), kOnBinTol);
}

TEST(BandEnvelope, OfAPureToneIsItsAmplitude) {
  const double fs = 800.0;
  Eigen::MatrixXd x(1600, 2);
  x.col(0) = Cosine(1600, fs, 50.0, 2.5, 0.7);
  x.col(1) = Cosine(1600, fs, 210.0, 0.4, -2.0);
  const Eigen::MatrixXd e = BandEnvelope(x, fs, 10.0, 300.0);
  EXPECT_LT((e.col(0).array() - 2.5).abs().maxCoeff(), kOnBinTol);
  EXPECT_LT((e.col(1).array() - 0.4).abs().maxCoeff(), kOnBinTol);
}

TEST(BandPass, KeepsTheTonesInsideTheBandAndRemovesTheOthers) {
  const double fs = 1000.0;
  const Eigen::Index n = 1000;
  const Eigen::VectorXd inside = Cosine(n, fs, 200.0, 1.5, 0.2);
  const Eigen::VectorXd x = inside + Cosine(n, fs, 50.0, 3.0, 1.0) + Cosine(n, fs, 400.0, 1.0, 0.0);
  const Eigen::MatrixXd y = BandPass(x, fs, 150.0, 250.0);
  EXPECT_LT((y.col(0) - inside).cwiseAbs().maxCoeff(), kOnBinTol);
  // The whole band keeps everything, DC and Nyquist included.
  const Eigen::VectorXd with_dc = (x.array() + 0.5).matrix();
  EXPECT_LT((BandPass(with_dc, fs, 0.0, 500.0).col(0) - with_dc).cwiseAbs().maxCoeff(), kOnBinTol);
}

TEST(BandEnvelope, RejectsABandOutsideTheOpenNyquistInterval) {
  const Eigen::VectorXd x = Cosine(100, 100.0, 10.0, 1.0, 0.0);
  ExpectErrorNaming([&] { BandEnvelope(x, 100.0, 20.0, 10.0); }, ErrorKind::kUsage, "band 20:10");
  ExpectErrorNaming([&] { BandEnvelope(x, 100.0, 0.0, 10.0); }, ErrorKind::kUsage, "0 < LO");
  ExpectErrorNaming([&] { BandEnvelope(x, 100.0, 10.0, 50.0); }, ErrorKind::kUsage, "fs/2");
  ExpectErrorNaming([&] { BandPass(x, 100.0, 10.0, 60.0); }, ErrorKind::kUsage, "fs/2");
}

}  // namespace
}  // namespace vibiso
