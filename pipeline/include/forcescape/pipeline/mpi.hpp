// The MPI world of a `forcescape run` (docs/scaling.md). In the default (serial) build, and
// in the MPI build when the process was not started by an MPI launcher, there is one
// process: rank 0 of 1, every collective an identity. No MPI header is included here.
#pragma once
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace forcescape::pipeline::mpi {

struct World {
  int rank = 0;
  int size = 1;
  bool active = false;  // MPI_Init was called (MPI build, started by mpirun/srun)
};

// True in the build configured with -DFORCESCAPE_MPI=ON.
bool built_with_mpi();

// Calls MPI_Init once when built with MPI and a launcher started this process (its
// environment names a rank: OMPI_COMM_WORLD_SIZE, PMI_SIZE or PMIX_RANK); otherwise does
// nothing. Finalised at exit.
const World& init();
const World& world();

// Collectives over every rank (identities with one process).
void barrier();
std::int64_t allreduce_min(std::int64_t v);
std::int64_t allreduce_max(std::int64_t v);
std::int64_t allreduce_sum(std::int64_t v);
void broadcast(std::string& bytes, int root);

// A counter every rank takes numbers from, 0, 1, 2, ... each once (dynamic work sharing:
// MPI_Fetch_and_op on a window held by rank 0). Creating and destroying it are collective.
// Within a node (and with UCX's hardware atomics) a take never waits for rank 0; over plain
// TCP it waits until rank 0 next enters MPI (between its chunks). With one process it
// counts locally.
class SharedCounter {
 public:
  SharedCounter();
  ~SharedCounter();
  SharedCounter(const SharedCounter&) = delete;
  SharedCounter& operator=(const SharedCounter&) = delete;
  std::int64_t take();

 private:
  struct Impl;
  Impl* impl_;
  std::int64_t local_ = 0;
};

// A rank that fails tells every other rank, which asks between chunks.
void send_stop();
bool stop_requested();

// Ends every rank of the job at once (after a failure inside a collective write, where the
// other ranks cannot be told): the journals keep every computed frame.
[[noreturn]] void abort_job(int code);

// Thrown on the ranks that did not fail when another rank failed: that rank says what
// went wrong (one line); these exit non-zero quietly.
struct PeerFailed : std::runtime_error {
  PeerFailed() : std::runtime_error("another rank failed") {}
};

}  // namespace forcescape::pipeline::mpi
