# One library per module; arrows point down only (docs/architecture.md):
#
#   stages            one entry point per subcommand: read files, call algorithms, write one file
#   report            figures and tables from the report's inputs
#   files             every file format (HDF5 schemas, ingest readers, study-file TOML): the only
#                     module that links HDF5, matio, libsndfile, OpenSSL and toml++
#   --- below: in-memory types only ---
#   replay            the closed loop and attenuation metrics
#   control           adaptive/, batch/, lq/ controllers and the feedforward design
#   ident             identification
#   scenario          disturbances, excitations, simulation to a Log
#   plant dsp core

# vibiso_module(<name> <source>...): the module's library vibiso_<name>, its alias
# vibiso::<name> and the shared library PCH. Each module's CMakeLists.txt then states its links.
function(vibiso_module name)
  add_library(vibiso_${name} ${ARGN})
  add_library(vibiso::${name} ALIAS vibiso_${name})
  vibiso_use_pch(vibiso_${name} LIB)
endfunction()

add_subdirectory(core)
add_subdirectory(dsp)
add_subdirectory(plant)
add_subdirectory(scenario)
add_subdirectory(ident)
add_subdirectory(control)
add_subdirectory(replay)
add_subdirectory(files)
add_subdirectory(report)
add_subdirectory(stages)
