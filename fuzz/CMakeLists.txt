# fuzz/: libFuzzer harnesses for every reader of untrusted input (issue 8, part 3).
#
# Two ways in:
#  * standalone (what scripts/fuzz-smoke.sh does):
#      CC=clang-16 CXX=clang++-16 cmake -S fuzz -B build-fuzz && cmake --build build-fuzz
#    builds the whole library with -fsanitize=fuzzer-no-link,address,undefined and one
#    executable per reader, tests and benchmarks off;
#  * from the root CMakeLists.txt with `add_subdirectory(fuzz)`: nothing happens unless
#    -DFORCESCAPE_BUILD_FUZZERS=ON and the compiler is clang (libFuzzer is clang's), and
#    then the whole build must be configured for fuzzing (FORCESCAPE_SANITIZE is set here
#    before any module is added only in the standalone mode, so prefer that one).
cmake_minimum_required(VERSION 3.20)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)

if(CMAKE_SOURCE_DIR STREQUAL CMAKE_CURRENT_SOURCE_DIR)
  # Standalone: a fuzzing build of the whole project.
  project(forcescape_fuzz LANGUAGES C CXX)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "fuzz/: libFuzzer needs clang >= 16 (CXX=clang++-16 cmake -S fuzz ...)")
  endif()
  set(FORCESCAPE_BUILD_FUZZERS ON CACHE BOOL "Build the libFuzzer harnesses" FORCE)
  set(FORCESCAPE_BUILD_TESTS OFF CACHE BOOL "" FORCE)
  set(FORCESCAPE_BUILD_BENCH OFF CACHE BOOL "" FORCE)
  if(NOT CMAKE_BUILD_TYPE)
    set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
  endif()
  set(FORCESCAPE_SANITIZE "address,undefined" CACHE STRING "Sanitizers" FORCE)
  # Coverage instrumentation for every module; UB is fatal so the fuzzer sees it.
  add_compile_options(-fsanitize=fuzzer-no-link -fno-sanitize-recover=undefined)
  add_subdirectory(${CMAKE_CURRENT_SOURCE_DIR}/.. ${CMAKE_BINARY_DIR}/forcescape)
else()
  option(FORCESCAPE_BUILD_FUZZERS "Build the libFuzzer harnesses (clang only)" OFF)
  if(NOT FORCESCAPE_BUILD_FUZZERS)
    return()
  endif()
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(WARNING "FORCESCAPE_BUILD_FUZZERS needs clang; fuzzers not built")
    return()
  endif()
endif()

# One harness per reader: fuzz_<name>.cpp -> forcescape_fuzz_<name>.
set(FORCESCAPE_FUZZERS
  image          # imaging::decode_grey_image (PNG/TIFF/JPEG/... bytes) + preprocess + cubical
  edge_list      # io::read_edge_list_csv + flag_persistence
  diagram_csv    # io::read_diagram_csv + measures + wasserstein
  dump           # dem::DumpReader (LAMMPS/LIGGGHTS dump custom / dump local, plain text)
  dump_pair      # dem::DumpPairReader: atom + contact dump -> ContactNetwork -> graph
  pegs2          # dem::read_pegs2 (particle_positions.txt + Adjacency_list.txt)
  series_table   # correlate::read_series_table (CSV / whitespace time series)
  run_description  # pipeline::parse_toml_subset + parse_run_description
  options        # the small text parsers: --columns MAP, channel mixes, ROI, threshold, ...
  journal        # pipeline journal::read_header + replay (what a resume reads after a crash)
  store          # pipeline export_store_csv + the Store reader (what export, a resume and a second look read)
  h5md           # dem::H5mdReader through FrameSource (and its HDF5 plugin), contacts read and detected
)

foreach(name ${FORCESCAPE_FUZZERS})
  add_executable(forcescape_fuzz_${name} fuzz_${name}.cpp)
  target_compile_options(forcescape_fuzz_${name} PRIVATE -fsanitize=fuzzer,address,undefined
    -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  target_link_options(forcescape_fuzz_${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_include_directories(forcescape_fuzz_${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
endforeach()

target_link_libraries(forcescape_fuzz_image PRIVATE forcescape_imaging forcescape_topology forcescape_io)
target_link_libraries(forcescape_fuzz_edge_list PRIVATE forcescape_io forcescape_topology)
target_link_libraries(forcescape_fuzz_diagram_csv PRIVATE forcescape_io forcescape_topology)
target_link_libraries(forcescape_fuzz_dump PRIVATE forcescape_dem forcescape_io)
target_link_libraries(forcescape_fuzz_dump_pair PRIVATE forcescape_dem forcescape_io forcescape_topology)
target_link_libraries(forcescape_fuzz_pegs2 PRIVATE forcescape_dem forcescape_io forcescape_topology)
target_link_libraries(forcescape_fuzz_series_table PRIVATE forcescape_correlate)
target_link_libraries(forcescape_fuzz_run_description PRIVATE forcescape_pipeline forcescape_io)
target_link_libraries(forcescape_fuzz_options PRIVATE forcescape_dem forcescape_imaging forcescape_io)
target_link_libraries(forcescape_fuzz_journal PRIVATE forcescape_pipeline forcescape_io)
target_include_directories(forcescape_fuzz_journal PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../pipeline/src)
target_link_libraries(forcescape_fuzz_store PRIVATE forcescape_pipeline forcescape_io)
target_link_libraries(forcescape_fuzz_h5md PRIVATE forcescape_dem forcescape_io)
