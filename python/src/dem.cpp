// DEM dumps (LAMMPS / LIGGGHTS atom + contact files) as an iterator of frames.
#include <memory>

#include "common.hpp"
#include "forcescape/dem/classical_measures.hpp"
#include "forcescape/dem/column_map.hpp"
#include "forcescape/dem/graph_view.hpp"
#include "forcescape/dem/lammps_import.hpp"
#include "forcescape/dem/source_options.hpp"

namespace forcescape::python {
namespace {

struct Reader {
  std::unique_ptr<dem::DumpPairReader> r;
};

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
  const std::size_t n = net.particles.size(), c = net.contacts.size();
  std::vector<std::int64_t> id(n);
  std::vector<std::int32_t> type(n);
  std::vector<double> radius(n), mass(n);
  std::vector<std::uint8_t> wall(n);
  for (std::size_t i = 0; i < n; ++i) {
    const auto& p = net.particles[i];
    id[i] = p.id;
    type[i] = p.type;
    radius[i] = p.radius;
    mass[i] = p.mass;
    wall[i] = p.wall;
  }
  out["id"] = to_numpy(std::move(id));
  out["type"] = to_numpy(std::move(type));
  out["x"] = vec3s(net.particles, &dem::Particle::x);
  out["v"] = vec3s(net.particles, &dem::Particle::v);
  out["omega"] = vec3s(net.particles, &dem::Particle::omega);
  out["radius"] = to_numpy(std::move(radius));
  out["mass"] = to_numpy(std::move(mass));
  out["wall"] = to_numpy(std::move(wall)).attr("view")("bool");
  std::vector<std::int64_t> id1(c), id2(c);
  std::vector<double> fn(c), ft(c), fns(c), ov(c);
  std::vector<std::uint8_t> cw(c);
  for (std::size_t k = 0; k < c; ++k) {
    const auto& x = net.contacts[k];
    id1[k] = x.id1;
    id2[k] = x.id2;
    fn[k] = x.fn_mag;
    ft[k] = x.ft_mag;
    fns[k] = x.fn_signed;
    ov[k] = x.overlap;
    cw[k] = x.wall;
  }
  out["id1"] = to_numpy(std::move(id1));
  out["id2"] = to_numpy(std::move(id2));
  out["fn"] = to_numpy(std::move(fn));
  out["ft"] = to_numpy(std::move(ft));
  out["fn_signed"] = to_numpy(std::move(fns));
  out["overlap"] = to_numpy(std::move(ov));
  out["contact_wall"] = to_numpy(std::move(cw)).attr("view")("bool");
  // The engine's weighted graph (default: |normal force|, wall contacts kept): u, v, w
  // and the contact each edge comes from.
  return out;
}

py::tuple graph(const dem::ContactNetwork& net, const std::string& weight, bool exclude_walls, double cutoff) {
  auto o = dem::weight_from_string(weight);
  o.exclude_walls = exclude_walls;
  o.cutoff = cutoff;
  topology::WeightedGraph g;
  std::vector<std::uint32_t> ec;
  dem::graph_view(net, o, g, &ec);
  std::vector<std::int64_t> u(g.edges.size()), v(g.edges.size()), idx(ec.begin(), ec.end());
  std::vector<double> w(g.edges.size());
  for (std::size_t i = 0; i < g.edges.size(); ++i) {
    u[i] = g.edges[i].u;
    v[i] = g.edges[i].v;
    w[i] = g.edges[i].weight;
  }
  return py::make_tuple(to_numpy(std::move(u)), to_numpy(std::move(v)), to_numpy(std::move(w)),
                        to_numpy(std::move(idx)));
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

}  // namespace

void bind_dem(py::module_& m) {
  py::class_<dem::ContactNetwork>(m, "ContactNetwork")
      .def("as_dict", &frame_dict)
      .def("graph", &graph, py::arg("weight"), py::arg("exclude_walls"), py::arg("cutoff"))
      .def("measures", &measures);
  py::class_<Reader>(m, "DumpPairReader")
      .def(py::init([](const std::string& atoms, const std::string& contacts, const std::string& columns,
                       const std::string& wall_types, const std::string& wall_ids, int dimension,
                       bool skip_unmatched, std::vector<std::string> keep) {
             dem::ImportOptions o;
             if (!wall_types.empty())
               for (auto t : dem::parse_id_list(wall_types, "wall_types")) o.walls.types.push_back(static_cast<int>(t));
             if (!wall_ids.empty()) o.walls.ids = dem::parse_id_list(wall_ids, "wall_ids");
             o.dimension = dimension;
             o.skip_unmatched = skip_unmatched;
             o.keep_columns = std::move(keep);
             dem::ColumnMap map = contacts.empty() ? dem::ColumnMap{} : dem::ColumnMap::parse(columns);
             return Reader{std::make_unique<dem::DumpPairReader>(atoms, contacts, map, o)};
           }))
      .def("next", [](Reader& r) -> py::object {
        auto net = std::make_unique<dem::ContactNetwork>();
        bool ok;
        {
          py::gil_scoped_release release;
          ok = r.r->next(*net);
        }
        if (!ok) return py::none();
        return py::cast(std::move(net));
      })
      .def("frames", [](const Reader& r) { return r.r->frames(); });
}

}  // namespace forcescape::python
