# End-to-end tests of the vibiso binary: each script gets the binary, the source tree and a
# scratch directory, and fails on the first unexpected exit code, message or file.
foreach(cmd simulate ingest info)
  add_test(NAME cli_${cmd}
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/${cmd}_test.sh $<TARGET_FILE:vibiso> ${PROJECT_SOURCE_DIR})
  set_tests_properties(cli_${cmd} PROPERTIES TIMEOUT 300)
endforeach()
