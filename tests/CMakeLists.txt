# Tests: GoogleTest unit/property tests, plus differential tests against oracles
# (GUDHI C++ headers, python3-gudhi / POT / OpenCV-Python / R through /usr/bin/python3).
find_package(GTest REQUIRED)
include(GoogleTest)
set(FORCESCAPE_SHARED_DATA "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH
    "Real photoelastic and DEM data (tests skip visibly when absent)")
set(FORCESCAPE_PYTHON "/usr/bin/python3" CACHE FILEPATH "Debian's python (sees apt packages)")

foreach(sub common topology io correlate imaging dem distances synthetic pipeline plot stress cli examples report docs)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt)
    add_subdirectory(${sub})
  endif()
endforeach()
