# tests/common/: the one thread pool (exceptions reach the caller, lowest index wins,
# same results at any thread count) and the out-of-memory line, in-process and through
# the CLI under a small address-space limit in a forked child.
add_executable(common_parallel_test parallel_test.cpp)
target_link_libraries(common_parallel_test PRIVATE forcescape_common forcescape_topology
  forcescape_synthetic forcescape_io GTest::gtest_main forcescape_warnings)
gtest_discover_tests(common_parallel_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS common)

add_executable(common_out_of_memory_test out_of_memory_test.cpp)
target_link_libraries(common_out_of_memory_test PRIVATE forcescape_common forcescape_topology
  forcescape_imaging forcescape_synthetic GTest::gtest_main forcescape_warnings)
target_compile_definitions(common_out_of_memory_test PRIVATE
  FORCESCAPE_CV_EXE="$<TARGET_FILE:forcescape-cv>"
  FORCESCAPE_SHARED_DATA="${FORCESCAPE_SHARED_DATA}")
add_dependencies(common_out_of_memory_test forcescape-cv)
gtest_discover_tests(common_out_of_memory_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS common)
