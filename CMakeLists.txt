# forcescape: topology of granular force networks (photoelastic frames, DEM dumps).
cmake_minimum_required(VERSION 3.20)
project(forcescape VERSION 0.1.0 LANGUAGES C CXX)

# ---- Options (all project switches live here) --------------------------------
option(FORCESCAPE_BUILD_TESTS "Build the test suite (GoogleTest + oracle scripts)" ON)
option(FORCESCAPE_BUILD_BENCH "Build benchmarks (need GUDHI/Hera headers)" ON)
option(FORCESCAPE_WERROR "Treat warnings as errors" OFF)
option(FORCESCAPE_BUILD_PYTHON "Build the forcescape Python package (pybind11, python/)" ON)
set(FORCESCAPE_SANITIZE "" CACHE STRING "Sanitizers to build with, e.g. address,undefined")
# MPI: `mpirun -n N forcescape run` over N ranks into one parallel-HDF5 store
# (docs/scaling.md). Needs libopenmpi-dev and libhdf5-openmpi-dev; the default build is
# serial and needs neither.
option(FORCESCAPE_MPI "Build forcescape run for MPI with parallel HDF5 (OpenMPI)" OFF)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

# Warnings for our own targets only (third-party headers are included as SYSTEM).
add_library(forcescape_warnings INTERFACE)
target_compile_options(forcescape_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)
if(FORCESCAPE_WERROR)
  target_compile_options(forcescape_warnings INTERFACE -Werror)
endif()
if(FORCESCAPE_SANITIZE)
  add_compile_options(-fsanitize=${FORCESCAPE_SANITIZE} -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${FORCESCAPE_SANITIZE})
endif()

find_package(Threads REQUIRED)
if(FORCESCAPE_MPI)
  find_package(MPI REQUIRED COMPONENTS C)
  # Before any find_package(HDF5): the parallel library, the only HDF5 of this build.
  set(HDF5_PREFER_PARALLEL ON)
endif()
# Parallel HDF5's headers include <mpi.h>: the targets that include hdf5.h get MPI (the C
# API only) through this, and nothing else changes, so the two builds' other objects are
# the same compile commands (ccache serves the second build from the first).
add_library(forcescape_hdf5_mpi INTERFACE)
if(FORCESCAPE_MPI)
  target_link_libraries(forcescape_hdf5_mpi INTERFACE MPI::MPI_C)
  target_compile_definitions(forcescape_hdf5_mpi INTERFACE OMPI_SKIP_MPICXX=1 MPICH_SKIP_MPICXX=1)
endif()

# Version string for provenance (stores, --version).
configure_file(cmake/version.hpp.in ${CMAKE_BINARY_DIR}/generated/forcescape/version.hpp @ONLY)
add_library(forcescape_version INTERFACE)
target_include_directories(forcescape_version INTERFACE ${CMAKE_BINARY_DIR}/generated)
# The git commit, refreshed at every build (only pipeline/, which records it, depends on it).
add_custom_target(forcescape_commit
  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR}
          -DOUT=${CMAKE_BINARY_DIR}/generated/forcescape/commit.hpp -P ${PROJECT_SOURCE_DIR}/cmake/commit.cmake
  BYPRODUCTS ${CMAKE_BINARY_DIR}/generated/forcescape/commit.hpp
  COMMENT "forcescape: git commit for the store's provenance" VERBATIM)

# ---- Modules ------------------------------------------------------------------
add_subdirectory(common)             # internal, header-only: thread pool, out-of-memory error
add_subdirectory(topology)           # the persistence engine: std only
add_subdirectory(io)                 # text formats, errors, logging
add_subdirectory(correlate)          # time series: lag correlation, events
add_subdirectory(plot)               # SVG charts (report, benchmarks): std only
add_subdirectory(imaging)            # OpenCV photoelastic pipeline
add_subdirectory(dem)                # DEM dumps -> contact networks (CGAL, Eigen)
if(TARGET forcescape_h5md)           # dem's HDF5 plugin (H5MD) includes hdf5.h
  target_link_libraries(forcescape_h5md PRIVATE forcescape_hdf5_mpi)
endif()
add_subdirectory(datasets_synthetic) # inputs with known ground truth
add_subdirectory(pipeline)           # run description, planner, HDF5 store, report
add_subdirectory(cli)                # the forcescape executable

if(FORCESCAPE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(FORCESCAPE_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(FORCESCAPE_BUILD_PYTHON)
  add_subdirectory(python)             # the Python package (after tests: uses their settings)
endif()
