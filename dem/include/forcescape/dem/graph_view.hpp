// Weighted-graph views of a ContactNetwork for the persistence engine (docs/architecture.md,
// "Conventions"): one edge per contact between two particles, weight = |normal| (default),
// |tangential|, |total| or |a kept column|; optional exclusion of wall contacts and of
// contacts below a cutoff. Vertex ids are particle ids.
#pragma once
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "forcescape/dem/contact_network.hpp"
#include "forcescape/topology/weighted_graph.hpp"

namespace forcescape::dem {

enum class WeightKind { normal, tangential, total, column };

struct GraphViewOptions {
  WeightKind weight = WeightKind::normal;
  std::string column;          // with WeightKind::column: a name in net.extra_names
  bool exclude_walls = false;  // drop contacts touching a wall particle
  double cutoff = 0;           // drop contacts with weight < cutoff
};

// Parses "normal|tangential|total" (anything else: a column name). 
GraphViewOptions weight_from_string(const std::string& s);

// Fills g (buffer reused); edge_contact[e] = index of the contact of edge e in
// net.contacts. Contacts with an external wall (no second particle) are never edges.
// Throws std::invalid_argument if the column is not kept or a weight is not finite.
void graph_view(const ContactNetwork& net, const GraphViewOptions& opt, topology::WeightedGraph& g,
                std::vector<std::uint32_t>* edge_contact = nullptr);

// The same view restricted to a subset of contacts (indices into net.contacts), e.g.
// the contacts of one slab (SlabMeasures::contacts) for regional persistence.
void graph_view(const ContactNetwork& net, const GraphViewOptions& opt,
                std::span<const std::uint32_t> contacts, topology::WeightedGraph& g);

}  // namespace forcescape::dem
