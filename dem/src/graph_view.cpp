// ContactNetwork -> WeightedGraph (see graph_view.hpp).
#include "forcescape/dem/graph_view.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace forcescape::dem {

GraphViewOptions weight_from_string(const std::string& s) {
  GraphViewOptions o;
  if (s == "normal") o.weight = WeightKind::normal;
  else if (s == "tangential") o.weight = WeightKind::tangential;
  else if (s == "total") o.weight = WeightKind::total;
  else {
    o.weight = WeightKind::column;
    o.column = s;
  }
  return o;
}

namespace {

std::size_t column_index(const ContactNetwork& net, const GraphViewOptions& opt) {
  if (opt.weight != WeightKind::column) return 0;
  auto it = std::find(net.extra_names.begin(), net.extra_names.end(), opt.column);
  if (it == net.extra_names.end())
    throw std::invalid_argument("weight column '" + opt.column + "' was not kept by the importer");
  return static_cast<std::size_t>(it - net.extra_names.begin());
}

// Appends the edge of contact k if it passes the options.
void add_edge(const ContactNetwork& net, const GraphViewOptions& opt, std::size_t col, std::size_t k,
              topology::WeightedGraph& g, std::vector<std::uint32_t>* edge_contact) {
  {
    const Contact& c = net.contacts[k];
    if (c.j < 0 || c.id2 < 0) return;
    if (opt.exclude_walls && c.wall) return;
    double w = 0;
    switch (opt.weight) {
      case WeightKind::normal: w = c.fn_mag; break;
      case WeightKind::tangential: w = c.ft_mag; break;
      case WeightKind::total: w = c.total_mag(); break;
      case WeightKind::column: w = std::fabs(net.extra(k, col)); break;
    }
    if (!std::isfinite(w))
      throw std::invalid_argument("contact " + std::to_string(c.id1) + "-" + std::to_string(c.id2) +
                                  ": non-finite weight");
    if (w < opt.cutoff) return;
    g.edges.push_back({c.id1, c.id2, w});
    if (edge_contact) edge_contact->push_back(static_cast<std::uint32_t>(k));
  }
}

}  // namespace

void graph_view(const ContactNetwork& net, const GraphViewOptions& opt, topology::WeightedGraph& g,
                std::vector<std::uint32_t>* edge_contact) {
  g.edges.clear();
  if (edge_contact) edge_contact->clear();
  const std::size_t col = column_index(net, opt);
  g.edges.reserve(net.contacts.size());
  for (std::size_t k = 0; k < net.contacts.size(); ++k) add_edge(net, opt, col, k, g, edge_contact);
}

void graph_view(const ContactNetwork& net, const GraphViewOptions& opt,
                std::span<const std::uint32_t> contacts, topology::WeightedGraph& g) {
  g.edges.clear();
  const std::size_t col = column_index(net, opt);
  for (std::uint32_t k : contacts) add_edge(net, opt, col, k, g, nullptr);
}

}  // namespace forcescape::dem
