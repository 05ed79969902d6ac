# common/: the internal layer under topology (std and POSIX only, header-only): the one thread
# pool / parallel-for with exception propagation, the out-of-memory error every layer
# reports through, huge-page memory (huge_pages.hpp), the number formatter
# (number_format.hpp: files and messages), the radix sort (radix_sort.hpp), the field splitter (split.hpp), the union-find `find`
# (union_find.hpp) and the plugin loader (plugin_loader.hpp: dlopen; its two users link
# ${CMAKE_DL_LIBS}): one owner each. Nothing here reads or writes data files. One header,
# hdf5_number_type.hpp, needs <hdf5.h>: only the store and the H5MD plugin include it.
add_library(forcescape_common INTERFACE)
target_include_directories(forcescape_common INTERFACE include)
target_link_libraries(forcescape_common INTERFACE Threads::Threads)
