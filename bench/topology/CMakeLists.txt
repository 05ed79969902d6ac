# Topology benchmark (issue 2): forcescape vs GUDHI 3.7.1 (libgudhi-dev headers, the
# constructions of tests/topology/gudhi_oracle.hpp) on the same synthetic inputs in the
# same run, plus the whole `forcescape diagram` commands vs python3-gudhi
# (gudhi_diagram.py). Run by hand; the command behind docs/benchmarks-topology.md is
# written there.
find_path(GUDHI_BENCH_INCLUDE_DIR gudhi/Simplex_tree.h PATHS /usr/include)
find_package(Boost)
if(NOT GUDHI_BENCH_INCLUDE_DIR OR NOT Boost_FOUND)
  message(STATUS "bench/topology: GUDHI or Boost headers not found, benchmark not built")
  return()
endif()
add_executable(bench_topology bench_topology.cpp)
target_include_directories(bench_topology SYSTEM PRIVATE ${GUDHI_BENCH_INCLUDE_DIR})
target_include_directories(bench_topology PRIVATE ${PROJECT_SOURCE_DIR}/tests/topology)
target_link_libraries(bench_topology PRIVATE forcescape_topology forcescape_synthetic
  forcescape_imaging forcescape_io Boost::headers forcescape_warnings)

# Dense and sparse graphs against the Debian ripser binary (issue 13, item 5): run by
# hand, command and table in docs/benchmarks-topology.md.
add_executable(bench_dense bench_dense.cpp)
target_link_libraries(bench_dense PRIVATE forcescape_topology forcescape_synthetic forcescape_io
  forcescape_warnings)
