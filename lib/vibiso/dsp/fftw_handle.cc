#include "vibiso/dsp/fftw_handle.h"

#include <cstring>
#include <mutex>
#include <new>

namespace vibiso::dsp_internal {
namespace {

std::mutex& PlannerMutex() {
  static std::mutex mutex;
  return mutex;
}

}  // namespace

template <typename T>
FftwArray<T>::FftwArray(std::size_t n) : size_(n) {
  static_assert(std::is_trivially_copyable_v<T>, "FFTW buffers hold plain numbers");
  void* p = fftw_malloc(sizeof(T) * (n == 0 ? 1 : n));
  if (p == nullptr) throw std::bad_alloc();
  std::memset(p, 0, sizeof(T) * n);
  data_.reset(static_cast<T*>(p));
}

template class FftwArray<double>;
template class FftwArray<fftw_complex>;

void PlanDestroy::operator()(fftw_plan p) const {
  std::lock_guard<std::mutex> lock(PlannerMutex());
  fftw_destroy_plan(p);
}

Plan PlanR2c(int n, double* in, fftw_complex* out) {
  std::lock_guard<std::mutex> lock(PlannerMutex());
  fftw_plan p = fftw_plan_dft_r2c_1d(n, in, out, FFTW_ESTIMATE);
  if (p == nullptr) throw std::bad_alloc();
  return Plan(p);
}

Plan PlanC2r(int n, fftw_complex* in, double* out) {
  std::lock_guard<std::mutex> lock(PlannerMutex());
  fftw_plan p = fftw_plan_dft_c2r_1d(n, in, out, FFTW_ESTIMATE);
  if (p == nullptr) throw std::bad_alloc();
  return Plan(p);
}

}  // namespace vibiso::dsp_internal
