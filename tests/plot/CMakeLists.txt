# tests/plot/: the SVG chart of docs/performance (render_svg(Chart)), which only the
# benchmarks draw with: markers, the zero floor of a log axis, escaping, skipped points.
add_executable(plot_svg_chart_test svg_chart_test.cpp)
target_link_libraries(plot_svg_chart_test PRIVATE forcescape_plot GTest::gtest_main forcescape_warnings)
gtest_discover_tests(plot_svg_chart_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS plot)
