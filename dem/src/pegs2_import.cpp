// PeGS2 force solutions -> ContactNetwork (see pegs2_import.hpp).
#include "forcescape/dem/pegs2_import.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <string>
#include <unordered_set>
#include <vector>

#include "forcescape/common/cancel.hpp"
#include "forcescape/io/csv.hpp"
#include "forcescape/io/error.hpp"

namespace forcescape::dem {

namespace {

// Rows of numbers, each with its 1-based line number; blank lines skipped.
template <class F>
void for_rows(const std::string& path, std::size_t ncols, F&& f) {
  const std::string text = io::read_file(path);
  std::vector<std::string_view> fields;
  std::vector<double> v(ncols);
  std::size_t pos = 0;
  std::int64_t line_no = 0;
  while (pos < text.size()) {
    if ((line_no & 4095) == 4095) common::poll_cancel();  // ~0.2-0.5 ms of lines between polls
    std::size_t e = text.find('\n', pos);
    if (e == std::string::npos) e = text.size();
    std::string_view line(text.data() + pos, e - pos);
    pos = e + 1;
    ++line_no;
    if (line.find_first_not_of(" \t\r") == std::string_view::npos) continue;
    io::split_csv_line(line, fields);
    // The frame (field 1) of a bad row, when it reads as one (issue 14.5).
    const auto frame = [&]() -> std::string {
      const auto x = fields.empty() ? std::nullopt : io::parse_double(fields[0]);
      if (!x || *x != std::floor(*x) || !(std::fabs(*x) < 9.0e18)) return "";
      return "frame " + std::to_string(static_cast<std::int64_t>(*x)) + ": ";
    };
    if (fields.size() != ncols)
      throw io::InputError::at(path, line_no, frame() + "expected " + std::to_string(ncols) + " fields, found " +
                                                  std::to_string(fields.size()));
    for (std::size_t k = 0; k < ncols; ++k) {
      auto x = io::parse_double(fields[k]);
      if (!x || !std::isfinite(*x))
        throw io::InputError::at(path, line_no,
                                 (k > 0 ? frame() : std::string()) + "field " + std::to_string(k + 1) +
                                     " is not a finite number");
      v[k] = *x;
    }
    f(v, line_no);
  }
}

std::int64_t as_int(double x, const std::string& path, std::int64_t line) {
  if (x != std::floor(x)) throw io::InputError::at(path, line, "frame/id is not an integer");
  // Casting a double outside the int64 range is undefined behaviour (fuzz finding F4).
  if (!(std::fabs(x) < 9.0e18)) throw io::InputError::at(path, line, "frame/id out of range");
  return static_cast<std::int64_t>(x);
}

using Frames = std::map<std::int64_t, ContactNetwork>;

// The summed rows of one contact (a pair listed several times is averaged).
struct Acc {
  double fn = 0, ft = 0, ft_signed = 0;
  int n = 0;
};
using PairSums = std::map<std::pair<std::int64_t, std::int64_t>, Acc>;

// The positions file: frame, id, x, y, radius, (unused): the particles of each frame.
// Two particles of one frame with one id are refused: a contact could not say which of
// them it touches.
Frames read_positions(const std::string& positions) {
  Frames frames;
  std::map<std::int64_t, std::unordered_set<std::int64_t>> seen;
  for_rows(positions, 6, [&](const std::vector<double>& v, std::int64_t line) {
    const std::int64_t f = as_int(v[0], positions, line);
    ContactNetwork& net = frames[f];
    Particle p;
    p.id = as_int(v[1], positions, line);
    if (!seen[f].insert(p.id).second)
      throw io::InputError::at(positions, line, "frame " + std::to_string(f) + ": particle id " + std::to_string(p.id) +
                                                    " again (ids must be unique within a frame)");
    p.x = {v[2], v[3], 0};
    p.radius = v[4];
    if (!(p.radius > 0))
      throw io::InputError::at(positions, line, "frame " + std::to_string(f) + ": particle id " + std::to_string(p.id) +
                                                    ": radius must be > 0");
    net.particles.push_back(p);
  });
  return frames;
}

// The adjacency file: frame, id a, id b (-1: wall), ft, fn: per frame, the rows of each
// pair (a < b) summed, between known particles.
std::map<std::int64_t, PairSums> read_adjacency(const std::string& adjacency,
                                                const std::map<std::int64_t, std::vector<std::int64_t>>& ids) {
  std::map<std::int64_t, PairSums> acc;
  for_rows(adjacency, 5, [&](const std::vector<double>& v, std::int64_t line) {
    const std::int64_t f = as_int(v[0], adjacency, line);
    std::int64_t a = as_int(v[1], adjacency, line), b = as_int(v[2], adjacency, line);
    auto it = ids.find(f);
    auto known = [&](std::int64_t id) {
      return it != ids.end() && std::binary_search(it->second.begin(), it->second.end(), id);
    };
    if (!known(a) || (b != -1 && !known(b)))
      throw io::InputError::at(adjacency, line, "frame " + std::to_string(f) + ": unknown particle id " +
                                                    std::to_string(known(a) ? b : a));
    if (a == b)
      throw io::InputError::at(adjacency, line, "frame " + std::to_string(f) + ": self-contact of particle id " +
                                                    std::to_string(a));
    const bool swap = b != -1 && a > b;
    if (swap) std::swap(a, b);
    Acc& s = acc[f][{a, b}];
    s.fn += v[4];
    s.ft += std::fabs(v[3]);
    s.ft_signed += swap ? -v[3] : v[3];
    ++s.n;
  });
  return acc;
}

// The particles' bounding box (2D).
void set_bounding_box(ContactNetwork& net) {
  double lo[2] = {INFINITY, INFINITY}, hi[2] = {-INFINITY, -INFINITY};
  for (const auto& p : net.particles)
    for (int k = 0; k < 2; ++k) lo[k] = std::min(lo[k], p.x[k] - p.radius), hi[k] = std::max(hi[k], p.x[k] + p.radius);
  net.box.lo = {lo[0], lo[1], 0};
  net.box.hi = {hi[0], hi[1], 0};
}

// One contact of a frame whose particles are sorted by id: the mean of its rows, its
// normal along the branch vector and its tangent at +90 degrees.
Contact make_contact(const ContactNetwork& net, const std::pair<std::int64_t, std::int64_t>& key, const Acc& s) {
  auto index = [&](std::int64_t id) {
    auto it = std::lower_bound(net.particles.begin(), net.particles.end(), id,
                               [](const Particle& p, std::int64_t x) { return p.id < x; });
    return static_cast<std::int32_t>(it - net.particles.begin());
  };
  Contact c;
  c.id1 = key.first;
  c.id2 = key.second;
  c.i = index(c.id1);
  c.wall = c.id2 == -1;
  c.fn_signed = s.fn / s.n;
  c.fn_mag = std::fabs(c.fn_signed);
  c.ft_mag = s.ft / s.n;
  if (!c.wall) {
    c.j = index(c.id2);
    const auto& pi = net.particles[static_cast<std::size_t>(c.i)];
    const auto& pj = net.particles[static_cast<std::size_t>(c.j)];
    c.branch = pi.x - pj.x;
    const double l = norm(c.branch);
    if (l > 0) {
      const Vec3 n = (1 / l) * c.branch, t{-n.y, n.x, 0};
      c.fn = c.fn_signed * n;
      c.ft = (s.ft_signed / s.n) * t;
    }
    c.overlap = pi.radius + pj.radius - l;
  }
  return c;
}

// Frame f's network: particles sorted by id, the box, the contacts in canonical order.
void finish_frame(std::int64_t f, const PairSums& pairs, ContactNetwork& net) {
  net.timestep = f;
  net.dimension = 2;
  std::sort(net.particles.begin(), net.particles.end(),
            [](const Particle& x, const Particle& y) { return x.id < y.id; });
  set_bounding_box(net);
  for (const auto& [key, s] : pairs) {
    net.contacts.push_back(make_contact(net, key, s));
    if (s.n > 1) net.duplicate_rows += static_cast<std::size_t>(s.n - 1);
  }
  // Canonical (id1, id2) order; a wall contact (id1, -1) comes first among id1's.
  std::sort(net.contacts.begin(), net.contacts.end(), pair_less);
}

}  // namespace

// Each frame's particle ids, sorted: the adjacency rows are checked against them by binary
// search (a scan of the frame per row was quadratic: 10^12 steps for a frame of 10^6
// disks).
std::map<std::int64_t, std::vector<std::int64_t>> sorted_ids(const Frames& frames) {
  std::map<std::int64_t, std::vector<std::int64_t>> ids;
  for (const auto& [f, net] : frames) {
    std::vector<std::int64_t>& v = ids[f];
    v.reserve(net.particles.size());
    for (const Particle& p : net.particles) v.push_back(p.id);
    std::sort(v.begin(), v.end());
  }
  return ids;
}

std::vector<ContactNetwork> read_pegs2(const std::string& positions, const std::string& adjacency) {
  Frames frames = read_positions(positions);
  std::map<std::int64_t, PairSums> acc = read_adjacency(adjacency, sorted_ids(frames));
  std::vector<ContactNetwork> out;
  for (auto& [f, net] : frames) {
    finish_frame(f, acc[f], net);
    out.push_back(std::move(net));
  }
  return out;
}

}  // namespace forcescape::dem
