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
  eigen_instances_eigenvalues.cc
  eigen_instances_orthogonal.cc
  eigen_instances_lu.cc
  eigen_instances_products.cc
)
add_library(vibiso::core ALIAS vibiso_core)
# The Eigen instances (eigen_instances.h) are the longest units of the build: each compiles
# alone so that they run beside the rest rather than in one batch.
set_source_files_properties(
  eigen_instances_eigenvalues.cc eigen_instances_orthogonal.cc eigen_instances_lu.cc
  eigen_instances_products.cc
  PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
vibiso_use_pch(vibiso_core LIB)
target_include_directories(vibiso_core PUBLIC
  ${PROJECT_SOURCE_DIR}/lib
  ${CMAKE_BINARY_DIR}/generated)
target_link_libraries(vibiso_core PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json)
