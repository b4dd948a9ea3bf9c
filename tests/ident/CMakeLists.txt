vibiso_test(NAME ident_test
  SOURCES arx_test.cc canonical_test.cc modes_test.cc
          disturbance_free_test.cc
  LIBS vibiso::ident)
