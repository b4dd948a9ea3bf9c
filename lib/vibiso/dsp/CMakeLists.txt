# dsp: the only module that links FFTW (windows, Welch spectra, FRF, FIR).
add_library(vibiso_dsp
  fftw_handle.cc
  window.cc
  welch.cc
  frf.cc
  fir.cc
  tone_phasor.cc
  real_fft.cc
)
add_library(vibiso::dsp ALIAS vibiso_dsp)
vibiso_use_pch(vibiso_dsp LIB)
target_link_libraries(vibiso_dsp PUBLIC vibiso::core PRIVATE PkgConfig::FFTW3)
