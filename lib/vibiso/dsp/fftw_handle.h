// Internal to the dsp module (never included by a public header, so FFTW stays PRIVATE): RAII
// owners for FFTW plans and aligned buffers, and the planner lock.
//
// FFTW's planner is not thread-safe (fftw_execute is), so plans are made and destroyed under one
// process-wide mutex; execution needs no lock. Plans use FFTW_ESTIMATE: planning is cheap and the
// chosen algorithm does not depend on timing, so results are reproducible run to run.
#pragma once

#include <fftw3.h>

#include <complex>
#include <cstddef>
#include <memory>
#include <type_traits>

namespace vibiso::dsp_internal {

struct FftwFree {
  void operator()(void* p) const { fftw_free(p); }
};

// n elements of T from fftw_malloc (SIMD-aligned), value-initialised to zero.
template <typename T>
class FftwArray {
 public:
  explicit FftwArray(std::size_t n);
  T* data() { return data_.get(); }
  const T* data() const { return data_.get(); }
  T& operator[](std::size_t i) { return data_[i]; }
  std::size_t size() const { return size_; }

 private:
  std::unique_ptr<T[], FftwFree> data_;
  std::size_t size_;
};

struct PlanDestroy {
  void operator()(fftw_plan p) const;
};
using Plan = std::unique_ptr<std::remove_pointer_t<fftw_plan>, PlanDestroy>;

// Real-to-complex DFT of length n: in[n] -> out[n/2 + 1], X_j = sum_k x_k e^{-i 2 pi j k / n}.
Plan PlanR2c(int n, double* in, fftw_complex* out);
// Complex-to-real (unnormalised backward) DFT of length n: in[n/2 + 1] -> out[n],
// x_k = sum_{j=0..n-1} X_j e^{+i 2 pi j k / n} with X_{n-j} = conj(X_j). Destroys `in`.
Plan PlanC2r(int n, fftw_complex* in, double* out);

inline std::complex<double> ToComplex(const fftw_complex& z) { return {z[0], z[1]}; }

}  // namespace vibiso::dsp_internal
