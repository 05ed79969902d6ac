# Tests of correlate/: GoogleTest unit and property tests, R's ccf as the oracle
# (skipped visibly without Rscript), real data from ../shared/data (skipped visibly
# when absent), and the CLI subcommands when the forcescape executable is built.
find_program(FORCESCAPE_RSCRIPT_EXE Rscript)
if(NOT FORCESCAPE_RSCRIPT_EXE)
  set(FORCESCAPE_RSCRIPT_EXE "")
  message(STATUS "correlate tests: Rscript not found, the R ccf oracle tests will skip")
endif()

add_executable(test_correlate
  test_fft.cpp test_lag_correlation.cpp test_r_oracle.cpp test_surrogates.cpp
  test_moving_correlation.cpp test_resample.cpp test_slip_events.cpp test_epoch_average.cpp
  test_predictive_power.cpp test_series_table.cpp)
target_link_libraries(test_correlate PRIVATE forcescape_correlate GTest::gtest_main forcescape_warnings)
target_compile_definitions(test_correlate PRIVATE
  FORCESCAPE_RSCRIPT="${FORCESCAPE_RSCRIPT_EXE}"
  FORCESCAPE_SHARED_DATA="${FORCESCAPE_SHARED_DATA}")
gtest_discover_tests(test_correlate TEST_PREFIX "correlate." DISCOVERY_TIMEOUT 60 PROPERTIES LABELS correlate)

if(TARGET forcescape)
  add_executable(test_correlate_cli test_cli.cpp)
  target_link_libraries(test_correlate_cli PRIVATE forcescape_correlate GTest::gtest_main forcescape_warnings)
  target_compile_definitions(test_correlate_cli PRIVATE
    FORCESCAPE_RSCRIPT="${FORCESCAPE_RSCRIPT_EXE}"
    FORCESCAPE_SHARED_DATA="${FORCESCAPE_SHARED_DATA}"
    FORCESCAPE_CLI="$<TARGET_FILE:forcescape>")
  add_dependencies(test_correlate_cli forcescape)
  gtest_discover_tests(test_correlate_cli TEST_PREFIX "correlate." DISCOVERY_TIMEOUT 60 PROPERTIES LABELS correlate)
endif()
