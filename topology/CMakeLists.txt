# topology/: the persistence engine (cubical and flag-complex persistence, measures,
# distances). Standard library only; never does I/O. Every src/*.cpp is part of it.
file(GLOB FORCESCAPE_TOPOLOGY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(forcescape_topology ${FORCESCAPE_TOPOLOGY_SOURCES})
target_include_directories(forcescape_topology PUBLIC include)
target_link_libraries(forcescape_topology PUBLIC forcescape_common Threads::Threads PRIVATE forcescape_warnings)
