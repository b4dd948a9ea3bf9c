#include "vibiso/dsp/welch.h"

#include <Eigen/Core>
#include <algorithm>
#include <cassert>
#include <cmath>
#include <complex>
#include <string>
#include <vector>

#include "vibiso/core/checks.h"
#include "vibiso/core/error.h"
#include "vibiso/core/format.h"
#include "vibiso/dsp/fftw_handle.h"

namespace vibiso {
namespace {

using dsp_internal::FftwArray;
using Eigen::Index;

constexpr Index kMinAutoSegment = 16;
// Segments whose FFTs are gathered before one rank-K update of the accumulators (see below):
// bounded so the gather buffer stays within about 4 MB.
constexpr Index kMaxBatch = 64;
constexpr double kBatchBytes = 4.0 * 1024 * 1024;

void CheckOverlap(double overlap) {
  if (!(overlap >= 0.0 && overlap < 1.0)) {
    throw UsageError("Welch overlap must be a fraction in [0, 1), got " + ShortNumber(overlap));
  }
}

void CheckFinite(const Eigen::Ref<const Eigen::MatrixXd>& x, const std::string& label) {
  if (const auto e = FirstNonFinite(x)) {
    throw InputError("WelchCrossSpectra: " + label + " column " + std::to_string(e->col) +
                     " has a non-finite value at sample " + std::to_string(e->row));
  }
}

// Welch spectral matrix of the given channels (each a contiguous column of `samples` values).
//
// Cost for N samples, c channels, L = segment length, K segments: K c FFTs of length L
// (~2.5 K c L log2 L flops) plus K (L/2) c^2 / 2 complex multiply-adds for the Hermitian
// accumulation, which dominates for c >~ 10. Memory: the c x c accumulator per bin, one FFT
// buffer and a gather buffer of at most ~4 MB, independent of N.
CrossSpectra WelchColumns(const std::vector<const double*>& columns, Index samples, double fs,
                          const WelchOptions& options) {
  const Index c = static_cast<Index>(columns.size());
  const Index L = options.SegmentLengthFor(samples);
  const Index D = options.SegmentStepFor(L);
  const Index K = 1 + (samples - L) / D;
  const Index F = L / 2 + 1;
  const Eigen::VectorXd w = MakeWindow(options.window, L);

  FftwArray<double> in(static_cast<std::size_t>(L));
  FftwArray<fftw_complex> out(static_cast<std::size_t>(F));
  const dsp_internal::Plan plan = dsp_internal::PlanR2c(static_cast<int>(L), in.data(), out.data());

  // The FFTs of up to B segments are gathered per bin as a 2c x B real block R = [P; Q] holding
  // conj(X) = P + iQ, so the accumulation is one symmetric rank-B update R R^T per bin (a real
  // level-3 product that reuses each accumulator from cache B times) instead of B rank-1 updates
  // streaming all F c^2 values through memory for every segment. Real rather than complex
  // arithmetic because Eigen's real kernels are the faster ones (~2x here); then
  //   sum conj(X) X^T = (P + iQ)(P - iQ)^T = P P^T + Q Q^T + i (Q P^T - P Q^T).
  const Index rows = 2 * c;
  const double per_segment_bytes = 8.0 * static_cast<double>(F * rows);
  const Index B = std::max<Index>(
      1, std::min<Index>({kMaxBatch, K, static_cast<Index>(kBatchBytes / per_segment_bytes)}));
  std::vector<double> gather(static_cast<std::size_t>(F * rows * B));
  std::vector<Eigen::MatrixXd> acc(static_cast<std::size_t>(F), Eigen::MatrixXd::Zero(rows, rows));

  for (Index first = 0; first < K; first += B) {
    const Index nb = std::min(B, K - first);
    const Index bin_stride = rows * nb;  // bin j's 2c x nb block starts at j * 2c * nb
    for (Index s = 0; s < nb; ++s) {
      const Index start = (first + s) * D;
      for (Index a = 0; a < c; ++a) {
        const double* x = columns[static_cast<std::size_t>(a)] + start;
        double mean = 0.0;
        if (options.remove_mean) {
          for (Index n = 0; n < L; ++n) mean += x[n];
          mean /= static_cast<double>(L);
        }
        for (Index n = 0; n < L; ++n) in[static_cast<std::size_t>(n)] = w(n) * (x[n] - mean);
        fftw_execute_dft_r2c(plan.get(), in.data(), out.data());
        double* dst = gather.data() + s * rows + a;
        for (Index j = 0; j < F; ++j) {
          const fftw_complex& z = out[static_cast<std::size_t>(j)];
          dst[j * bin_stride] = z[0];
          dst[j * bin_stride + c] = -z[1];
        }
      }
    }
    for (Index j = 0; j < F; ++j) {
      Eigen::Map<const Eigen::MatrixXd> block(gather.data() + j * bin_stride, rows, nb);
      acc[static_cast<std::size_t>(j)].selfadjointView<Eigen::Lower>().rankUpdate(block);
    }
  }

  CrossSpectra result;
  result.segment_length = L;
  result.segments = K;
  result.fs = fs;
  result.frequency_hz.resize(F);
  result.matrix.resize(static_cast<std::size_t>(F));
  const double base = 1.0 / (fs * w.squaredNorm() * static_cast<double>(K));
  for (Index j = 0; j < F; ++j) {
    result.frequency_hz(j) = static_cast<double>(j) * fs / static_cast<double>(L);
    const bool single = j == 0 || (L % 2 == 0 && j == L / 2);  // bins without a mirror image
    const double scale = single ? base : 2.0 * base;
    const Eigen::MatrixXd& R = acc[static_cast<std::size_t>(j)];  // lower triangle valid
    Eigen::MatrixXcd& S = result.matrix[static_cast<std::size_t>(j)];
    S.resize(c, c);
    for (Index b = 0; b < c; ++b) {
      S(b, b) = scale * (R(b, b) + R(c + b, c + b));  // exactly real
      for (Index a = b + 1; a < c; ++a) {
        const std::complex<double> v(R(a, b) + R(c + a, c + b), R(c + a, b) - R(c + b, a));
        S(a, b) = scale * v;
        S(b, a) = std::conj(S(a, b));
      }
    }
    acc[static_cast<std::size_t>(j)].resize(0, 0);
  }
  return result;
}

}  // namespace

Index WelchOptions::SegmentLengthFor(Index samples) const {
  CheckOverlap(overlap);
  if (segment_length == 0) {
    if (samples < kMinAutoSegment) {
      throw InputError("Welch: the record has " + std::to_string(samples) +
                       " samples; the automatic segment_length needs at least " +
                       std::to_string(kMinAutoSegment));
    }
    Index L = 1;
    while (2 * L <= samples / 8) L *= 2;
    return std::max(L, kMinAutoSegment);
  }
  if (segment_length < 2) {
    throw UsageError("Welch segment_length must be >= 2 samples (or 0 = automatic), got " +
                     std::to_string(segment_length));
  }
  if (segment_length > samples) {
    throw UsageError("Welch segment_length = " + std::to_string(segment_length) +
                     " exceeds the record length of " + std::to_string(samples) + " samples");
  }
  if (segment_length > (Index{1} << 30)) {
    throw UsageError("Welch segment_length = " + std::to_string(segment_length) +
                     " is too large for one FFT (max 2^30)");
  }
  return segment_length;
}

Index WelchOptions::SegmentStepFor(Index length) const {
  CheckOverlap(overlap);
  const Index shared = static_cast<Index>(std::llround(overlap * static_cast<double>(length)));
  return std::max<Index>(1, length - shared);
}

Index WelchOptions::SegmentsFor(Index samples) const {
  const Index L = SegmentLengthFor(samples);
  return 1 + (samples - L) / SegmentStepFor(L);
}

CrossSpectra WelchCrossSpectra(const Eigen::Ref<const Eigen::MatrixXd>& x, double fs,
                               const WelchOptions& options) {
  return WelchCrossSpectra(x, Eigen::MatrixXd(x.rows(), 0), fs, options, "x", "x");
}

CrossSpectra WelchCrossSpectra(const Eigen::Ref<const Eigen::MatrixXd>& a,
                               const Eigen::Ref<const Eigen::MatrixXd>& b, double fs,
                               const WelchOptions& options, const std::string& a_label,
                               const std::string& b_label) {
  if (!(fs > 0.0 && std::isfinite(fs))) {
    throw InputError("WelchCrossSpectra: sample rate fs must be > 0 Hz and finite, got " +
                     ShortNumber(fs));
  }
  if (a.cols() + b.cols() == 0) {
    throw InputError("WelchCrossSpectra: no channels (the data have 0 columns)");
  }
  if (a.cols() > 0 && b.cols() > 0 && a.rows() != b.rows()) {
    throw InputError("WelchCrossSpectra: " + a_label + " has " + std::to_string(a.rows()) +
                     " samples but " + b_label + " has " + std::to_string(b.rows()));
  }
  const Index samples = a.cols() > 0 ? a.rows() : b.rows();
  options.SegmentLengthFor(samples);  // option errors before the data scan
  CheckFinite(a, a_label);
  CheckFinite(b, b_label);
  std::vector<const double*> columns;
  for (Index i = 0; i < a.cols(); ++i) columns.push_back(a.data() + i * a.outerStride());
  for (Index i = 0; i < b.cols(); ++i) columns.push_back(b.data() + i * b.outerStride());
  return WelchColumns(columns, samples, fs, options);
}

}  // namespace vibiso
