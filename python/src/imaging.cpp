#include "common.hpp"
namespace forcescape::python {
void bind_imaging(py::module_& m) { (void)m; }
}  // namespace forcescape::python
