// forcescape._core: the C++ libraries in numpy terms (the package's .py files wrap it).
#include <new>
#include <stdexcept>

#include "common.hpp"
#include "forcescape/common/out_of_memory.hpp"
#include "forcescape/io/error.hpp"
#include "forcescape/version.hpp"

namespace py = pybind11;

PYBIND11_MODULE(_core, m) {
  m.doc() = "forcescape's C++ engine (use the forcescape package, not this module)";
  m.attr("__version__") = forcescape::version;
  // io::InputError (a file's content is wrong: "<file>:<line>: <what>") -> InputError,
  // a ValueError. Files that cannot be opened are OSErrors raised before the C++ call.
  static py::exception<forcescape::io::InputError> input_error(m, "InputError", PyExc_ValueError);
  input_error.attr("__doc__") =
      "A file's content is wrong (a reader's error: '<file>:<line>: <what>'). A ValueError; "
      "files that cannot be opened raise OSError naming the file.";
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const forcescape::io::InputError& e) {
      PyErr_SetString(input_error.ptr(), e.what());
    } catch (const forcescape::common::OutOfMemory& e) {
      PyErr_SetString(PyExc_MemoryError, e.what());
    }
  });
  forcescape::python::bind_topology(m);
  forcescape::python::bind_imaging(m);
  forcescape::python::bind_correlate(m);
  forcescape::python::bind_dem(m);
  forcescape::python::bind_pipeline(m);
}
