# correlate/: time series. Lag cross-correlation (direct and FFT, R's ccf convention),
# significance by surrogates, moving-window correlation, resampling, slip events,
# event-aligned averages and predictive power. The standard library and FFTW3; its one piece of
# I/O is the time-series text reader. Errors are io::InputError; the reader bounds its
# lines by io's memory budget (io::max_line_bytes), so it links forcescape_io; gzipped
# files are read through zlib. Transforms are FFTW3's (double, libfftw3-dev; private: only
# src/fft.cpp includes its header).
add_library(forcescape_correlate
  src/fft.cpp src/normal_quantile.cpp src/lag_correlation.cpp src/surrogates.cpp
  src/moving_correlation.cpp src/resample.cpp src/slip_events.cpp src/epoch_average.cpp
  src/predictive_power.cpp src/series_table.cpp)
target_include_directories(forcescape_correlate PUBLIC include
  $<TARGET_PROPERTY:forcescape_io,INTERFACE_INCLUDE_DIRECTORIES>)
find_package(ZLIB REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(FORCESCAPE_FFTW3 REQUIRED IMPORTED_TARGET GLOBAL fftw3)
target_link_libraries(forcescape_correlate PRIVATE forcescape_common forcescape_io ZLIB::ZLIB
  PkgConfig::FORCESCAPE_FFTW3 forcescape_warnings)
