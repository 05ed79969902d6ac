# pipeline/: the main job. Run description (TOML via toml++), the planner, streamed
# and resumable execution, the HDF5 store (HDF5 stays PRIVATE: no public header includes
# it), CSV export and the self-contained HTML report (inline SVG, PNG via zlib).
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(ZLIB REQUIRED)
find_package(tomlplusplus 3.3 REQUIRED)  # run descriptions (libtomlplusplus-dev)
file(GLOB FORCESCAPE_PIPELINE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(forcescape_pipeline ${FORCESCAPE_PIPELINE_SOURCES})
target_include_directories(forcescape_pipeline PUBLIC include)
target_include_directories(forcescape_pipeline SYSTEM PRIVATE ${HDF5_INCLUDE_DIRS})
target_compile_definitions(forcescape_pipeline PRIVATE ${HDF5_DEFINITIONS})
target_link_libraries(forcescape_pipeline
  PUBLIC forcescape_topology forcescape_io forcescape_plot Threads::Threads
  PRIVATE forcescape_imaging forcescape_dem forcescape_correlate forcescape_synthetic forcescape_version
          ${HDF5_C_LIBRARIES} ZLIB::ZLIB tomlplusplus::tomlplusplus forcescape_warnings)
add_dependencies(forcescape_pipeline forcescape_commit)
if(FORCESCAPE_MPI)
  if(NOT HDF5_IS_PARALLEL)
    message(FATAL_ERROR "FORCESCAPE_MPI=ON needs parallel HDF5 (Debian: libhdf5-openmpi-dev); found ${HDF5_C_LIBRARIES}")
  endif()
  target_compile_definitions(forcescape_pipeline PRIVATE FORCESCAPE_MPI=1)
endif()
target_link_libraries(forcescape_pipeline PRIVATE forcescape_hdf5_mpi)
