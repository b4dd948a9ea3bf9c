vibiso_test(NAME ident_test
  SOURCES arx_test.cc canonical_test.cc modes_test.cc
          disturbance_free_test.cc
  LIBS vibiso::ident)
vibiso_test(NAME ident_okid_test SOURCES okid_test.cc LIBS vibiso::ident)
vibiso_test(NAME ident_tone_fit_test SOURCES tone_fit_test.cc LIBS vibiso::ident)
vibiso_test(NAME ident_validation_test SOURCES validation_test.cc LIBS vibiso::ident)
vibiso_test(NAME ident_identify_test SOURCES identify_test.cc
  LIBS vibiso::ident vibiso::scenario vibiso::files vibiso::stages vibiso::plant)
