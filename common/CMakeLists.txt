# common/: the internal layer under topology (std only, header-only): the one thread
# pool / parallel-for with exception propagation, and the out-of-memory error every
# layer reports through. Nothing here does I/O.
add_library(forcescape_common INTERFACE)
target_include_directories(forcescape_common INTERFACE include)
target_link_libraries(forcescape_common INTERFACE Threads::Threads)
