add_executable(vibiso
  main.cc
  cli_help.cc
  cli_generate.cc
  cmd_simulate.cc
  cmd_ingest.cc
  cmd_info.cc
  cmd_identify.cc
  cmd_synthesize.cc
  cmd_replay.cc
  cmd_lqff.cc
  cmd_report.cc
  cmd_lines.cc
  cmd_export.cc
  cmd_export_controller.cc
)
vibiso_use_pch(vibiso LIB)
target_link_libraries(vibiso PRIVATE
  vibiso::stages vibiso::files vibiso::report vibiso::replay vibiso::control vibiso::ident
  vibiso::scenario vibiso::plant vibiso::core
  CLI11::CLI11 fmt::fmt nlohmann_json::nlohmann_json)

# Shell completion and the man page, generated from the option lists the binary parses (the hidden
# `vibiso completion bash|zsh` and `vibiso man`), so they cannot drift from it.
set(VIBISO_GENERATED_DIR ${CMAKE_CURRENT_BINARY_DIR}/share)
add_custom_command(
  OUTPUT ${VIBISO_GENERATED_DIR}/vibiso.bash ${VIBISO_GENERATED_DIR}/_vibiso
         ${VIBISO_GENERATED_DIR}/vibiso.1
  COMMAND ${CMAKE_COMMAND} -E make_directory ${VIBISO_GENERATED_DIR}
  COMMAND sh -c "$<TARGET_FILE:vibiso> completion bash > ${VIBISO_GENERATED_DIR}/vibiso.bash"
  COMMAND sh -c "$<TARGET_FILE:vibiso> completion zsh > ${VIBISO_GENERATED_DIR}/_vibiso"
  COMMAND sh -c "$<TARGET_FILE:vibiso> man > ${VIBISO_GENERATED_DIR}/vibiso.1"
  DEPENDS vibiso
  COMMENT "Generating vibiso's bash and zsh completion and man page"
  VERBATIM)
add_custom_target(vibiso_docs ALL
  DEPENDS ${VIBISO_GENERATED_DIR}/vibiso.bash ${VIBISO_GENERATED_DIR}/_vibiso
          ${VIBISO_GENERATED_DIR}/vibiso.1)

include(GNUInstallDirs)
install(TARGETS vibiso RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES ${VIBISO_GENERATED_DIR}/vibiso.bash
        DESTINATION ${CMAKE_INSTALL_DATADIR}/bash-completion/completions RENAME vibiso)
install(FILES ${VIBISO_GENERATED_DIR}/_vibiso DESTINATION ${CMAKE_INSTALL_DATADIR}/zsh/site-functions)
install(FILES ${VIBISO_GENERATED_DIR}/vibiso.1 DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
