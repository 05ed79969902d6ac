# forcescape: topology of granular force networks (photoelastic frames, DEM dumps).
cmake_minimum_required(VERSION 3.20)
project(forcescape VERSION 0.1.0 LANGUAGES C CXX)

# ---- Options (all project switches live here) --------------------------------
option(FORCESCAPE_BUILD_TESTS "Build the test suite (GoogleTest + oracle scripts)" ON)
option(FORCESCAPE_BUILD_BENCH "Build benchmarks (need GUDHI/Hera headers)" ON)
option(FORCESCAPE_WERROR "Treat warnings as errors" OFF)
option(FORCESCAPE_BUILD_PYTHON "Build the forcescape Python package (pybind11, python/)" ON)
set(FORCESCAPE_SANITIZE "" CACHE STRING "Sanitizers to build with, e.g. address,undefined")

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
