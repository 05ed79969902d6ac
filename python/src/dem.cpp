#include "common.hpp"
namespace forcescape::python {
void bind_dem(py::module_& m) { (void)m; }
}  // namespace forcescape::python
