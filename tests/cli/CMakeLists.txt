# End-to-end tests of the vibiso binary: each script gets the binary and the source tree (and
# any helper it needs), works in its own scratch directory, and fails on any unexpected exit
# code, message or file.
foreach(cmd simulate ingest info identify n4sid replay batch lqff pipelines report lines export
    export_controller recorded kill resources help)
  set(extra_args)
  if(cmd STREQUAL "info")
    set(extra_args $<TARGET_FILE:files_write_sample_log>)
  elseif(cmd STREQUAL "export_controller")
    set(extra_args ${CMAKE_C_COMPILER})  # compiles the generated C
  endif()
  add_test(NAME cli_${cmd}
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/${cmd}_test.sh $<TARGET_FILE:vibiso> ${PROJECT_SOURCE_DIR}
            ${extra_args})
  # COST: these scripts are the longest entries; ctest starts the costliest first, so they run
  # beside the unit tests instead of after them.
  set_tests_properties(cli_${cmd} PROPERTIES TIMEOUT 300 COST 50)
endforeach()

# Damaged copies of every vibiso file kind through `vibiso info` and the stage that reads it
# (issue 18): no signal, no hang, exit 0 or one line and exit 3. 2000 copies per kind here; the
# sanitizer tree, where each run is several times slower, runs 100.
if(VIBISO_SANITIZE)
  set(damaged_copies 100)
else()
  set(damaged_copies 2000)
endif()
add_test(NAME cli_damaged_files
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/damaged_files_test.py $<TARGET_FILE:vibiso>
          ${PROJECT_SOURCE_DIR} --copies ${damaged_copies})
set_tests_properties(cli_damaged_files PROPERTIES TIMEOUT 1500 COST 100)
