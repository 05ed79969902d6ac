# correlate/: time series. Lag cross-correlation (direct and FFT, R's ccf convention),
# significance by surrogates, moving-window correlation, resampling, slip events,
# event-aligned averages and predictive power. Standard library only; its one piece of
# I/O is the time-series text reader. Errors are io::InputError; the reader bounds its
# lines by io's memory budget (io::max_line_bytes), so it links forcescape_io; gzipped
# files are read through zlib.
add_library(forcescape_correlate
  src/fft.cpp src/normal_quantile.cpp src/lag_correlation.cpp src/surrogates.cpp
  src/moving_correlation.cpp src/resample.cpp src/slip_events.cpp src/epoch_average.cpp
  src/predictive_power.cpp src/series_table.cpp)
target_include_directories(forcescape_correlate PUBLIC include
  $<TARGET_PROPERTY:forcescape_io,INTERFACE_INCLUDE_DIRECTORIES>)
find_package(ZLIB REQUIRED)
target_link_libraries(forcescape_correlate PRIVATE forcescape_common forcescape_io ZLIB::ZLIB forcescape_warnings)
