# python/: the `forcescape` Python package (pybind11). The extension forcescape._core
# binds the libraries' public headers; the package's .py files wrap it in numpy terms.
# Built for Debian's /usr/bin/python3 (the interpreter that sees python3-numpy, -gudhi,
# -pot, -h5py). The package is assembled in ${CMAKE_BINARY_DIR}/python/forcescape
# (PYTHONPATH=build/python) and installed by `cmake --install BUILD --component python`
# into FORCESCAPE_PYTHON_SITE (default: that interpreter's site directory).
if(FORCESCAPE_SANITIZE)
  # An ASan-instrumented extension cannot be loaded by an uninstrumented interpreter.
  message(STATUS "forcescape python: not built with FORCESCAPE_SANITIZE=${FORCESCAPE_SANITIZE}")
  return()
endif()
set(FORCESCAPE_PYTHON_EXECUTABLE "/usr/bin/python3" CACHE FILEPATH
    "The interpreter the package is built for (Debian's: sees python3-numpy, -gudhi, -pot, -h5py)")
set(Python_EXECUTABLE "${FORCESCAPE_PYTHON_EXECUTABLE}" CACHE FILEPATH "" FORCE)
set(PYBIND11_PYTHON_VERSION 3 CACHE STRING "")
find_package(Python COMPONENTS Interpreter Development.Module REQUIRED)
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 CONFIG)
if(NOT pybind11_FOUND)
  message(FATAL_ERROR "forcescape python: pybind11 not found (Debian: apt-get install pybind11-dev "
                      "python3-dev, as scripts/install-deps.sh does), or configure with "
                      "-DFORCESCAPE_BUILD_PYTHON=OFF")
endif()

# The project's libraries are static; an extension module needs position-independent
# code in everything it links. Only these targets, only when the package is built
# (measured: bench/topology is not slower, docs/python.md "Cost of -fPIC").
set(FORCESCAPE_PYTHON_LINKED forcescape_topology forcescape_io forcescape_correlate
    forcescape_imaging forcescape_dem forcescape_dem_geometry forcescape_pipeline
    forcescape_plot forcescape_synthetic)
set_target_properties(${FORCESCAPE_PYTHON_LINKED} PROPERTIES POSITION_INDEPENDENT_CODE ON)
# -fPIC alone makes every global function interposable (calls through the PLT, no
# inlining across functions of the same library); the libraries are linked statically,
# nothing interposes them. Without this flag bench_topology's 2048^2 frame was 2-3% slower.
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  foreach(t ${FORCESCAPE_PYTHON_LINKED})
    target_compile_options(${t} PRIVATE -fno-semantic-interposition)
  endforeach()
endif()

set(FORCESCAPE_PYTHON_PKG ${CMAKE_BINARY_DIR}/python/forcescape)
pybind11_add_module(forcescape_python MODULE
  src/module.cpp src/topology.cpp src/imaging.cpp src/correlate.cpp src/dem.cpp src/pipeline.cpp)
set_target_properties(forcescape_python PROPERTIES OUTPUT_NAME _core
  LIBRARY_OUTPUT_DIRECTORY ${FORCESCAPE_PYTHON_PKG})
target_include_directories(forcescape_python PRIVATE src)
target_link_libraries(forcescape_python PRIVATE forcescape_topology forcescape_io
  forcescape_correlate forcescape_imaging forcescape_dem forcescape_pipeline forcescape_version
  forcescape_warnings)

# The .py files next to the extension (copied at build time, so edits are picked up).
file(GLOB FORCESCAPE_PYTHON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/forcescape/*.py)
set(FORCESCAPE_PYTHON_COPIES)
foreach(f ${FORCESCAPE_PYTHON_SOURCES})
  get_filename_component(n ${f} NAME)
  add_custom_command(OUTPUT ${FORCESCAPE_PYTHON_PKG}/${n}
    COMMAND ${CMAKE_COMMAND} -E copy_if_different ${f} ${FORCESCAPE_PYTHON_PKG}/${n}
    DEPENDS ${f} VERBATIM)
  list(APPEND FORCESCAPE_PYTHON_COPIES ${FORCESCAPE_PYTHON_PKG}/${n})
endforeach()
add_custom_target(forcescape_python_files ALL DEPENDS ${FORCESCAPE_PYTHON_COPIES})
add_dependencies(forcescape_python forcescape_python_files)

execute_process(COMMAND ${Python_EXECUTABLE} -c
  "import sysconfig; print(sysconfig.get_path('platlib'))"
  OUTPUT_VARIABLE FORCESCAPE_PYTHON_SITE_DEFAULT OUTPUT_STRIP_TRAILING_WHITESPACE)
set(FORCESCAPE_PYTHON_SITE "${FORCESCAPE_PYTHON_SITE_DEFAULT}" CACHE PATH
    "Where `cmake --install BUILD --component python` puts the forcescape package")
install(TARGETS forcescape_python LIBRARY DESTINATION ${FORCESCAPE_PYTHON_SITE}/forcescape
        COMPONENT python)
install(FILES ${FORCESCAPE_PYTHON_SOURCES} DESTINATION ${FORCESCAPE_PYTHON_SITE}/forcescape
        COMPONENT python)

if(FORCESCAPE_BUILD_TESTS)
  add_test(NAME python_pytest
    COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests
    WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
  set_tests_properties(python_pytest PROPERTIES LABELS "python" SKIP_RETURN_CODE 77 TIMEOUT 900
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;FORCESCAPE_SHARED_DATA=${FORCESCAPE_SHARED_DATA};FORCESCAPE_BUILD_DIR=${CMAKE_BINARY_DIR}")
  # The user's script of issue 18's "Done when": all of Deliver 2 on numpy arrays, checked
  # against gudhi, ending with the speed against gudhi.CubicalComplex (printed, not asserted).
  add_test(NAME python_tour
    COMMAND ${Python_EXECUTABLE} ${PROJECT_SOURCE_DIR}/examples/python/tour.py
            --data ${FORCESCAPE_SHARED_DATA} --out ${CMAKE_BINARY_DIR}/python_tour)
  set_tests_properties(python_tour PROPERTIES LABELS "python" TIMEOUT 900
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python")
endif()
