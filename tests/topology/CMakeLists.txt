# tests/topology/: the engine against GUDHI 3.7.1 (C++ headers from libgudhi-dev, header
# only; needs Boost headers) on hundreds of seeded random inputs, plus property tests
# and hand-checked measures.
find_path(GUDHI_INCLUDE_DIR gudhi/Simplex_tree.h PATHS /usr/include)
find_package(Boost REQUIRED)

add_library(forcescape_gudhi_oracle INTERFACE)
target_include_directories(forcescape_gudhi_oracle SYSTEM INTERFACE ${GUDHI_INCLUDE_DIR})
target_include_directories(forcescape_gudhi_oracle INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(forcescape_gudhi_oracle INTERFACE Boost::headers forcescape_topology)

foreach(t oracle_selfcheck cubical_gudhi cubical_3d flag_gudhi flag_dense properties measures diagram tracks)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${t}_test.cpp)
    add_executable(topology_${t}_test ${t}_test.cpp)
    target_link_libraries(topology_${t}_test PRIVATE forcescape_gudhi_oracle forcescape_topology
      forcescape_synthetic GTest::gtest_main forcescape_warnings)
    gtest_discover_tests(topology_${t}_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS topology)
  endif()
endforeach()

# representative cycles (topology/representatives.hpp): a real frame is read through imaging/
add_executable(topology_representatives_test representatives_test.cpp)
target_link_libraries(topology_representatives_test PRIVATE forcescape_topology forcescape_imaging
  GTest::gtest_main forcescape_warnings)
target_compile_definitions(topology_representatives_test PRIVATE
  FORCESCAPE_SHARED_DATA="${FORCESCAPE_SHARED_DATA}")
gtest_discover_tests(topology_representatives_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS topology)
