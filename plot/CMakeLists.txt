# plot/: the SVG charts of the project, standard library only: the HTML report's inline
# plots (svg_plot.hpp: lines, scatter, bands, heat maps with colour bar) and the
# benchmarks' log-scale charts (svg_chart.hpp), on one set of primitives. Kept apart from
# pipeline so that the benchmarks draw charts without linking HDF5.
add_library(forcescape_plot src/svg_plot.cpp src/svg_chart.cpp)
target_include_directories(forcescape_plot PUBLIC include)
target_link_libraries(forcescape_plot PRIVATE forcescape_warnings)
