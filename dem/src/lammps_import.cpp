// LAMMPS / LIGGGHTS dump pairs -> ContactNetwork (see lammps_import.hpp).
#include "forcescape/dem/lammps_import.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <unordered_map>

#include "forcescape/io/error.hpp"

namespace forcescape::dem {

bool WallSpec::is_wall(const Particle& p) const {
  return std::find(types.begin(), types.end(), p.type) != types.end() ||
         std::find(ids.begin(), ids.end(), p.id) != ids.end();
}

namespace {

struct AtomCols {
  int id = -1, type = -1, radius = -1, diameter = -1, mass = -1;
  int x[3] = {-1, -1, -1};
  bool scaled[3] = {false, false, false};
  int v[3] = {-1, -1, -1}, w[3] = {-1, -1, -1};
};

AtomCols atom_columns(const std::vector<std::string>& c) {
  AtomCols a;
  auto find = [&](const char* n) {
    for (std::size_t k = 0; k < c.size(); ++k)
      if (c[k] == n) return static_cast<int>(k);
    return -1;
  };
  a.id = find("id");
  a.type = find("type");
  a.radius = find("radius");
  a.diameter = find("diameter");
  a.mass = find("mass");
  const char* ax[3] = {"x", "y", "z"};
  const char* au[3] = {"xu", "yu", "zu"};
  const char* as[3] = {"xs", "ys", "zs"};
  const char* av[3] = {"vx", "vy", "vz"};
  const char* aw[3] = {"omegax", "omegay", "omegaz"};
  for (int k = 0; k < 3; ++k) {
    a.x[k] = find(ax[k]);
    if (a.x[k] < 0) a.x[k] = find(au[k]);
    if (a.x[k] < 0 && (a.x[k] = find(as[k])) >= 0) a.scaled[k] = true;
    a.v[k] = find(av[k]);
    a.w[k] = find(aw[k]);
  }
  return a;
}

std::vector<bool> atom_mask(const std::vector<std::string>& c) {
  AtomCols a = atom_columns(c);
  std::vector<bool> m(c.size(), false);
  auto on = [&](int k) {
    if (k >= 0) m[static_cast<std::size_t>(k)] = true;
  };
  on(a.id), on(a.type), on(a.radius), on(a.diameter), on(a.mass);
  for (int k = 0; k < 3; ++k) on(a.x[k]), on(a.v[k]), on(a.w[k]);
  return m;
}

// Particle id -> index: dense table when ids are compact (the usual case), hash otherwise.
struct IdIndex {
  std::vector<std::int32_t> dense;
  std::unordered_map<std::int64_t, std::int32_t> sparse;
  bool use_dense = true;

