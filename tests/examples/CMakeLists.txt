# The examples of examples/ end to end (label "examples"): each example's simulation run
# here (LAMMPS, Debian `lmp`, seconds), `forcescape run` on its run description, the
# store checked against the simulation's own output and the example's physics bound,
# the report rendered in headless Chromium. Skip visibly without lmp, chromium or h5py
# (failures under FORCESCAPE_REQUIRE_ORACLES=1).
find_program(FORCESCAPE_LMP lmp)
foreach(example compression-3d intruder-2d shear-2d slider-2d)
  if(EXISTS ${PROJECT_SOURCE_DIR}/examples/${example})
    add_test(NAME example_${example}
      COMMAND ${FORCESCAPE_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_example.py ${example}
              "${FORCESCAPE_LMP}" ${PROJECT_SOURCE_DIR}/examples/${example} $<TARGET_FILE:forcescape>
              ${CMAKE_CURRENT_BINARY_DIR}/${example})
    set_tests_properties(example_${example} PROPERTIES LABELS examples SKIP_RETURN_CODE 77 TIMEOUT 600)
  endif()
endforeach()
