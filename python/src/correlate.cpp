#include "common.hpp"
namespace forcescape::python {
void bind_correlate(py::module_& m) { (void)m; }
}  // namespace forcescape::python
