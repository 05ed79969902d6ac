# tests/report/: the HTML report (pipeline/src/report*.cpp) as headless Chromium renders it,
# against the store it was made from. Skip visibly without h5py, numpy or chromium
# (failures under FORCESCAPE_REQUIRE_ORACLES=1).
#
# The slip statistics ([events] stats) and slip-size groups (size_groups / size_edges) of
# issue 16: three runs over forcescape demo's synthetic slider, every cell of both tables
# against the store, the store's statistics against numpy (a few seconds).
add_test(NAME report_events
  COMMAND ${FORCESCAPE_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/report_events_test.py $<TARGET_FILE:forcescape>
          ${CMAKE_CURRENT_BINARY_DIR}/report_events)
set_tests_properties(report_events PROPERTIES LABELS "report;pipeline" SKIP_RETURN_CODE 77 TIMEOUT 300)