  // Returns false on a duplicate id.
  bool build(const std::vector<Particle>& ps) {
    std::int64_t maxid = -1, minid = 0;
    for (const auto& p : ps) maxid = std::max(maxid, p.id), minid = std::min(minid, p.id);
    use_dense = minid >= 0 && maxid < 4 * static_cast<std::int64_t>(ps.size()) + 1024;
    if (use_dense) {
      dense.assign(static_cast<std::size_t>(maxid + 1), -1);
      for (std::size_t k = 0; k < ps.size(); ++k) {
        auto& slot = dense[static_cast<std::size_t>(ps[k].id)];
        if (slot >= 0) return false;
        slot = static_cast<std::int32_t>(k);
      }
    } else {
      sparse.clear();
      sparse.reserve(ps.size() * 2);
      for (std::size_t k = 0; k < ps.size(); ++k)
        if (!sparse.emplace(ps[k].id, static_cast<std::int32_t>(k)).second) return false;
    }
    return true;
  }
  std::int32_t find(std::int64_t id) const {
    if (use_dense) return id >= 0 && id < static_cast<std::int64_t>(dense.size()) ? dense[static_cast<std::size_t>(id)] : -1;
    auto it = sparse.find(id);
    return it == sparse.end() ? -1 : it->second;
  }
};

// v as an integer when it is one and |v| <= bound (bound within I's range); false
// otherwise, never a cast of a double I cannot hold (undefined behaviour: fuzz finding
// F10, an atom type of 1e127). Ids: up to 9e15, where doubles still hold every integer;
// atom types (LAMMPS/LIGGGHTS: positive integers): what an int holds.
template <class I>
bool as_integer(double v, double bound, I& out) {
  if (!std::isfinite(v) || v != std::floor(v) || !(std::fabs(v) <= bound)) return false;
  out = static_cast<I>(v);
  return true;
}
bool as_id(double v, std::int64_t& out) { return as_integer(v, 9.0e15, out); }
bool as_type(double v, int& out) { return as_integer(v, 2147483647.0, out); }

struct Scratch {
  IdIndex index;
  std::vector<std::uint32_t> order;
  std::vector<Contact> sorted;
  std::vector<double> extra_sorted;
};

}  // namespace

namespace {

// Particles of an atom frame, sorted by id, with the id -> index table in s.index.
void read_particles(const DumpFrame& fa, const std::string& apath, const ImportOptions& opt,
                    ContactNetwork& net, Scratch& s) {
  const std::string ats = "timestep " + std::to_string(fa.timestep);
  auto afail = [&](const std::string& what) { return io::InputError::at(apath, ats + ": " + what); };
  const AtomCols a = atom_columns(fa.columns);
  if (a.id < 0) throw afail("missing atom column 'id'");
  if (a.x[0] < 0 || a.x[1] < 0) throw afail("missing atom position columns 'x' and 'y'");

  net.particles.resize(fa.rows);
  bool flat = true;
  double z0 = 0;
  for (std::size_t r = 0; r < fa.rows; ++r) {
    const double* row = fa.values.data() + r * fa.ncols();
    Particle& p = net.particles[r];
    if (!as_id(row[a.id], p.id)) throw afail("atom row " + std::to_string(r + 1) + ": bad id");
    if (p.id < 0)
      throw afail("atom row " + std::to_string(r + 1) + ": atom id " + std::to_string(p.id) +
                  " is negative (LAMMPS/LIGGGHTS ids are positive integers)");
    p.type = 1;
    if (a.type >= 0 && !as_type(row[a.type], p.type))
      throw afail("atom id " + std::to_string(p.id) + ": atom type " + io::format_number(row[a.type]) +
                  " is not an integer (LAMMPS/LIGGGHTS types are integers)");
    for (int k = 0; k < 3; ++k) {
      double x = a.x[k] >= 0 ? row[a.x[k]] : 0.0;
      if (a.scaled[k]) x = fa.box.lo[k] + x * fa.box.length(k);
      p.x[k] = x;
      p.v[k] = a.v[k] >= 0 ? row[a.v[k]] : 0.0;
      p.omega[k] = a.w[k] >= 0 ? row[a.w[k]] : 0.0;
    }
    if (!is_finite(p.x))
      throw afail("atom id " + std::to_string(p.id) + ": non-finite position (NaN or inf)");
    if (!is_finite(p.v) || !is_finite(p.omega))
      throw afail("atom id " + std::to_string(p.id) + ": non-finite velocity");
    p.radius = a.radius >= 0 ? row[a.radius] : (a.diameter >= 0 ? 0.5 * row[a.diameter] : kNaN);
    p.mass = a.mass >= 0 ? row[a.mass] : kNaN;
    if ((a.radius >= 0 || a.diameter >= 0) && !(p.radius >= 0 && std::isfinite(p.radius)))
      throw afail("atom id " + std::to_string(p.id) + ": bad radius");
    p.wall = !opt.walls.empty() && opt.walls.is_wall(p);
    if (r == 0) z0 = p.x.z;
    else if (p.x.z != z0) flat = false;
  }
  // 2D when there is no z column or every z is equal (LAMMPS writes z = 0); a frame of
  // fewer than two atoms says nothing, so it keeps the z column's 3D.
  const bool two_d = a.x[2] < 0 || (flat && fa.rows >= 2);
  net.dimension = opt.dimension ? opt.dimension : (two_d ? 2 : 3);
  // Atom rows come in an order that changes from frame to frame (gotcha 7): sort by id
  // so every sum over particles, and so every output, is independent of it.
  const auto by_id = [](const Particle& x, const Particle& y) { return x.id < y.id; };
  if (!std::is_sorted(net.particles.begin(), net.particles.end(), by_id))
    std::sort(net.particles.begin(), net.particles.end(), by_id);
  if (!s.index.build(net.particles)) {
    std::vector<std::int64_t> ids;
    for (const auto& p : net.particles) ids.push_back(p.id);
    std::sort(ids.begin(), ids.end());
    auto d = std::adjacent_find(ids.begin(), ids.end());
    throw afail("duplicate atom id " + std::to_string(d == ids.end() ? -1 : *d));
  }
}

// The contact frame's columns: the column map's fields resolved, and --keep-columns.
struct ContactCols {
  int id1, id2, fn, ft;
  int nx, ny, nz, tx, ty, tz, gx, gy, gz, overlap, area;
  bool has_fn, has_fnv, has_tot, has_ft, has_ftv;
  std::vector<int> extra;
};

ContactCols contact_columns(const DumpFrame* fc, const std::string& cpath, const std::string& cts,
                            const ColumnMap& map, const ImportOptions& opt) {
  std::array<int, kMapFieldCount> col;
  try {
    col = map.resolve(fc->columns);
  } catch (const std::invalid_argument& e) {
    throw io::InputError::at(cpath, cts + ": " + e.what());
  }
  ContactCols k;
  for (const auto& name : opt.keep_columns) {
    int c = resolve_column(name, fc->columns);
    if (c < 0) throw io::InputError::at(cpath, cts + ": no contact column '" + name + "'");
    k.extra.push_back(c);
  }
  auto F = [&](MapField f) { return col[static_cast<int>(f)]; };
  k.id1 = F(MapField::id1), k.id2 = F(MapField::id2), k.fn = F(MapField::fn), k.ft = F(MapField::ft);
  k.has_fn = F(MapField::fn) >= 0, k.has_fnv = F(MapField::fnx) >= 0;
  k.has_tot = F(MapField::fx) >= 0;
  k.has_ft = F(MapField::ft) >= 0, k.has_ftv = F(MapField::ftx) >= 0;
  k.nx = F(MapField::fnx), k.ny = F(MapField::fny), k.nz = F(MapField::fnz);
  k.tx = F(MapField::ftx), k.ty = F(MapField::fty), k.tz = F(MapField::ftz);
  k.gx = F(MapField::fx), k.gy = F(MapField::fy), k.gz = F(MapField::fz);
  k.overlap = F(MapField::overlap), k.area = F(MapField::area);
  return k;
}

// One row's force split along the branch vector l (|l| = lnorm): normal and tangential
// vectors, the signed normal magnitude and the two magnitudes.
struct SplitForce {
  Vec3 fn{}, ft{};
  double fs = 0, fmag = 0, tmag = 0;
};

// A total force is split by projection (coincident centres: `fail`'s error); else the
// normal and tangential columns are taken as given, the missing vectors along l.
template <class Fail>
SplitForce split_force(const double* row, const ContactCols& k, const Vec3& l, double lnorm, Fail&& fail) {
  auto vec_at = [](const double* rw, int x, int y, int z) { return Vec3{rw[x], rw[y], z >= 0 ? rw[z] : 0.0}; };
  SplitForce f;
  if (k.has_tot) {
    const Vec3 tot = vec_at(row, k.gx, k.gy, k.gz);
    if (!(lnorm > 0)) throw fail("coincident centres: cannot split the total force");
    const Vec3 n = (1.0 / lnorm) * l;
    f.fs = dot(tot, n);
    f.fn = f.fs * n;
    f.ft = tot - f.fn;
    f.fmag = std::fabs(f.fs);
    f.tmag = norm(f.ft);
  } else {
    if (k.has_fnv) f.fn = vec_at(row, k.nx, k.ny, k.nz);
    if (k.has_fn) {
      f.fs = row[k.fn];
      f.fmag = std::fabs(f.fs);
      if (!k.has_fnv && lnorm > 0) f.fn = (f.fs / lnorm) * l;
    } else {
      f.fmag = norm(f.fn);
      f.fs = dot(f.fn, l) >= 0 ? f.fmag : -f.fmag;
    }
    if (k.has_ftv) f.ft = vec_at(row, k.tx, k.ty, k.tz);
    f.tmag = k.has_ft ? std::fabs(row[k.ft]) : norm(f.ft);
  }
  return f;
}

// Contact rows in file order: ids resolved, forces split, vectors on id1 < id2.
void read_contacts(const DumpFrame& fa, const std::string& apath, const DumpFrame* fc,
                   const std::string& cpath, const ColumnMap& map, const ImportOptions& opt,
                   ContactNetwork& net, Scratch& s) {
  const std::string cts = "timestep " + std::to_string(fc->timestep);
  auto cfail = [&](std::size_t row, const std::string& what) {
    return io::InputError::at(cpath, fc->first_row_line + static_cast<std::int64_t>(row),
                              cts + ": " + what);
  };
  const ContactCols k = contact_columns(fc, cpath, cts, map, opt);
  net.contacts.resize(fc->rows);
  const std::size_t ne = k.extra.size();
  net.extra_values.resize(fc->rows * ne);
  for (std::size_t r = 0; r < fc->rows; ++r) {
    const double* row = fc->values.data() + r * fc->ncols();
    Contact& c = net.contacts[r];
    std::int64_t id1 = 0, id2 = 0;
    if (!as_id(row[k.id1], id1) || !as_id(row[k.id2], id2)) throw cfail(r, "contact ids are not integers");
    const std::int32_t i = s.index.find(id1), j = s.index.find(id2);
    if (i < 0 || j < 0)
      throw cfail(r, "unknown atom id " + std::to_string(i < 0 ? id1 : id2) +
                         " in a contact (not in " + apath + " at timestep " +
                         std::to_string(fa.timestep) + ")");
    if (i == j) throw cfail(r, "self-contact of atom " + std::to_string(id1));
    const Particle& pi = net.particles[static_cast<std::size_t>(i)];
    const Particle& pj = net.particles[static_cast<std::size_t>(j)];
    const Vec3 l = net.box.minimum_image(pi.x - pj.x);
    const double lnorm = norm(l);
    const SplitForce f = split_force(row, k, l, lnorm, [&](const char* what) { return cfail(r, what); });
    if (!std::isfinite(f.fmag) || !std::isfinite(f.tmag) || !is_finite(f.fn) || !is_finite(f.ft))
      throw cfail(r, "non-finite force");
    const bool swap = id1 > id2;
    c.id1 = swap ? id2 : id1;
    c.id2 = swap ? id1 : id2;
    c.i = swap ? j : i;
    c.j = swap ? i : j;
    c.fn = swap ? -f.fn : f.fn;
    c.ft = swap ? -f.ft : f.ft;
    c.branch = swap ? -l : l;
    c.fn_signed = f.fs;
    c.fn_mag = f.fmag;
    c.ft_mag = f.tmag;
    c.overlap = k.overlap >= 0 ? row[k.overlap] : pi.radius + pj.radius - lnorm;
    c.area = k.area >= 0 ? row[k.area] : kNaN;
    c.wall = pi.wall || pj.wall;
    for (std::size_t e = 0; e < ne; ++e) net.extra_values[r * ne + e] = row[k.extra[e]];
  }
}

// Canonical order (id1, id2); a pair listed twice keeps its first row.
void canonicalize(ContactNetwork& net, Scratch& s) {
  const std::size_t ne = net.extra_names.size();
  const std::size_t m = net.contacts.size();
  s.order.resize(m);
  std::iota(s.order.begin(), s.order.end(), 0u);
  const auto& cs = net.contacts;
  std::sort(s.order.begin(), s.order.end(), [&](std::uint32_t x, std::uint32_t y) {
    if (cs[x].id1 != cs[y].id1) return cs[x].id1 < cs[y].id1;
    if (cs[x].id2 != cs[y].id2) return cs[x].id2 < cs[y].id2;
    return x < y;
  });
  s.sorted.clear();
  s.extra_sorted.clear();
  for (std::size_t k = 0; k < m; ++k) {
    const Contact& c = cs[s.order[k]];
    if (!s.sorted.empty() && s.sorted.back().id1 == c.id1 && s.sorted.back().id2 == c.id2) {
      ++net.duplicate_rows;
      continue;
    }
    s.sorted.push_back(c);
    for (std::size_t e = 0; e < ne; ++e) s.extra_sorted.push_back(net.extra_values[s.order[k] * ne + e]);
  }
  net.contacts.swap(s.sorted);
  net.extra_values.swap(s.extra_sorted);
}

}  // namespace

void build_network(const DumpFrame& fa, const std::string& apath, const DumpFrame* fc,
                   const std::string& cpath, const ColumnMap& map, const ImportOptions& opt,
                   ContactNetwork& net) {
  thread_local Scratch s;
  net.timestep = fa.timestep;
  net.box = fa.box;
  net.duplicate_rows = 0;
  read_particles(fa, apath, opt, net, s);
  net.contacts.clear();
  net.extra_values.clear();
  net.extra_names = opt.keep_columns;
  if (!fc) return;
  read_contacts(fa, apath, fc, cpath, map, opt, net, s);
  canonicalize(net, s);
}

DumpPairReader::DumpPairReader(std::string atoms_path, std::string contacts_path, ColumnMap map,
                               ImportOptions opt)
    : atoms_(std::move(atoms_path)), map_(std::move(map)), opt_(std::move(opt)) {
  atoms_.set_selector(atom_mask);
  // Atom ids in %g exponent form lose digits like contact ids (docs/dem.md).
  atoms_.set_id_columns([](const std::vector<std::string>& c) {
    std::vector<bool> mask(c.size(), false);
    for (std::size_t k = 0; k < c.size(); ++k) mask[k] = c[k] == "id";
    return mask;
  });
  if (!contacts_path.empty()) {
    contacts_.emplace(std::move(contacts_path));
    const ColumnMap* m = &map_;
    const ImportOptions* o = &opt_;
    contacts_->set_selector([m, o](const std::vector<std::string>& c) {
      std::vector<bool> mask(c.size(), false);
      try {
        for (int k : m->resolve(c))
          if (k >= 0) mask[static_cast<std::size_t>(k)] = true;
      } catch (const std::invalid_argument&) {
        // build_network reports the unresolved column with file and timestep.
      }
      for (const auto& name : o->keep_columns) {
        int k = resolve_column(name, c);
        if (k >= 0) mask[static_cast<std::size_t>(k)] = true;
      }
      return mask;
    });
    contacts_->set_id_columns([m](const std::vector<std::string>& c) {
      std::vector<bool> mask(c.size(), false);
      for (MapField f : {MapField::id1, MapField::id2}) {
        int k = resolve_column(m->ref(f)->name, c);
        if (k >= 0) mask[static_cast<std::size_t>(k)] = true;
      }
      return mask;
    });
  }
}

bool DumpPairReader::next(ContactNetwork& net) {
  bool ga = atoms_.next(fa_);
  if (!contacts_) {
    if (!ga) return false;
    build_network(fa_, atoms_.path(), nullptr, {}, map_, opt_, net);
    ++frames_;
    return true;
  }
  bool gc = contacts_->next(fc_);
  for (;;) {
    if (!ga && !gc) return false;
    if (ga && gc && fa_.timestep == fc_.timestep) break;
    if (opt_.skip_unmatched && ga && gc) {
      if (fa_.timestep < fc_.timestep) ga = atoms_.next(fa_);
      else gc = contacts_->next(fc_);
      continue;
    }
    if (opt_.skip_unmatched) return false;  // one file ran out: nothing more to match
    if (!ga)
      throw io::InputError::at(contacts_->path(), "timestep " + std::to_string(fc_.timestep) +
                                                      ": no atom frame for it (" + atoms_.path() +
                                                      " ended after " + std::to_string(frames_) + " frames)");
    if (!gc)
      throw io::InputError::at(atoms_.path(), "timestep " + std::to_string(fa_.timestep) +
                                                  ": no contact frame for it (" + contacts_->path() +
                                                  " ended after " + std::to_string(frames_) + " frames)");
    throw io::InputError::at(contacts_->path(),
                             "timestep " + std::to_string(fc_.timestep) + ": mismatched timesteps: frame " +
                                 std::to_string(frames_) + " of " + atoms_.path() + " is timestep " +
                                 std::to_string(fa_.timestep));
  }
  build_network(fa_, atoms_.path(), &fc_, contacts_->path(), map_, opt_, net);
  ++frames_;
  return true;
}

}  // namespace forcescape::dem
