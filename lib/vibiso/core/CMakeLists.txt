add_library(vibiso_core
  error.cc
  checks.cc
  log.cc
  allocator.cc
  format.cc
  option_values.cc
  progress.cc
  signals.cc
  state_space.cc
  toml_text.cc
  fields.cc
)
add_library(vibiso::core ALIAS vibiso_core)
vibiso_use_pch(vibiso_core LIB)
target_include_directories(vibiso_core PUBLIC
  ${PROJECT_SOURCE_DIR}/lib
  ${CMAKE_BINARY_DIR}/generated)
target_link_libraries(vibiso_core PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json)
