vibiso_test(NAME dsp_test
  SOURCES window_test.cc welch_test.cc frf_test.cc fir_test.cc tone_phasor_test.cc known_tones_test.cc
          real_fft_test.cc detrend_test.cc channel_stats_test.cc envelope_test.cc
          highpass_test.cc band_limit_test.cc
  LIBS vibiso::dsp)
vibiso_test_path(dsp_reference "${CMAKE_CURRENT_SOURCE_DIR}/reference")
target_compile_definitions(dsp_test PRIVATE VIBISO_DSP_REFERENCE_DIR="${dsp_reference}")
