vibiso_module(core
  error.cc
  child_process.cc
  checks.cc
  log.cc
  allocator.cc
  format.cc
  option_values.cc
  progress.cc
  resources.cc
  signals.cc
  state_space.cc
  toml_text.cc
  fields.cc
  $<TARGET_OBJECTS:vibiso_eigen_instances>
)
target_include_directories(vibiso_core PUBLIC
  ${PROJECT_SOURCE_DIR}/lib
  ${CMAKE_BINARY_DIR}/generated)
target_link_libraries(vibiso_core PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json)

# The one instance of each Eigen decomposition and product kernel (eigen_instances.h). An object
# library: vibiso_core's archive holds its objects, and every executable links them directly
# (vibiso_link_eigen_instances in the top-level CMakeLists.txt), ahead of every archive. That
# order matters: a static library the build links from outside (Debian's libceres.a) carries its
# own copies of some of these functions, compiled without the sanitizers, and the linker keeps
# the first copy it meets. Each file compiles alone (not in a unity batch), so that the four run
# beside the rest of the build.
add_library(vibiso_eigen_instances OBJECT
  eigen_instances_eigenvalues.cc
  eigen_instances_orthogonal.cc
  eigen_instances_lu.cc
  eigen_instances_products.cc
)
set_target_properties(vibiso_eigen_instances PROPERTIES UNITY_BUILD OFF)
target_include_directories(vibiso_eigen_instances PRIVATE ${PROJECT_SOURCE_DIR}/lib)
target_link_libraries(vibiso_eigen_instances PRIVATE Eigen3::Eigen)
vibiso_use_pch(vibiso_eigen_instances LIB)
