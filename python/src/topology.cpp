// Persistence (cubical, flag), distances and measures, on numpy arrays.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>

#include "common.hpp"
#include "interruptible.hpp"
#include "forcescape/topology/cubical_persistence.hpp"
#include "forcescape/topology/distance_series.hpp"
#include "forcescape/topology/flag_persistence.hpp"
#include "forcescape/topology/measures.hpp"
#include "forcescape/topology/wasserstein.hpp"
#include "forcescape/topology/weighted_graph.hpp"

namespace forcescape::python {
namespace {

using topology::Diagram;

// CLOCK_MONOTONIC in seconds: the clock of Python's time.monotonic().
double now_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
using topology::DimSet;

DimSet dims_of(const std::vector<int>& dims, int max_allowed, const char* what) {
  if (dims.empty()) throw py::value_error("dims is empty: ask for at least one dimension");
  DimSet s;
  for (int d : dims) {
    if (d < 0 || d > max_allowed)
      throw py::value_error("dims: " + std::to_string(d) + " is not a homology dimension of " + what +
                            " (0.." + std::to_string(max_allowed) + ")");
    s.add(d);
  }
  return s;
}

struct Result {
  Diagram dg;
  double t0 = 0, t1 = 0;
};

// How a numpy array's memory maps onto the engine's x-fastest grid.
struct Layout {
  int ndim = 0;
  std::array<py::ssize_t, 3> shape{1, 1, 1};   // the caller's axes
  std::array<int, 3> engine_axis{0, 1, 2};     // engine coordinate c -> caller's axis
  std::array<bool, 3> flipped{false, false, false};  // per engine coordinate
  const char* base = nullptr;                  // lowest address
  std::array<std::int64_t, 3> n{1, 1, 1};      // nx, ny, nz
  bool c_order = false;                        // engine index == caller's C-order index
};

// A layout the engine can read in place: the strides are, up to sign and a permutation
// of the axes, those of a contiguous array (C order, F order, transposes, flips).
bool zero_copy_layout(const py::array& a, Layout& L) {
  L.ndim = static_cast<int>(a.ndim());
  const py::ssize_t item = a.itemsize();
  std::vector<int> axes(L.ndim);
  std::iota(axes.begin(), axes.end(), 0);
  for (int i = 0; i < L.ndim; ++i) L.shape[i] = a.shape(i);
  // Fastest first; axes of extent 1 carry no information (any stride), put them last.
  std::stable_sort(axes.begin(), axes.end(), [&](int p, int q) {
    const bool p1 = a.shape(p) == 1, q1 = a.shape(q) == 1;
    if (p1 != q1) return q1;
    if (p1) return p > q;  // keep the slowest-first order of unit axes
    return std::llabs(a.strides(p)) < std::llabs(a.strides(q));
  });
  // Engine x = the fastest axis. Unit axes: C order puts the last numpy axis fastest.
  py::ssize_t expect = item;
  const char* base = static_cast<const char*>(a.data());
  for (int c = 0; c < L.ndim; ++c) {
    const int ax = axes[c];
    const py::ssize_t ext = a.shape(ax), st = a.strides(ax);
    if (ext != 1) {
      if (std::llabs(st) != expect) return false;
      if (st < 0) {
        L.flipped[c] = true;
        base += (ext - 1) * st;
      }
    }
    expect *= ext;
    L.engine_axis[c] = ax;
    L.n[c] = ext;
  }
  L.base = base;
  // C order: engine axes are the numpy axes reversed, none flipped (unit axes aside).
  L.c_order = true;
  for (int c = 0; c < L.ndim; ++c)
    if (a.shape(L.engine_axis[c]) != 1 && (L.engine_axis[c] != L.ndim - 1 - c || L.flipped[c]))
      L.c_order = false;
  if (L.c_order)
    for (int c = 0; c < L.ndim; ++c) L.engine_axis[c] = L.ndim - 1 - c;
  return true;
}

// Engine linear index -> the caller's C-order index.
std::int64_t caller_index(const Layout& L, std::int64_t i) {
  if (i < 0 || L.c_order) return i;
  std::array<std::int64_t, 3> idx{0, 0, 0};  // per caller axis
  for (int c = 0; c < L.ndim; ++c) {
    std::int64_t x = i % L.n[c];
    i /= L.n[c];
    if (L.flipped[c]) x = L.n[c] - 1 - x;
    idx[L.engine_axis[c]] = x;
  }
  std::int64_t out = 0;
  for (int ax = 0; ax < L.ndim; ++ax) out = out * L.shape[ax] + idx[ax];
  return out;
}

// Sublevel mode on unsigned data: the complement (max - v) is exact and keeps the type.
template <class T>
py::array complement(const py::array& a) {
  py::array_t<T, py::array::c_style> out(std::vector<py::ssize_t>(a.shape(), a.shape() + a.ndim()));
  py::array_t<T, py::array::c_style | py::array::forcecast> in(a);
  const T* s = in.data();
  T* d = out.mutable_data();
  const T top = std::numeric_limits<T>::max();
  for (py::ssize_t i = 0, n = in.size(); i < n; ++i) d[i] = static_cast<T>(top - s[i]);
  return out;
}
template <class T>
py::array negated(const py::array& a) {
  py::array_t<T, py::array::c_style> out(std::vector<py::ssize_t>(a.shape(), a.shape() + a.ndim()));
  py::array_t<T, py::array::c_style | py::array::forcecast> in(a);
  const T* s = in.data();
  T* d = out.mutable_data();
  for (py::ssize_t i = 0, n = in.size(); i < n; ++i) d[i] = -s[i];
  return out;
}

template <class T>
Diagram run_cubical(const Layout& L, const topology::CubicalOptions& opt) {
  topology::GridView<T> g{reinterpret_cast<const T*>(L.base), L.n[0], L.n[1], L.n[2]};
  return topology::cubical_persistence(g, opt);
}

std::string dtype_name(const py::array& a) { return py::str(a.dtype()).cast<std::string>(); }

enum PixelType { U8, U16, F32, F64 };

// The dims, connectivity, threads and algorithm of a 2D image or 3D volume (its shape
// checked first).
topology::CubicalOptions cubical_options(const py::array& a, const std::vector<int>& dims, int connectivity,
                                         const py::object& threads_obj, bool reference_algorithm) {
  const int nd = static_cast<int>(a.ndim());
  if (nd != 2 && nd != 3)
    throw py::value_error("cubical_persistence takes a 2D image or a 3D volume; got a " +
                          std::to_string(nd) + "-D array of shape " + py::str(a.attr("shape")).cast<std::string>());
  for (int i = 0; i < nd; ++i)
    if (a.shape(i) < 2)
      throw py::value_error("cubical_persistence: every axis needs at least 2 pixels; axis " +
                            std::to_string(i) + " has " + std::to_string(a.shape(i)));
  topology::CubicalOptions opt;
  opt.dims = dims_of(dims, nd - 1, nd == 2 ? "a 2D image" : "a 3D volume");
  if (connectivity == (nd == 2 ? 8 : 26))
    opt.connectivity = topology::Connectivity::top_cells;
  else if (connectivity == (nd == 2 ? 4 : 6))
    opt.connectivity = topology::Connectivity::vertices;
  else
    throw py::value_error("connectivity " + std::to_string(connectivity) + " is not one of " +
                          (nd == 2 ? "8 (pixels as top cells, corners connect) or 4 (pixels as vertices)"
                                   : "26 (voxels as top cells) or 6 (voxels as vertices)"));
  if (!threads_obj.is_none()) {
    const long t = threads_obj.cast<long>();
    if (t < 1) throw py::value_error("threads must be >= 1 (or None: one per pass), got " + std::to_string(t));
    opt.threads = static_cast<unsigned>(t);
  }
  opt.reference_algorithm = reference_algorithm;
  return opt;
}

// The engine's pixel type of a (made native-endian first, `swapped`; bool viewed as
// uint8).
PixelType pixel_type(py::array& a, bool& swapped) {
  swapped = false;
  if (a.itemsize() > 1 && !a.dtype().attr("isnative").cast<bool>()) {
    // Big-endian data (e.g. from a FITS or HDF5 file): the engine reads native values.
    a = a.attr("astype")(a.dtype().attr("newbyteorder")("="));
    swapped = true;
  }
  const char kind = a.dtype().kind();
  const auto item = a.itemsize();
  if (kind == 'u' && item == 1) return U8;
  if (kind == 'u' && item == 2) return U16;
  if (kind == 'f' && item == 4) return F32;
  if (kind == 'f' && item == 8) return F64;
  if (kind == 'b') {
    a = a.attr("view")("uint8");  // same bytes: False = 0, True = 1
    return U8;
  }
  throw py::value_error("cubical_persistence takes uint8, uint16, float32 or float64 arrays (or bool); got " +
                        dtype_name(a) + ": convert it with .astype(np.float64) (or uint16 for integer counts)");
}

// Sublevel persistence = superlevel persistence of the reflected values, read back: a
// becomes top - v (unsigned) or -v (float). Returns the engine's floor (lowest(): the
// data's minimum, found once the layout is known).
double reflect_for_sublevel(py::array& a, PixelType type, bool superlevel, const py::object& floor_obj,
                            double& top) {
  top = 0;  // value v enters as top - v (unsigned) or -v (float)
  double floor = 0;
  if (!superlevel) {
    if (type == U8) { a = complement<std::uint8_t>(a); top = 255; }
    else if (type == U16) { a = complement<std::uint16_t>(a); top = 65535; }
    else if (type == F32) a = negated<float>(a);
    else a = negated<double>(a);
    if (floor_obj.is_none()) {
      // The full sublevel filtration: the ceiling is the largest value.
      floor = std::numeric_limits<double>::lowest();
    } else {
      floor = top - floor_obj.cast<double>();
    }
  } else {
    floor = floor_obj.is_none() ? 0.0 : floor_obj.cast<double>();
  }
  if (std::isnan(floor)) throw py::value_error("floor is NaN");
  if (std::isinf(floor)) throw py::value_error("floor must be finite (values below it never enter; use the data's minimum for the full filtration)");
  return floor;
}

// The layout the engine reads a in place, or a C-ordered copy (allow_copy); copy=False
// refuses any copy, the reflection's and the byte swap's too.
Layout engine_layout(py::array& a, bool allow_copy, bool superlevel, bool swapped, bool& copied) {
  copied = !superlevel || swapped;
  Layout L;
  if (!zero_copy_layout(a, L)) {
    if (!allow_copy)
      throw py::value_error(
          "copy=False: this array's layout (strides " +
          py::str(a.attr("strides")).cast<std::string>() +
          ") cannot be read in place; only C- or F-ordered arrays, transposes and flips can");
    a = py::array::ensure(a, py::array::c_style);  // numpy makes the copy (tracemalloc sees it)
    copied = true;
    zero_copy_layout(a, L);
  } else if (!allow_copy && copied) {
    throw py::value_error(swapped ? "copy=False: the array is not in native byte order (a copy converts it)"
                                  : "copy=False: superlevel=False needs a reflected copy of the array");
  }
  return L;
}

// The smallest value (0 if it is not finite: the engine names the cell).
double data_minimum(const Layout& L, py::ssize_t n, PixelType type) {
  double mn = std::numeric_limits<double>::infinity();
  auto scan = [&](auto* p) {
    for (py::ssize_t i = 0; i < n; ++i) mn = std::min(mn, static_cast<double>(p[i]));
  };
  if (type == U8) scan(reinterpret_cast<const std::uint8_t*>(L.base));
  else if (type == U16) scan(reinterpret_cast<const std::uint16_t*>(L.base));
  else if (type == F32) scan(reinterpret_cast<const float*>(L.base));
  else scan(reinterpret_cast<const double*>(L.base));
  return std::isfinite(mn) ? mn : 0.0;  // NaN/inf: the engine names the cell
}

// The engine's call, interruptible. The task owns copies of everything it reads (it may
// outlive this call after Ctrl-C); `a` (the array L points into) is kept alive by
// run_interruptible.
std::shared_ptr<Result> run_engine(const Layout& L, const topology::CubicalOptions& opt, PixelType type,
                                   const py::array& a) {
  auto res = std::make_shared<Result>();
  run_interruptible(
      [L, opt, type, res] {
        res->t0 = now_seconds();
        switch (type) {
          case U8: res->dg = run_cubical<std::uint8_t>(L, opt); break;
          case U16: res->dg = run_cubical<std::uint16_t>(L, opt); break;
          case F32: res->dg = run_cubical<float>(L, opt); break;
          case F64: res->dg = run_cubical<double>(L, opt); break;
        }
        res->t1 = now_seconds();
      },
      a);
  return res;
}

// The diagram in the caller's terms: cells as C-order indices of the caller's array,
// values reflected back (sublevel).
void to_caller_terms(Diagram& dg, const Layout& L, bool superlevel, double top) {
  if (!L.c_order)
    for (auto& p : dg.points) {
      p.birth_cell = caller_index(L, p.birth_cell);
      p.death_cell = caller_index(L, p.death_cell);
    }
  if (!superlevel)
    for (auto& p : dg.points) {
      p.birth = top - p.birth;
      p.death = top - p.death;
      if (p.birth == 0) p.birth = 0;  // -0 -> +0
      if (p.death == 0) p.death = 0;
    }
}

// Returns (columns dict, copied: bool, compute seconds of the engine call alone).
py::tuple cubical(py::array a, std::vector<int> dims, bool superlevel, int connectivity,
                  py::object floor_obj, py::object threads_obj, bool allow_copy,
                  bool reference_algorithm) {
  topology::CubicalOptions opt = cubical_options(a, dims, connectivity, threads_obj, reference_algorithm);
  bool swapped = false;
  const PixelType type = pixel_type(a, swapped);
  double top = 0;
  double floor = reflect_for_sublevel(a, type, superlevel, floor_obj, top);
  bool copied = false;
  const Layout L = engine_layout(a, allow_copy, superlevel, swapped, copied);
  if (!superlevel && floor == std::numeric_limits<double>::lowest()) {
    // lowest() is finite but a ceiling at the data's max is what the user means: compute it.
    floor = data_minimum(L, a.size(), type);
  }
  opt.floor = floor;
  const auto res = run_engine(L, opt, type, a);
  Diagram dg = std::move(res->dg);
  const double t0 = res->t0, t1 = res->t1;
  to_caller_terms(dg, L, superlevel, top);
  py::dict out = diagram_to_dict(dg);
  out["floor"] = superlevel ? dg.floor : top - dg.floor;
  out["shape"] = a.attr("shape");
  out["superlevel"] = superlevel;
  return py::make_tuple(out, copied, py::make_tuple(t0, t1));
}

topology::WeightedGraph graph_of(py::array u_in, py::array v_in, py::array w_in) {
  using I64 = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>;
  if (u_in.ndim() != 1 || v_in.ndim() != 1 || w_in.ndim() != 1)
    throw py::value_error("u, v and weight must be 1-D arrays (one entry per contact)");
  if (u_in.size() != v_in.size() || u_in.size() != w_in.size())
    throw py::value_error("u, v and weight must have the same length; got " + std::to_string(u_in.size()) +
                          ", " + std::to_string(v_in.size()) + " and " + std::to_string(w_in.size()));
  for (auto* arr : {&u_in, &v_in}) {
    const char k = arr->dtype().kind();
    if (k != 'i' && k != 'u')
      throw py::value_error("u and v are particle ids and must be integer arrays; got " + dtype_name(*arr));
  }
  I64 u(u_in), v(v_in);
  DoubleArray w(w_in);
  topology::WeightedGraph g;
  g.edges.resize(static_cast<std::size_t>(u.size()));
  for (py::ssize_t i = 0; i < u.size(); ++i) g.edges[i] = {u.data()[i], v.data()[i], w.data()[i]};
  if (auto defect = topology::find_defect(g))
    throw py::value_error("contact " + std::to_string(defect->edge) + " (u=" +
                          std::to_string(g.edges[defect->edge].u) + ", v=" +
                          std::to_string(g.edges[defect->edge].v) + ", weight=" +
                          py::str(py::float_(g.edges[defect->edge].weight)).cast<std::string>() +
                          "): " + defect->what);
  return g;
}

py::tuple flag(py::array u, py::array v, py::array w, std::vector<int> dims, double floor) {
  topology::FlagOptions opt;
  opt.dims = dims_of(dims, 2, "a flag complex (up to tetrahedra)");
  if (!std::isfinite(floor)) throw py::value_error("floor must be finite");
  opt.floor = floor;
  topology::WeightedGraph g = graph_of(u, v, w);
  auto res = std::make_shared<Result>();
  auto graph = std::make_shared<topology::WeightedGraph>(std::move(g));
  run_interruptible(
      [graph, opt, res] {
        res->t0 = now_seconds();
        res->dg = topology::flag_persistence(*graph, opt);
        res->t1 = now_seconds();
      },
      py::none());
  Diagram dg = std::move(res->dg);
  const double t0 = res->t0, t1 = res->t1;
  py::dict out = diagram_to_dict(dg);
  out["floor"] = dg.floor;
  out["shape"] = py::none();
  out["superlevel"] = true;
  return py::make_tuple(out, false, py::make_tuple(t0, t1));
}

std::vector<topology::PersistencePoint> points_of(py::array b_in, py::array d_in, py::object ess_in) {
  DoubleArray b(b_in), d(d_in);
  if (b.ndim() != 1 || d.ndim() != 1 || b.size() != d.size())
    throw py::value_error("a diagram needs births and deaths of the same length");
  std::vector<topology::PersistencePoint> pts(static_cast<std::size_t>(b.size()));
  py::array_t<bool, py::array::c_style | py::array::forcecast> e;
  if (!ess_in.is_none()) e = ess_in.cast<py::array>();
  for (std::size_t i = 0; i < pts.size(); ++i) {
    pts[i].birth = b.data()[i];
    pts[i].death = d.data()[i];
    if (!ess_in.is_none()) pts[i].essential = e.data()[i];
  }
  return pts;
}

topology::WassersteinOptions wopts(double q, double rel_error, bool essentials_separately) {
  if (!(q >= 1)) throw py::value_error("q must be >= 1 (or inf for the bottleneck distance), got " +
                                       py::str(py::float_(q)).cast<std::string>());
  if (!(rel_error >= 0) || std::isinf(rel_error))
    throw py::value_error("rel_error must be a finite number >= 0 (0 = exact)");
  return {q, rel_error, essentials_separately};
}

py::tuple wasserstein_points(py::array ab, py::array ad, py::object ae, py::array bb, py::array bd,
                             py::object be, double q, double rel_error, bool ess) {
  auto pa = std::make_shared<std::vector<topology::PersistencePoint>>(points_of(ab, ad, ae));
  auto pb = std::make_shared<std::vector<topology::PersistencePoint>>(points_of(bb, bd, be));
  auto o = wopts(q, rel_error, ess);
  const topology::DistanceResult r = cancellable([pa, pb, o] {
    return topology::wasserstein(std::span<const topology::PersistencePoint>(*pa),
                                 std::span<const topology::PersistencePoint>(*pb), o);
  });
  return py::make_tuple(r.value, r.lower, r.upper);
}

std::vector<Diagram> diagrams_of(py::list frames) {
  std::vector<Diagram> out;
  out.reserve(frames.size());
  for (py::handle f : frames) {
    py::dict c = f.cast<py::dict>();
    out.push_back(diagram_from_columns(c["dim"], c["birth"], c["death"], c["essential"],
                                       c["birth_cell"], c["death_cell"], c["floor"].cast<double>()));
  }
  return out;
}

py::array_t<double> series(py::list frames, int dim, int stride, double q, double rel_error, bool ess,
                           py::object particles) {
  if (stride < 1) throw py::value_error("stride must be >= 1");
  auto ds = std::make_shared<std::vector<Diagram>>(diagrams_of(frames));
  topology::SeriesOptions o{dim, stride, wopts(q, rel_error, ess)};
  auto parts = std::make_shared<std::vector<double>>();
  if (!particles.is_none()) {
    DoubleArray p(particles.cast<py::array>());
    parts->assign(p.data(), p.data() + p.size());
    if (parts->size() != ds->size()) throw py::value_error("particles needs one count per frame");
  }
  const std::vector<topology::DistanceResult> r =
      cancellable([ds, o, parts] { return topology::distance_series(*ds, o, *parts); });
  std::vector<double> v(r.size());
  for (std::size_t i = 0; i < r.size(); ++i) v[i] = r[i].value;
  return to_numpy(std::move(v));
}

py::array_t<double> matrix(py::list frames, int dim, double q, double rel_error, bool ess, unsigned threads) {
  auto ds = std::make_shared<std::vector<Diagram>>(diagrams_of(frames));
  auto o = wopts(q, rel_error, ess);
  const topology::DistanceMatrix m =
      cancellable([ds, dim, o, threads] { return topology::distance_matrix(*ds, dim, o, {}, threads); });
  py::array_t<double> out({static_cast<py::ssize_t>(m.n), static_cast<py::ssize_t>(m.n)});
  double* p = out.mutable_data();
  for (std::size_t i = 0; i < m.n * m.n; ++i) p[i] = m.values[i].value;
  return out;
}

double exact_lifespan_sum(py::array b_in, py::array d_in) {
  DoubleArray b(b_in), d(d_in);
  topology::CompensatedSum s;
  for (py::ssize_t i = 0; i < b.size(); ++i) s.add(b.data()[i] - d.data()[i]);
  return s.value();
}

}  // namespace

py::dict diagram_to_dict(const Diagram& d) {
  using P = topology::PersistencePoint;
  py::dict out;
  out["dim"] = column<std::int32_t>(d.points, &P::dim);
  out["birth"] = column<double>(d.points, &P::birth);
  out["death"] = column<double>(d.points, &P::death);
  out["essential"] = flag_column(d.points, &P::essential);
  out["birth_cell"] = column<std::int64_t>(d.points, &P::birth_cell);
  out["death_cell"] = column<std::int64_t>(d.points, &P::death_cell);
  out["cell_kind"] = d.cell_kind == topology::CellKind::grid ? "grid"
                     : d.cell_kind == topology::CellKind::graph_edge ? "graph_edge" : "none";
  return out;
}

Diagram diagram_from_columns(py::object dim, py::object birth, py::object death, py::object essential,
                             py::object birth_cell, py::object death_cell, double floor) {
  using I64 = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>;
  I64 dm(dim.cast<py::array>()), bc(birth_cell.cast<py::array>()), dc(death_cell.cast<py::array>());
  DoubleArray b(birth.cast<py::array>()), d(death.cast<py::array>());
  py::array_t<bool, py::array::c_style | py::array::forcecast> e(essential.cast<py::array>());
  const py::ssize_t n = b.size();
  if (d.size() != n || dm.size() != n || e.size() != n || bc.size() != n || dc.size() != n)
    throw py::value_error("a diagram's columns must have the same length");
  Diagram out;
  out.floor = floor;
  out.points.resize(static_cast<std::size_t>(n));
  for (py::ssize_t i = 0; i < n; ++i)
    out.points[i] = {b.data()[i], d.data()[i], bc.data()[i], dc.data()[i],
                     static_cast<std::int32_t>(dm.data()[i]), e.data()[i]};
  return out;
}

void bind_topology(py::module_& m) {
  m.def("cubical", &cubical, py::arg("array"), py::arg("dims"), py::arg("superlevel"),
        py::arg("connectivity"), py::arg("floor"), py::arg("threads"), py::arg("allow_copy"),
        py::arg("reference_algorithm") = false);
  m.def("flag", &flag, py::arg("u"), py::arg("v"), py::arg("weight"), py::arg("dims"), py::arg("floor"));
  m.def("wasserstein_points", &wasserstein_points);
  m.def("distance_series", &series);
  m.def("distance_matrix", &matrix);
  m.def("exact_lifespan_sum", &exact_lifespan_sum);
  // For the tests of cancellation: stopped and abandoned computations so far, and how many
  // abandoned ones still run.
  m.def("cancel_stats", [] {
    py::dict d;
    d["cancelled"] = cancel_stats().cancelled.load();
    d["abandoned"] = cancel_stats().abandoned.load();
    d["running_abandoned"] = running_orphans();
    return d;
  });
}

}  // namespace forcescape::python
