// The one resource budget: how much memory a single complex, frame or line may need
// before a command refuses it with one line instead of running out of memory (or for
// hours). Default: a quarter of this machine's physical memory (or of the cgroup's
// memory.max when smaller). Set by `--memory-budget SIZE` on the commands that build
// complexes and read frames (any command: cli/main.cpp takes it out of argv and calls
// set_memory_budget), or by the environment variable
// FORCESCAPE_MEMORY_BUDGET=SIZE; SIZE is bytes with an optional K, M, G or T suffix
// (powers of 1024, "2G", "512M", "1.5G"). Derived bounds (same budget):
//   - a complex (cubical or flag): its estimated bytes (estimate_cubical_bytes,
//     estimate_flag_bytes) must fit the budget;
//   - a whole file read into memory, a dump frame's decompressed text: at most the budget;
//   - one line of text (a CSV header, a dump row): at most max_line_bytes() =
//     budget / 256, between 1 MB and the budget (23 MB on a 23 GB machine).
// A refusal is a BudgetError (an InputError): "<file>: <what> needs about 5.6 GB
// (estimate), above the memory budget of 2 GB; raise it with --memory-budget SIZE or
// FORCESCAPE_MEMORY_BUDGET=SIZE".
#pragma once
#include <cstdint>
#include <string>
#include <string_view>

#include "forcescape/io/error.hpp"
#include "forcescape/topology/weighted_graph.hpp"

namespace forcescape::io {

class BudgetError : public InputError {
 public:
  using InputError::InputError;
};

// Physical memory of this machine in bytes (the cgroup limit when smaller).
std::uint64_t machine_memory_bytes();
// The budget in bytes: set_memory_budget's value, else FORCESCAPE_MEMORY_BUDGET, else
// machine_memory_bytes() / 4. Throws InputError for a malformed environment value.
std::uint64_t memory_budget();
void set_memory_budget(std::uint64_t bytes);  // 0: back to the default
// "2G" -> 2^31 etc.; throws std::invalid_argument with a one-line reason.
std::uint64_t parse_memory_size(std::string_view text);
// "5.6 GB", "812 MB", "4 KB", "17 bytes" (powers of 1024, 2 significant digits).
std::string format_bytes(double bytes);
// Throws BudgetError if estimate_bytes > memory_budget(). `file` may be empty.
void check_memory_budget(const std::string& file, const std::string& what, double estimate_bytes);
// Longest line a text reader accepts (see above).
std::uint64_t max_line_bytes();
// The line-too-long refusal, one line: "<file>:<line>: line longer than X (the memory
// budget / 256); raise it with ...".
BudgetError line_too_long(const std::string& file, std::int64_t line, std::uint64_t bytes);

// Estimates (bytes) of what the persistence engine needs (docs/imaging.md and
// docs/dem.md "Memory budget"): the cubical complex of `pixels` pixels or voxels (dim1:
// the dual pass too), and the flag complex of a graph up to dimension `max_dim`.
double estimate_cubical_bytes(std::uint64_t pixels, bool dim1);
// Upper bounds on a flag complex's simplices, in O(edges): an edge {u,v} is in at most
// min(deg u, deg v) - 1 triangles and C(min - 1, 2) tetrahedra (each triangle counted
// from its 3 edges, each tetrahedron from its 6).
struct FlagBounds {
  double vertices = 0, edges = 0, triangles = 0, tetrahedra = 0;
};
FlagBounds flag_bounds(const topology::WeightedGraph& g);
double estimate_flag_bytes(const FlagBounds& b, int max_dim);
// check_memory_budget for the flag complex of g up to dimension max_dim + 1 (dims up to
// max_dim): "<file>: the flag complex of N vertices, M edges, up to T triangles needs ...".
void check_flag_budget(const std::string& file, const topology::WeightedGraph& g, int max_dim);

}  // namespace forcescape::io
