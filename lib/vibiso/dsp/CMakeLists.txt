# dsp: the only module that links FFTW (windows, Welch spectra, FRF, FIR, band-pass and Hilbert
# envelope); also detrending and the per-channel statistics that warn of offsets, drift and
# clipping.
vibiso_module(dsp
  fftw_handle.cc
  window.cc
  welch.cc
  frf.cc
  fir.cc
  tone_phasor.cc
  known_tones.cc
  real_fft.cc
  detrend.cc
  channel_stats.cc
  highpass.cc
  envelope.cc
  band_limit.cc
)
target_link_libraries(vibiso_dsp PUBLIC vibiso::core PRIVATE PkgConfig::FFTW3)
