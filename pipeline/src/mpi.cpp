// The MPI world (mpi.hpp): a thin layer over the few MPI calls a run makes, so that no
// other file includes <mpi.h> but the store's, and the serial build has none at all.
#include "forcescape/pipeline/mpi.hpp"

#include <cstdlib>

#ifdef FORCESCAPE_MPI
#include <mpi.h>
#endif

namespace forcescape::pipeline::mpi {

namespace {

World g_world;

#ifdef FORCESCAPE_MPI
constexpr int kStopTag = 7301;

bool launched_by_mpi() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK", "PMI_RANK"})
    if (std::getenv(v)) return true;
  return false;
}

void finalize_at_exit() {
  int fin = 0;
  MPI_Finalized(&fin);
  if (!fin) MPI_Finalize();
}
#endif

}  // namespace

bool built_with_mpi() {
#ifdef FORCESCAPE_MPI
  return true;
#else
  return false;
#endif
}

const World& init() {
#ifdef FORCESCAPE_MPI
  int already = 0;
  MPI_Initialized(&already);
  if (!already && launched_by_mpi()) {
    int provided = 0;
    // Worker threads compute; only the calling thread talks to MPI.
    MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);
    MPI_Comm_rank(MPI_COMM_WORLD, &g_world.rank);
    MPI_Comm_size(MPI_COMM_WORLD, &g_world.size);
    g_world.active = true;
    std::atexit(finalize_at_exit);
  }
#endif
  return g_world;
}

const World& world() { return g_world; }

namespace {
enum class Op { min, max, sum };
std::int64_t reduce(std::int64_t v, Op op) {
#ifdef FORCESCAPE_MPI
  if (!g_world.active) return v;
  long long in = v, out = 0;
  MPI_Allreduce(&in, &out, 1, MPI_LONG_LONG, op == Op::min ? MPI_MIN : op == Op::max ? MPI_MAX : MPI_SUM,
                MPI_COMM_WORLD);
  return out;
#else
  (void)op;
  return v;
#endif
}
}  // namespace

void barrier() {
#ifdef FORCESCAPE_MPI
  if (g_world.active) MPI_Barrier(MPI_COMM_WORLD);
#endif
}

std::int64_t allreduce_min(std::int64_t v) { return reduce(v, Op::min); }
std::int64_t allreduce_max(std::int64_t v) { return reduce(v, Op::max); }
std::int64_t allreduce_sum(std::int64_t v) { return reduce(v, Op::sum); }

void broadcast(std::string& bytes, int root) {
#ifdef FORCESCAPE_MPI
  if (!g_world.active) return;
  long long n = static_cast<long long>(bytes.size());
  MPI_Bcast(&n, 1, MPI_LONG_LONG, root, MPI_COMM_WORLD);
  bytes.resize(static_cast<std::size_t>(n));
  if (n > 0) MPI_Bcast(bytes.data(), static_cast<int>(n), MPI_CHAR, root, MPI_COMM_WORLD);
#else
  (void)bytes;
  (void)root;
#endif
}

void send_stop() {
#ifdef FORCESCAPE_MPI
  if (!g_world.active) return;
  static const int one = 1;  // the send buffer outlives the freed requests
  for (int r = 0; r < g_world.size; ++r) {
    if (r == g_world.rank) continue;
    MPI_Request req;  // small: sent eagerly, never waited on
    MPI_Isend(&one, 1, MPI_INT, r, kStopTag, MPI_COMM_WORLD, &req);
    MPI_Request_free(&req);
  }
#endif
}

bool stop_requested() {
#ifdef FORCESCAPE_MPI
  if (!g_world.active) return false;
  int flag = 0;
  MPI_Iprobe(MPI_ANY_SOURCE, kStopTag, MPI_COMM_WORLD, &flag, MPI_STATUS_IGNORE);
  return flag != 0;
#else
  return false;
#endif
}

#ifdef FORCESCAPE_MPI
struct SharedCounter::Impl {
  MPI_Win win = MPI_WIN_NULL;
  long long* base = nullptr;
};
SharedCounter::SharedCounter() : impl_(nullptr) {
  if (!g_world.active) return;
  impl_ = new Impl;
  const MPI_Aint bytes = g_world.rank == 0 ? static_cast<MPI_Aint>(sizeof(long long)) : 0;
  MPI_Win_allocate(bytes, sizeof(long long), MPI_INFO_NULL, MPI_COMM_WORLD, &impl_->base, &impl_->win);
  if (g_world.rank == 0) *impl_->base = 0;
  MPI_Barrier(MPI_COMM_WORLD);  // the zero is in place before anyone takes
  MPI_Win_lock_all(0, impl_->win);
}
SharedCounter::~SharedCounter() {
  if (!impl_) return;
  MPI_Win_unlock_all(impl_->win);
  MPI_Win_free(&impl_->win);
  delete impl_;
}
std::int64_t SharedCounter::take() {
  if (!impl_) return local_++;
  const long long one = 1;
  long long old = 0;
  MPI_Fetch_and_op(&one, &old, MPI_LONG_LONG, 0, 0, MPI_SUM, impl_->win);
  MPI_Win_flush(0, impl_->win);
  return old;
}
#else
struct SharedCounter::Impl {};
SharedCounter::SharedCounter() : impl_(nullptr) {}
SharedCounter::~SharedCounter() = default;
std::int64_t SharedCounter::take() { return local_++; }
#endif

void abort_job(int code) {
#ifdef FORCESCAPE_MPI
  if (g_world.active) MPI_Abort(MPI_COMM_WORLD, code);
#endif
  std::exit(code);
}

}  // namespace forcescape::pipeline::mpi
