# Every dependency is a Debian 12 package (scripts/install-deps.sh), found with a minimum version.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(HDF5 1.10 REQUIRED COMPONENTS C)
find_package(Ceres 2.1 REQUIRED)
find_package(CLI11 2.1 REQUIRED)
find_package(fmt 9 REQUIRED)
find_package(tomlplusplus 3.3 REQUIRED)
find_package(nlohmann_json 3.11 REQUIRED)  # --json summaries
find_package(OpenSSL 3.0 REQUIRED)  # SHA-256 of input files for provenance
find_package(PkgConfig REQUIRED)
pkg_check_modules(FFTW3 REQUIRED IMPORTED_TARGET fftw3>=3.3)
pkg_check_modules(MATIO REQUIRED IMPORTED_TARGET matio>=1.5)
find_package(ZLIB REQUIRED)  # inflating the headers of compressed .mat v5 variables to check them
pkg_check_modules(SNDFILE REQUIRED IMPORTED_TARGET sndfile>=1.0.28)
find_package(LAPACK REQUIRED)  # ordered Schur / QZ (dgees, dgges, dtrsyl) for the Riccati solvers
pkg_check_modules(NLOPT REQUIRED IMPORTED_TARGET nlopt>=2.7)  # SLSQP for the partial-cancellation QP
if(VIBISO_BUILD_TESTS)
  find_package(GTest 1.12 REQUIRED)
endif()
if(VIBISO_BUILD_BENCH)
  find_package(benchmark 1.7 REQUIRED)
endif()

# HDF5's FindHDF5 gives variables; wrap them in one imported target so only files/ links it.
if(NOT TARGET vibiso_hdf5)
  add_library(vibiso_hdf5 INTERFACE)
  target_include_directories(vibiso_hdf5 SYSTEM INTERFACE ${HDF5_C_INCLUDE_DIRS} ${HDF5_INCLUDE_DIRS})
  target_link_libraries(vibiso_hdf5 INTERFACE ${HDF5_C_LIBRARIES} ${HDF5_LIBRARIES})
  target_compile_definitions(vibiso_hdf5 INTERFACE ${HDF5_C_DEFINITIONS} ${HDF5_DEFINITIONS})
endif()

# gnuplot (Debian gnuplot-nox) draws the figures of `vibiso report` at run time; it is found on
# PATH when the report runs (or $VIBISO_GNUPLOT), so the build only warns when it is missing.
find_program(VIBISO_GNUPLOT_PROGRAM gnuplot)
if(NOT VIBISO_GNUPLOT_PROGRAM)
  message(WARNING "gnuplot not found: `vibiso report` needs it at run time (Debian package "
                  "gnuplot-nox, scripts/install-deps.sh); its tests skip the rendering checks")
endif()
