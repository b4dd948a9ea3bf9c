#include "vibiso/dsp/fir.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <string>
#include <vector>

#include "vibiso/core/checks.h"
#include "vibiso/core/error.h"
#include "vibiso/dsp/fftw_handle.h"

namespace vibiso {
namespace {

using Eigen::Index;

bool IsFinite(std::complex<double> z) { return std::isfinite(z.real()) && std::isfinite(z.imag()); }

// One channel pair's FRF on bins 0 .. F-1 with non-finite bins filled: linear interpolation
// between the nearest finite neighbours, the nearest finite value beyond the first or last.
void FillPair(std::vector<std::complex<double>>* h) {
  const Index F = static_cast<Index>(h->size());
  Index prev = -1;
  for (Index j = 0; j < F; ++j) {
    if (IsFinite((*h)[j])) {
      prev = j;
      continue;
    }
    Index next = j + 1;
    while (next < F && !IsFinite((*h)[next])) ++next;
    for (Index k = j; k < next; ++k) {
      if (prev < 0 && next >= F) {
        (*h)[k] = 0.0;  // no finite bin at all; excluded by the caller
      } else if (prev < 0) {
        (*h)[k] = (*h)[next];
      } else if (next >= F) {
        (*h)[k] = (*h)[prev];
      } else {
        const double t = static_cast<double>(k - prev) / static_cast<double>(next - prev);
        (*h)[k] = (1.0 - t) * (*h)[prev] + t * (*h)[next];
      }
    }
    j = next - 1;
  }
}

}  // namespace

FirModel FirFromFrf(const FrfEstimate& estimate, int taps) {
  const Index F = static_cast<Index>(estimate.response.size());
  const Index L = estimate.segment_length;
  if (F == 0) throw InputError("FirFromFrf: the FRF estimate is empty (no frequency bins)");
  if (L < 2 || F != L / 2 + 1) {
    throw InputError("FirFromFrf: the FRF estimate has " + std::to_string(F) +
                     " bins but segment_length " + std::to_string(L) + " needs L/2 + 1");
  }
  if (!(estimate.fs > 0.0 && std::isfinite(estimate.fs))) {
    throw InputError("FirFromFrf: the FRF estimate has no valid sample rate fs");
  }
  if (taps < 1 || taps > L) {
    throw UsageError("FirFromFrf: taps must be in [1, segment_length = " + std::to_string(L) +
                     "], got " + std::to_string(taps));
  }
  const Index q = estimate.outputs();
  const Index m = estimate.inputs();
  int finite_bins = 0;
  FirModel model;
  for (Index j = 0; j < F; ++j) {
    const Eigen::MatrixXcd& h = estimate.response[static_cast<std::size_t>(j)];
    if (h.rows() != q || h.cols() != m) {
      throw InputError("FirFromFrf: FRF bin " + std::to_string(j) + " is " + ShapeText(h) +
                       ", expected " + std::to_string(q) + " x " + std::to_string(m));
    }
    if (h.allFinite()) {
      ++finite_bins;
    } else {
      ++model.filled_bins;
    }
  }
  if (finite_bins < 2) {
    throw InputError("FirFromFrf: the FRF estimate has " + std::to_string(finite_bins) +
                     " finite bin(s) of " + std::to_string(F) + "; at least 2 are needed");
  }

  model.dt = 1.0 / estimate.fs;
  model.taps.assign(static_cast<std::size_t>(taps), Eigen::MatrixXd::Zero(q, m));
  model.truncation_error = Eigen::MatrixXd::Zero(q, m);

  dsp_internal::FftwArray<fftw_complex> spectrum(static_cast<std::size_t>(F));
  dsp_internal::FftwArray<double> impulse(static_cast<std::size_t>(L));
  const dsp_internal::Plan plan =
      dsp_internal::PlanC2r(static_cast<int>(L), spectrum.data(), impulse.data());
  std::vector<std::complex<double>> h(static_cast<std::size_t>(F));
  const double inv_l = 1.0 / static_cast<double>(L);
  for (Index b = 0; b < m; ++b) {
    for (Index a = 0; a < q; ++a) {
      for (Index j = 0; j < F; ++j) h[j] = estimate.response[static_cast<std::size_t>(j)](a, b);
      FillPair(&h);
      for (Index j = 0; j < F; ++j) {
        spectrum[j][0] = h[j].real();
        spectrum[j][1] = h[j].imag();
      }
      // The DFT of a real sequence is real at DC and (L even) at L/2; an estimate is so up to
      // rounding, and a filled bin may not be: keep the real part.
      spectrum[0][1] = 0.0;
      if (L % 2 == 0) spectrum[F - 1][1] = 0.0;
      fftw_execute_dft_c2r(plan.get(), spectrum.data(), impulse.data());
      double total = 0.0, left_out = 0.0;
      for (Index n = 0; n < L; ++n) {
        const double g = impulse[n] * inv_l;
        total += g * g;
        if (n < taps) {
          model.taps[static_cast<std::size_t>(n)](a, b) = g;
        } else {
          left_out += g * g;
        }
      }
      model.truncation_error(a, b) = total > 0.0 ? left_out / total : 0.0;
    }
  }
  return model;
}

Eigen::MatrixXd SimulateFir(const FirModel& model, const Eigen::Ref<const Eigen::MatrixXd>& u) {
  if (model.taps.empty()) throw InputError("SimulateFir: the FIR model has no taps");
  const Index q = model.taps[0].rows();
  const Index m = model.taps[0].cols();
  if (u.cols() != m) {
    throw InputError("SimulateFir: u has " + std::to_string(u.cols()) +
                     " columns but the FIR model has " + std::to_string(m) + " inputs");
  }
  const Index N = u.rows();
  Eigen::MatrixXd y = Eigen::MatrixXd::Zero(N, q);
  // One GEMM per tap over the whole record: N J q m multiply-adds, streaming through u and y J
  // times (fine for the J <= a few hundred taps of a repetitive-control plant model).
  for (Index j = 0; j < model.length() && j < N; ++j) {
    y.bottomRows(N - j).noalias() +=
        u.topRows(N - j) * model.taps[static_cast<std::size_t>(j)].transpose();
  }
  return y;
}

Eigen::MatrixXcd FirFrequencyResponse(const FirModel& model, double f_hz) {
  if (model.taps.empty()) throw InputError("FirFrequencyResponse: the FIR model has no taps");
  if (!(model.dt > 0.0 && std::isfinite(model.dt))) {
    throw InputError("FirFrequencyResponse: the FIR model needs a sample time dt > 0 s");
  }
  const Index q = model.taps[0].rows();
  const Index m = model.taps[0].cols();
  Eigen::MatrixXcd g = Eigen::MatrixXcd::Zero(q, m);
  const double omega = 2.0 * M_PI * f_hz * model.dt;  // rad per sample
  for (Index j = 0; j < model.length(); ++j) {
    // std::polar per tap rather than a recurrence: no error growth along the taps.
    g += std::polar(1.0, -omega * static_cast<double>(j)) *
         model.taps[static_cast<std::size_t>(j)].cast<std::complex<double>>();
  }
  return g;
}

}  // namespace vibiso
