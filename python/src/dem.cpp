// DEM frames as an iterator: LAMMPS / LIGGGHTS dump pairs, in-house CSV tables, PeGS2
// solutions; and the frames' classical, dynamic and slab measures.
#include <cmath>
#include <functional>
#include <memory>

#include "common.hpp"
#include "interruptible.hpp"
#include "forcescape/dem/classical_measures.hpp"
#include "forcescape/dem/column_map.hpp"
#include "forcescape/dem/csv_import.hpp"
#include "forcescape/dem/graph_view.hpp"
#include "forcescape/dem/lammps_import.hpp"
#include "forcescape/dem/pegs2_import.hpp"
#include "forcescape/dem/source_options.hpp"

namespace forcescape::python {
namespace {

// Any of the three sources, one frame at a time. The source object is shared with the
// reading task (a cancelled read that outlives its call keeps it alive).
struct Reader {
  std::shared_ptr<void> owner;
  std::function<bool(dem::ContactNetwork&)> next;
  bool broken = false;  // a read was interrupted: the file position is mid-frame
};

dem::ImportOptions import_options(const std::string& wall_types, const std::string& wall_ids, int dimension,
                                  bool skip_unmatched, std::vector<std::string> keep) {
  dem::ImportOptions o;
  try {
    if (!wall_types.empty())
      for (auto t : dem::parse_id_list(wall_types, "wall_types")) o.walls.types.push_back(static_cast<int>(t));
    if (!wall_ids.empty()) o.walls.ids = dem::parse_id_list(wall_ids, "wall_ids");
  } catch (const std::invalid_argument& e) {
    throw py::value_error(e.what());
  }
  if (dimension != 0 && dimension != 2 && dimension != 3)
    throw py::value_error("dimension must be 0 (from the data), 2 or 3; got " + std::to_string(dimension));
  o.dimension = dimension;
  o.skip_unmatched = skip_unmatched;
  o.keep_columns = std::move(keep);
  return o;
}

dem::ColumnMap column_map(const std::string& columns) {
  try {
    return dem::ColumnMap::parse(columns);
  } catch (const std::invalid_argument& e) {
    throw py::value_error(std::string("columns: ") + e.what());
  }
}

py::array_t<double> vec3s(const std::vector<dem::Particle>& ps, dem::Vec3 dem::Particle::*f) {
  py::array_t<double> out({static_cast<py::ssize_t>(ps.size()), py::ssize_t{3}});
  double* p = out.mutable_data();
  for (std::size_t i = 0; i < ps.size(); ++i) {
    const dem::Vec3& v = ps[i].*f;
    p[3 * i] = v.x;
    p[3 * i + 1] = v.y;
    p[3 * i + 2] = v.z;
  }
  return out;
}

py::dict frame_dict(const dem::ContactNetwork& net) {
  py::dict out;
  out["timestep"] = net.timestep;
  out["dimension"] = net.dimension;
  using P = dem::Particle;
  using C = dem::Contact;
  const auto& ps = net.particles;
  const auto& cs = net.contacts;
  out["id"] = column<std::int64_t>(ps, &P::id);
  out["type"] = column<std::int32_t>(ps, &P::type);
  out["x"] = vec3s(ps, &P::x);
  out["v"] = vec3s(ps, &P::v);
  out["omega"] = vec3s(ps, &P::omega);
  out["radius"] = column<double>(ps, &P::radius);
  out["mass"] = column<double>(ps, &P::mass);
  out["wall"] = flag_column(ps, &P::wall);
  out["id1"] = column<std::int64_t>(cs, &C::id1);
  out["id2"] = column<std::int64_t>(cs, &C::id2);
  out["fn"] = column<double>(cs, &C::fn_mag);
  out["ft"] = column<double>(cs, &C::ft_mag);
  out["fn_signed"] = column<double>(cs, &C::fn_signed);
  out["overlap"] = column<double>(cs, &C::overlap);
  out["contact_wall"] = flag_column(cs, &C::wall);
  return out;
}

// A weighted graph's edges as the numpy columns u, v, w.
py::tuple edge_columns(const topology::WeightedGraph& g) {
  using Edge = std::decay_t<decltype(g.edges[0])>;
  return py::make_tuple(column<std::int64_t>(g.edges, &Edge::u), column<std::int64_t>(g.edges, &Edge::v),
                        column<double>(g.edges, &Edge::weight));
}

// The engine's weighted graph (default: |normal force|, wall contacts kept): u, v, w
// and the contact each edge comes from.

py::tuple graph(const dem::ContactNetwork& net, const std::string& weight, bool exclude_walls, double cutoff) {
  auto o = dem::weight_from_string(weight);
  o.exclude_walls = exclude_walls;
  o.cutoff = cutoff;
  topology::WeightedGraph g;
  std::vector<std::uint32_t> ec;
  dem::graph_view(net, o, g, &ec);
  const py::tuple e = edge_columns(g);
  return py::make_tuple(e[0], e[1], e[2], column<std::int64_t>(ec, std::identity{}));
}

py::dict measures(const dem::ContactNetwork& net, double mu, int rattler_contacts, double density, double kn,
                  bool hertz, std::array<double, 3> gravity) {
  if (!(mu >= 0)) throw py::value_error("mu must be >= 0 (0: sliding not defined)");
  if (rattler_contacts < 1) throw py::value_error("rattler_contacts must be >= 1");
  if (!(density > 0)) throw py::value_error("density must be > 0");
  if (!(kn >= 0)) throw py::value_error("kn must be >= 0 (0: no elastic energy)");
  dem::MeasureOptions o;
  o.mu = mu;
  o.rattler_contacts = rattler_contacts;
  o.density = density;
  o.kn = kn;
  o.hertz = hertz;
  o.gravity = {gravity[0], gravity[1], gravity[2]};
  const auto m = dem::static_measures(net, o);
  py::dict d;
  d["n_particles"] = m.n_particles;
  d["n_contacts"] = m.n_contacts;
  d["n_wall_contacts"] = m.n_wall_contacts;
  d["mean_fn"] = m.mean_fn;
  d["mean_ft"] = m.mean_ft;
  d["mean_ft_over_fn"] = m.mean_ft_over_fn;
  d["median_ft_over_fn"] = m.median_ft_over_fn;
  d["n_tensile"] = m.n_tensile;
  d["sliding_fraction"] = m.sliding_fraction;
  d["mobile_ratio"] = m.mobile_ratio;
  d["coordination"] = m.coordination;
  d["z_grains"] = m.z_grains;
  d["n_rattlers"] = m.n_rattlers;
  d["c_star"] = m.c_star;
  d["ke_trans"] = m.ke_trans;
  d["ke_rot"] = m.ke_rot;
  d["pe_grav"] = m.pe_grav;
  d["pe_elastic"] = m.pe_elastic;
  d["stress"] = py::make_tuple(m.stress[0], m.stress[1], m.stress[2], m.stress[3], m.stress[4], m.stress[5]);
  d["pressure"] = m.pressure;
  d["pressure_kinetic"] = m.pressure_kinetic;
  d["volume_fraction"] = m.volume_fraction;
  d["speed_mean"] = m.speed_mean;
  d["speed_std"] = m.speed_std;
  return d;
}

py::dict dynamic(const dem::ContactNetwork& t, const dem::ContactNetwork& next, double face_band) {
  if (!(face_band >= 0) || std::isinf(face_band))
    throw py::value_error("face_band must be a finite number >= 0 (0: the largest diameter)");
  dem::DynamicMeasures d;
  {
    py::gil_scoped_release release;  // one frame pair: milliseconds, not worth a cancel
    d = dem::dynamic_measures(t, next, face_band);
  }
  py::dict out;
  out["broken_ratio"] = d.broken_ratio;
  out["mean_fn_broken"] = d.mean_fn_broken;
  out["percolation_lr"] = d.percolation_lr;
  out["percolation_tb"] = d.percolation_tb;
  return out;
}

py::dict slabs(const dem::ContactNetwork& net, int axis, int n_slabs) {
  if (axis < 0 || axis > 2) throw py::value_error("axis must be 0, 1 or 2 (x, y, z); got " + std::to_string(axis));
  if (axis >= net.dimension)
    throw py::value_error(std::string("axis ") + "xyz"[axis] + " is not an axis of this " +
                          std::to_string(net.dimension) + "D frame");
  if (n_slabs < 1 || n_slabs > 10000)
    throw py::value_error("n_slabs must be in 1..10000, got " + std::to_string(n_slabs));
  dem::SlabMeasures s = dem::slab_measures(net, axis, n_slabs);
  std::vector<std::int64_t> np(s.n_particles.begin(), s.n_particles.end()),
      nc(s.n_contacts.begin(), s.n_contacts.end());
  py::dict out;
  out["n_particles"] = to_numpy(std::move(np));
  out["n_contacts"] = to_numpy(std::move(nc));
  out["mean_fn"] = to_numpy(std::move(s.mean_fn));
  out["coordination"] = to_numpy(std::move(s.coordination));
  py::list contacts;
  for (auto& c : s.contacts) {
    std::vector<std::int64_t> idx(c.begin(), c.end());
    contacts.append(to_numpy(std::move(idx)));
  }
  out["contacts"] = contacts;
  return out;
}

// The weighted graph of a subset of contacts (row indices), as graph() gives it.
py::tuple subgraph(const dem::ContactNetwork& net, py::array rows_in, const std::string& weight) {
  py::array_t<std::int64_t, py::array::c_style | py::array::forcecast> rows(rows_in);
  std::vector<std::uint32_t> idx(static_cast<std::size_t>(rows.size()));
  for (py::ssize_t k = 0; k < rows.size(); ++k) {
    const std::int64_t r = rows.data()[k];
    if (r < 0 || r >= static_cast<std::int64_t>(net.contacts.size()))
      throw py::value_error("contact row " + std::to_string(r) + " is not a row of this frame's " +
                            std::to_string(net.contacts.size()) + " contacts");
    idx[static_cast<std::size_t>(k)] = static_cast<std::uint32_t>(r);
  }
  topology::WeightedGraph g;
  try {
    dem::graph_view(net, dem::weight_from_string(weight), idx, g);
  } catch (const std::invalid_argument& e) {
    throw py::value_error(e.what());
  }
  return edge_columns(g);
}

py::object reader_next(py::object self) {
  Reader& r = self.cast<Reader&>();
  if (r.broken)
    throw py::value_error("this DEM reader was interrupted in the middle of a frame; open the files again");
  auto net = std::make_shared<dem::ContactNetwork>();
  auto next = r.next;  // the task owns its copy (and, through it, the source)
  bool ok;
  try {
    ok = cancellable([next, net] { return next(*net); }, self);
  } catch (py::error_already_set&) {
    r.broken = true;
    throw;
  }
  if (!ok) return py::none();
  return py::cast(std::make_unique<dem::ContactNetwork>(std::move(*net)));
}

}  // namespace

void bind_dem(py::module_& m) {
  py::class_<dem::ContactNetwork>(m, "ContactNetwork")
      .def("as_dict", &frame_dict)
      .def("graph", &graph, py::arg("weight"), py::arg("exclude_walls"), py::arg("cutoff"))
      .def("subgraph", &subgraph, py::arg("rows"), py::arg("weight"))
      .def("measures", &measures)
      .def("dynamic_measures", &dynamic, py::arg("next"), py::arg("face_band"))
      .def("slab_measures", &slabs, py::arg("axis"), py::arg("n_slabs"));
  py::class_<Reader>(m, "DemReader")
      .def("next", &reader_next);
  m.def("dump_pair_reader", [](const std::string& atoms, const std::string& contacts, const std::string& columns,
                               const std::string& wall_types, const std::string& wall_ids, int dimension,
                               bool skip_unmatched, std::vector<std::string> keep) {
    auto o = import_options(wall_types, wall_ids, dimension, skip_unmatched, std::move(keep));
    dem::ColumnMap map = contacts.empty() ? dem::ColumnMap{} : column_map(columns);
    auto src = std::make_shared<dem::DumpPairReader>(atoms, contacts, map, o);
    return Reader{src, [src](dem::ContactNetwork& net) { return src->next(net); }};
  });
  m.def("csv_pair_reader", [](const std::string& particles, const std::string& contacts, const std::string& columns,
                              std::vector<std::pair<std::string, std::string>> particle_names,
                              const std::string& frame_column, const std::string& wall_types,
                              const std::string& wall_ids, int dimension, bool skip_unmatched,
                              std::vector<std::string> keep) {
    dem::CsvOptions co;
    co.import = import_options(wall_types, wall_ids, dimension, skip_unmatched, std::move(keep));
    co.particle_names = std::move(particle_names);
    co.frame_column = frame_column;
    auto src = std::make_shared<dem::CsvPairReader>(particles, contacts, column_map(columns), co);
    return Reader{src, [src](dem::ContactNetwork& net) { return src->next(net); }};
  });
  m.def("pegs2_reader", [](const std::string& positions, const std::string& adjacency) {
    auto frames = std::make_shared<std::vector<dem::ContactNetwork>>(
        cancellable([positions, adjacency] { return dem::read_pegs2(positions, adjacency); }));
    auto pos = std::make_shared<std::size_t>(0);
    return Reader{frames, [frames, pos](dem::ContactNetwork& net) {
                    if (*pos == frames->size()) return false;
                    net = std::move((*frames)[(*pos)++]);
                    return true;
                  }};
  });
}

}  // namespace forcescape::python
