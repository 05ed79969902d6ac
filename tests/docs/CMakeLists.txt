# tests/docs/: the documentation against the tree. docs/store.md names every group,
# dataset and attribute of the stores of a set of runs that write them all (image and
# DEM, every analysis; the DEM part on ../shared/data's B_shear dumps: fails without them
# under FORCESCAPE_REQUIRE_DATA=1). A few seconds.
add_test(NAME docs_store_layout
  COMMAND ${FORCESCAPE_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/store_layout_test.py $<TARGET_FILE:forcescape>
          ${CMAKE_CURRENT_BINARY_DIR}/store_layout ${FORCESCAPE_SHARED_DATA} ${PROJECT_SOURCE_DIR}/docs/store.md)
set_tests_properties(docs_store_layout PROPERTIES LABELS "docs;pipeline" SKIP_RETURN_CODE 77 TIMEOUT 300)

# Issue 15's rule: no function over 80 lines in the library or the command line without a
# `// Long function:` reason above it (universal-ctags; fails without it under
# FORCESCAPE_REQUIRE_ORACLES=1). Under a second.
add_test(NAME docs_function_length
  COMMAND ${FORCESCAPE_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/function_length_test.py ${PROJECT_SOURCE_DIR})
set_tests_properties(docs_function_length PROPERTIES LABELS "docs" SKIP_RETURN_CODE 77 TIMEOUT 60)
