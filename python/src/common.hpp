// Shared helpers of the forcescape._core extension.
#pragma once
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "forcescape/topology/diagram.hpp"

namespace forcescape::python {
namespace py = pybind11;

// A 1-D numpy array of T owning a std::vector's contents (moved, no copy).
template <class T>
py::array_t<T> to_numpy(std::vector<T>&& v) {
  auto* heap = new std::vector<T>(std::move(v));
  py::capsule owner(heap, [](void* p) { delete static_cast<std::vector<T>*>(p); });
  return py::array_t<T>({static_cast<py::ssize_t>(heap->size())}, {sizeof(T)}, heap->data(), owner);
}

// One field of every item of a sequence as a 1-D numpy array of T:
// column<double>(d.points, &Point::birth), or with a callable.
template <class T, class Seq, class F>
py::array_t<T> column(const Seq& items, F&& field) {
  std::vector<T> v;
  v.reserve(items.size());
  for (const auto& x : items) v.push_back(static_cast<T>(std::invoke(field, x)));
  return to_numpy(std::move(v));
}
// A bool field as a numpy bool array (through uint8: vector<bool> has no data()).
template <class Seq, class F>
py::object flag_column(const Seq& items, F&& field) {
  return column<std::uint8_t>(items, std::forward<F>(field)).attr("view")("bool");
}

// A 1-D contiguous double view of any numeric sequence (copies only when needed).
using DoubleArray = py::array_t<double, py::array::c_style | py::array::forcecast>;
inline std::span<const double> as_span(const DoubleArray& a) {
  if (a.ndim() != 1) throw py::value_error("expected a 1-D array, got " + std::to_string(a.ndim()) + "-D");
  return {a.data(), static_cast<std::size_t>(a.size())};
}

// The Diagram's columns as numpy arrays (dict: dim, birth, death, essential, birth_cell,
// death_cell, floor, shape, cell_kind). cell_map (grids): engine index -> caller's index.
py::dict diagram_to_dict(const topology::Diagram& d);
// The inverse: columns (as diagram_to_dict produces) -> an engine Diagram.
topology::Diagram diagram_from_columns(py::object dim, py::object birth, py::object death,
                                       py::object essential, py::object birth_cell,
                                       py::object death_cell, double floor);

void bind_topology(py::module_& m);
void bind_imaging(py::module_& m);
void bind_correlate(py::module_& m);
void bind_dem(py::module_& m);
void bind_pipeline(py::module_& m);

}  // namespace forcescape::python
