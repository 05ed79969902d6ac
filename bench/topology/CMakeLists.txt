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

# The 3D cubical engine against today's engine (commit a4f1e1a) and GUDHI 3.7.1 (issue 13,
# items 2 and 6): run by hand, command and table in docs/benchmarks-3d.md. The baseline
# runner is this file built against that commit's worktree and library
# (FORCESCAPE_BASELINE_DIR, default /work/baseline-a4f1e1a when it is there).
add_executable(bench_grid3d bench_grid3d.cpp)
target_include_directories(bench_grid3d SYSTEM PRIVATE ${GUDHI_BENCH_INCLUDE_DIR})
target_include_directories(bench_grid3d PRIVATE ${PROJECT_SOURCE_DIR}/tests/topology)
target_link_libraries(bench_grid3d PRIVATE forcescape_topology forcescape_synthetic Boost::headers
  forcescape_warnings)
set(FORCESCAPE_BASELINE_DIR "/work/baseline-a4f1e1a" CACHE PATH
  "worktree of commit a4f1e1a, built in its build/, for bench_grid3d_baseline")
set(_baseline_lib ${FORCESCAPE_BASELINE_DIR}/build/topology/libforcescape_topology.a)
if(EXISTS ${_baseline_lib})
  add_executable(bench_grid3d_baseline bench_grid3d.cpp)
  target_compile_definitions(bench_grid3d_baseline PRIVATE BENCH_GRID3D_BASELINE)
  target_include_directories(bench_grid3d_baseline PRIVATE ${FORCESCAPE_BASELINE_DIR}/topology/include
    ${FORCESCAPE_BASELINE_DIR}/common/include ${FORCESCAPE_BASELINE_DIR}/datasets_synthetic/include)
  target_link_libraries(bench_grid3d_baseline PRIVATE
    ${FORCESCAPE_BASELINE_DIR}/build/datasets_synthetic/libforcescape_synthetic.a ${_baseline_lib}
    Threads::Threads forcescape_warnings)
else()
  message(STATUS "bench/topology: ${_baseline_lib} not found, bench_grid3d_baseline not built")
endif()
