// forcescape distance A.csv B.csv --dim D [--q 2] [--rel-error 0]: the degree-q
// Wasserstein (q = inf: bottleneck) distance between the dim-D points of two diagram
// CSVs, printed alone on stdout (docs/cli.md, "The command contract"). Library: topology/wasserstein.hpp.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <stdexcept>
#include <string>

#include "args.hpp"
#include "commands.hpp"
#include "forcescape/io/diagram_csv.hpp"
#include "forcescape/io/output_file.hpp"
#include "forcescape/topology/wasserstein.hpp"

namespace forcescape::cli {

namespace {

constexpr const char* kHelp = R"(usage: forcescape distance A.csv B.csv --dim D [options]

Degree-q Wasserstein distance between the dim-D points of two diagram CSVs, with the
L-infinity ground metric; a point left unmatched goes to the diagonal at cost
(birth - death)/2. Essential points (death = floor) count as ordinary points. Prints the
distance alone on stdout, with enough digits to round-trip.

options:
  --dim D                   homology dimension (required)
  --q Q                     degree, Q >= 1 (default 2); inf = bottleneck distance
  --rel-error E             0 (default) = exact; E > 0 = guaranteed relative error E
  --essentials-separately   match essential points only with essential points
  --bounds                  print "value,lower,upper" (the exact value lies in between)
  --matching M.csv          also write the optimal matching to M.csv ("-" = stdout, after
                            the distance): header a,b,cost, one row per pair; a, b = 0-based
                            row of the dim-D point among the dim-D rows of A.csv / B.csv in
                            file order, -1 = the diagonal; cost = d_inf(a,b)^q, or
                            ((birth - death)/2)^q against the diagonal; the costs sum to
                            distance^q. Every dim-D point is in exactly one row. Exact mode
                            and finite q only (with --rel-error > 0 or --q inf: an error);
                            no dim-D points in either file: a header-only file.
)";

double parse_q(const std::string& s) {
  if (s == "inf" || s == "infinity" || s == "Inf") return std::numeric_limits<double>::infinity();
  char* end = nullptr;
  const double q = std::strtod(s.c_str(), &end);
  if (s.empty() || *end != '\0' || !(q >= 1) || !std::isfinite(q))
    throw UsageError("--q: '" + s + "' is not a number >= 1 or inf");
  return q;
}

void print_result(const Args& a, const topology::DistanceResult& r);

}  // namespace

int cmd_distance(const Argv& argv) {
  const Args a(argv, {"dim", "q", "rel-error", "matching"}, {"essentials-separately", "bounds"});
  if (a.help()) {
    std::fputs(kHelp, stdout);
    return 0;
  }
  if (a.positional().size() != 2) throw UsageError("expected two diagram files A.csv B.csv");
  if (!a.has("dim")) throw UsageError("--dim D is required");
  const long long dim = a.get_int("dim", 0);
  if (dim < 0 || dim > 31) throw UsageError("--dim: expected 0..31");
  topology::WassersteinOptions opt;
  opt.q = parse_q(a.get_or("q", "2"));
  opt.rel_error = a.get_double("rel-error", 0);
  if (opt.rel_error < 0) throw UsageError("--rel-error must be >= 0");
  opt.essentials_separately = a.flag("essentials-separately");

  const bool want_matching = a.has("matching");
  if (want_matching && opt.rel_error > 0)
    throw UsageError("--matching needs the exact distance: drop --rel-error (or give 0)");
  if (want_matching && std::isinf(opt.q))
    throw UsageError("--matching needs a finite --q (the bottleneck has no cost-sum matching)");
  if (want_matching && a.get_or("matching", "").empty()) throw UsageError("--matching: expected a file name");

  if (want_matching) {
    // rows in file order: the matching names points by their row among the dim-D rows
    const auto da = io::read_diagram_csv_file_order(a.positional()[0]);
    const auto db = io::read_diagram_csv_file_order(a.positional()[1]);
    const auto m = topology::wasserstein_matching(da, db, static_cast<int>(dim), opt);
    std::string buf = "a,b,cost\n";
    buf.reserve(buf.size() + 32 * m.pairs.size());
    for (const auto& p : m.pairs) {
      buf += std::to_string(p.a);
      buf += ',';
      buf += std::to_string(p.b);
      buf += ',';
      buf += io::format_double(p.cost);
      buf += '\n';
    }
    const std::string path = a.get_or("matching", "");
    if (path == "-") {  // the distance first, then the matching, on the same stream
      print_result(a, m.distance);
      std::fflush(stdout);
    }
    io::OutputFile f(path);
    f.write(buf);
    f.commit();
    if (path != "-") print_result(a, m.distance);
    return 0;
  }
  const auto da = io::read_diagram_csv(a.positional()[0]);
  const auto db = io::read_diagram_csv(a.positional()[1]);
  const auto r = topology::wasserstein(da, db, static_cast<int>(dim), opt);
  print_result(a, r);
  return 0;
}

namespace {
void print_result(const Args& a, const topology::DistanceResult& r) {
  if (a.flag("bounds"))
    std::printf("%s,%s,%s\n", io::format_double(r.value).c_str(),
                io::format_double(r.lower).c_str(), io::format_double(r.upper).c_str());
  else
    std::printf("%s\n", io::format_double(r.value).c_str());
}
}  // namespace

}  // namespace forcescape::cli
