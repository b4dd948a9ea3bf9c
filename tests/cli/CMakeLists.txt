# End-to-end tests of the vibiso binary: each script gets the binary and the source tree (and
# any helper it needs), works in its own scratch directory, and fails on any unexpected exit
# code, message or file.
foreach(cmd simulate ingest info identify n4sid replay batch lqff pipelines report lines export
    export_controller recorded kill resources help nonsquare laws robust)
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
# One test per kind, so that ctest spreads the 16 000 runs over the cores beside the other tests
# instead of leaving one long test last; the crashing inputs of tests/files/damaged/ run with
# the log kind.
foreach(kind log model ff replay)
  if(kind STREQUAL "log")
    set(damaged_regressions --regressions)
  else()
    set(damaged_regressions)
  endif()
  add_test(NAME cli_damaged_files_${kind}
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/damaged_files_test.py
            $<TARGET_FILE:vibiso> ${PROJECT_SOURCE_DIR} --copies ${damaged_copies} --kinds ${kind}
            ${damaged_regressions})
  set_tests_properties(cli_damaged_files_${kind} PROPERTIES TIMEOUT 900 COST 100)
endforeach()

# docs/hdf5-schema.md against the files: every documented name read from a file of its kind and
# method, every dataset of those files documented, the page's Python snippets run (issue 19).
add_test(NAME cli_schema_doc_matches_files
  COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/files/schema_doc_test.py
          $<TARGET_FILE:vibiso> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/schema_doc_work)
set_tests_properties(cli_schema_doc_matches_files PROPERTIES TIMEOUT 600)

# The report's page in headless Chromium (issue 19): the demo and one study per paper, each
# screenshot at 1280 and 400 px, checked for overflow at 400 px, printed to PDF and read back
# with pdftotext, and the demo page's weight budget. Exit 77 = skipped (no chromium, pdftotext
# or gnuplot: scripts/install-deps.sh --browser). Release tree only: it checks the page, which
# the sanitizers do not change, and takes about two minutes.
if(NOT VIBISO_SANITIZE)
  add_test(NAME cli_browser
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/browser_test.sh $<TARGET_FILE:vibiso>
            ${PROJECT_SOURCE_DIR})
  set_tests_properties(cli_browser PROPERTIES TIMEOUT 600 COST 60 SKIP_RETURN_CODE 77)
endif()
