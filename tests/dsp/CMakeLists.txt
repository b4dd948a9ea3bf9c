vibiso_test(NAME dsp_test
  SOURCES window_test.cc welch_test.cc frf_test.cc fir_test.cc
  LIBS vibiso::dsp)
target_compile_definitions(dsp_test PRIVATE
  VIBISO_DSP_REFERENCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/reference")
vibiso_test(NAME dsp_tone_phasor_test SOURCES tone_phasor_test.cc LIBS vibiso::dsp)
vibiso_test(NAME dsp_real_fft_test SOURCES real_fft_test.cc LIBS vibiso::dsp)
