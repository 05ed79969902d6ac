# io/: text formats shared by the front ends (diagram CSV, edge lists), the InputError
# type, the logger, OutputFile (every plain output: written aside, renamed, checked) and
# the interrupt flag. No heavy dependencies.
add_library(forcescape_io
  src/error.cpp src/log.cpp src/csv.cpp src/diagram_csv.cpp src/edge_list_csv.cpp
  src/output_file.cpp src/interrupt.cpp src/budget.cpp src/inputs.cpp src/stderr_capture.cpp)
target_include_directories(forcescape_io PUBLIC include)
target_link_libraries(forcescape_io PUBLIC forcescape_topology PRIVATE forcescape_warnings)
