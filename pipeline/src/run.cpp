// Streamed, threaded, resumable execution of a plan (run.hpp).
#include "forcescape/pipeline/run.hpp"

#include <algorithm>
#include <chrono>
#include <ctime>
#include <cmath>
#include <exception>
#include <filesystem>
#include <fstream>
#include <limits>
#include <cctype>
#include <map>
#include <set>
#include <tuple>
#include <optional>
#include <thread>

#include <unistd.h>

#include "analysis.hpp"
#include "forcescape/common/parallel.hpp"
#include "dem_source.hpp"
#include "forcescape/dem/classical_measures.hpp"
#include "forcescape/dem/measure_table.hpp"
#include "forcescape/dem/graph_view.hpp"
#include "forcescape/dem/lammps_import.hpp"
#include "forcescape/correlate/resample.hpp"
#include "forcescape/correlate/series_table.hpp"
#include "forcescape/common/out_of_memory.hpp"
#include "forcescape/imaging/apparatus.hpp"
#include "forcescape/imaging/frame_source.hpp"
#include "forcescape/imaging/image_io.hpp"
#include "forcescape/imaging/image_measures.hpp"
#include "forcescape/imaging/preprocess.hpp"
#include "forcescape/io/budget.hpp"
#include "forcescape/io/diagram_csv.hpp"
#include "forcescape/io/error.hpp"
#include "forcescape/io/log.hpp"
#include "forcescape/pipeline/mpi.hpp"
#include "forcescape/pipeline/report.hpp"
#include "forcescape/pipeline/store.hpp"
#include "forcescape/pipeline/store_layout.hpp"
#include "forcescape/topology/cubical_persistence.hpp"
#include "forcescape/topology/flag_persistence.hpp"
#include "forcescape/topology/representatives.hpp"
#include "forcescape/topology/measures.hpp"
#include "forcescape/topology/change_map.hpp"
#include "forcescape/topology/tracks.hpp"
#include "forcescape/topology/wasserstein.hpp"
#include "forcescape/commit.hpp"
#include "forcescape/version.hpp"
#include "journal.hpp"
#include "run_internal.hpp"
#include "run_compute.hpp"
#include "run_store.hpp"
#include "store_guard.hpp"

namespace forcescape::pipeline {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

double seconds_since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}




// Every parallel loop of the run: a task's exception reaches the caller (the lowest
// index's), never std::terminate.
using common::parallel_for;

// The per-frame measures of produced_series() that come from one frame's diagram, in
// that order (w2_* and signals excluded).
std::vector<std::string> frame_measure_names(const RunDescription& d) {
  std::vector<std::string> out;
  for (const auto& s : produced_series(d)) {
    if (s.rfind("w2_", 0) == 0) continue;
    bool signal = false;
    for (const auto& g : d.signals) signal |= g.name == s;
    if (!signal) out.push_back(s);
  }
  return out;
}


using run_detail::change_group;
using run_detail::cpu_since;
using run_detail::crc_of;
using run_detail::read_bytes;
using run_detail::thread_cpu_seconds;
using run_detail::cycle_columns;
using run_detail::cycle_group;
using run_detail::FrameComputer;
using run_detail::frame_measures;
using run_detail::FrameWork;
using run_detail::kSkippedReasonBytes;
using run_detail::Signal;
using run_detail::StoreWriter;
using run_detail::track_group;
using run_detail::version_text;




std::string journal_path(const std::string& store) { return store + ".journal"; }

std::string partial_path(const std::string& store) { return store + ".partial"; }

// The part of a run description that the per-frame results depend on: the text without
// comments, blank lines and the tables (and [run] keys) that only the analysis and the
// report read. Two descriptions with the same fingerprint give the same frames, so a
// finished or unfinished run's frames are reused when only the analysis changed.
std::string frame_fingerprint(const std::string& text) {
  std::string out, table, heatmap_value, heatmap_dim_value, dims_value;
  std::size_t pos = 0;
  while (pos <= text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    std::string line = text.substr(pos, end - pos);
    pos = end + 1;
    char quote = 0;  // cut a comment that is not inside a string
    for (std::size_t i = 0; i < line.size(); ++i) {
      const char c = line[i];
      if (quote) {
        if (c == '\\' && quote == '"') ++i;
        else if (c == quote) quote = 0;
      } else if (c == '"' || c == '\'') {
        quote = c;
      } else if (c == '#') {
        line.resize(i);
        break;
      }
    }
    while (!line.empty() && (line.back() == ' ' || line.back() == '\t' || line.back() == '\r')) line.pop_back();
    std::size_t lead = line.find_first_not_of(" \t");
    if (lead == std::string::npos) continue;
    line.erase(0, lead);
    if (line.front() == '[') {
      table = line;
      if (table == "[correlate]" || table == "[events]" || table == "[report]") continue;
    } else {
      const std::string key = line.substr(0, line.find_first_of(" \t="));
      if (table == "[correlate]" || table == "[events]") continue;
      // The heat map is computed by the analysis from the stored diagrams; it changes the
      // frames only through the dims it adds to the stored ones (below).
      if (table == "[compute]" && (key == "heatmap" || key == "heatmap_dim")) {
        const auto eq = line.find('=');
        (key == "heatmap" ? heatmap_value : heatmap_dim_value) = eq == std::string::npos ? "" : line.substr(eq + 1);
        continue;
      }
      if (table == "[compute]" && (key == "dims" || key == "w2")) {  // the dims stored without a heat map
        const auto eq = line.find('=');
        dims_value += eq == std::string::npos ? "" : " " + line.substr(eq + 1);
      }
      if (table == "[report]" && key != "frame") continue;  // the preview frame is computed per frame
      if (table == "[run]" && (key == "name" || key == "report")) continue;
      if (table == "[report]") out += "[report]\n";
    }
    out += line;
    out += '\n';
  }
  // A heat map over a dim that compute.dims and w2 do not store makes the run store it.
  if (!heatmap_value.empty()) {
    const auto ints = [](const std::string& v) {
      std::set<long> found;
      for (std::size_t i = 0; i < v.size();) {
        if (!std::isdigit(static_cast<unsigned char>(v[i]))) {
          ++i;
          continue;
        }
        std::size_t e = i;
        while (e < v.size() && std::isdigit(static_cast<unsigned char>(v[e]))) ++e;
        found.insert(std::stol(v.substr(i, e - i)));
        i = e;
      }
      return found;
    };
    const auto hd = ints(heatmap_dim_value);
    const long dim = hd.empty() ? 0 : *hd.begin();
    if (!ints(dims_value).contains(dim)) out += "[compute] stores the heat map's dim " + std::to_string(dim) + "\n";
  }
  return out;
}

class Runner {
 public:
  Runner(const RunDescription& d, const Plan& p, const RunOptions& o)
      : d_(d), p_(p), o_(o), measure_names_(frame_measure_names(d)),
        threads_(o.threads > 0 ? o.threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()))),
        writer_(d, p, measure_names_, [this](std::int64_t j) { return file_of(j); },
                [this](std::int64_t j) { return block_of(j); }),
        computer_(d, p, threads_, [this](std::int64_t j) { return file_of(j); }) {
    if (d.dem) {
      reader_.emplace(dem_source_spec(*d.dem));
      gv_ = dem::weight_from_string(d.dem->weight);
      gv_.exclude_walls = d.dem->exclude_walls;
      gv_.cutoff = d.dem->cutoff;
      classical_.emplace(d);  // classical_series(): measure options, columns, slabs (dem_source.hpp)
      return;
    }
    skip_bad_ = d.frames->skip_bad;
  }

  // What a store already on disk is to this run (existing_store).
  enum class Existing { none, same, reanalyse };

  // A serial run: the journal and store found beside it decide what is left to do (a
  // complete store: only the report; a journal: resume after its last frame), then the
  // frames are computed chunk by chunk and the analysis ends the run.
  RunSummary run() {
    if (mpi::world().active) return run_mpi();
    const auto start = Clock::now();
    RunSummary sum;
    sum.threads = threads_;
    sum.frames_total = p_.work_frames();
    check_paths();  // before anything is read or written
    fs::path sp(d_.store);
    if (sp.has_parent_path()) fs::create_directories(sp.parent_path());
    StoreLock lock(d_.store);
    const std::string jpath = journal_path(d_.store), ppath = partial_path(d_.store);
    blocks_ = block_starts();
    std::optional<journal::Header> header = open_serial_journal(jpath, ppath);
    const Existing existing = settle_existing_store(header.has_value());
    if (existing == Existing::reanalyse) return reanalyse(start);
    if (existing == Existing::same) {
      if (header) fs::remove(jpath);
      sum.frames_resumed = p_.work_frames();
      sum.analysis_resumed = true;
      sum.complete = true;
      return with_report(sum, start);
    }
    // Every check of the inputs runs before the journal exists: a run that fails them
    // leaves nothing behind.
    signals_ = compute_signals();
    if (d_.frames) imaging::check_one_bit_depth(p_.files, p_.frames);  // from the headers
    const bool resume = header.has_value();
    if (resume)
      verify_header(*header, jpath);
    else
      header = fresh_header();
    set_global_range(*header);

    std::optional<journal::Writer> jw;
    std::optional<Store> store;
    open_serial_store(jpath, ppath, *header, resume, jw, store);
    sum.frames_resumed = done_;
    compute_serial_frames(store, jw, jpath, ppath, sum);
    if (sum.interrupted) {
      writer_.flush(*store, true);
      store->flush();
      store->close();
      jw->close();
      sum.seconds = seconds_since(start);
      return sum;
    }
    writer_.flush(*store, true);
    sum.frames_skipped = writer_.frames_skipped();
    // The analysis cannot be cut short between two of its writes, so an interrupt here
    // ends the process at once: every frame is in the journal, and the next run redoes
    // the analysis (the half-written .partial file is never read).
    auto t = Clock::now();
    {
      AnalysisWatch watch(o_.stop, d_.store, p_.work_frames(), jpath);
      analyse_and_swap_in(store);
    }
    jw->close();
    fs::remove(jpath);
    journal::crash_point("journal: removed");
    sum.stage.analysis = seconds_since(t);
    sum.complete = true;
    return with_report(sum, start);
  }

  // The serial journal's header, if one is there and readable (a restart removes it, and
  // the MPI block journals and the partial store with it; a damaged header is removed with
  // a warning: every frame is computed again).
  std::optional<journal::Header> open_serial_journal(const std::string& jpath, const std::string& ppath) {
    if (o_.restart) {
      for (const auto& f : foreign_journals()) fs::remove(f);
      fs::remove(jpath);
      fs::remove(ppath);
    }
    std::optional<journal::Header> header;
    if (fs::exists(jpath)) {
      header = journal::read_header(jpath);
      if (!header) {
        // The header is synced before it gets its name, so this is a header damaged on disk:
        // nothing in the file can be trusted, every frame is computed again.
        std::error_code ec;
        const auto bytes = fs::file_size(jpath, ec);
        io::log_warn(jpath + ": its header is damaged (" + std::to_string(ec ? 0 : bytes) +
                     " bytes not trusted); the run starts afresh");
        fs::remove(jpath);
      }
    }
    return header;
  }

  // What the store already on disk holds for this run. A complete store of this very run
  // needs nothing computed (the report is redone; a journal beside it was left by a stop
  // between the store's rename and its removal). Block journals beside a complete store
  // were left the same way and are removed; without one, they are an MPI run to resume
  // under mpirun, which a serial run refuses.
  Existing settle_existing_store(bool have_journal) {
    const auto mpi_journals = foreign_journals();  // of an MPI run of this store
    const Existing existing = !o_.restart && fs::exists(d_.store) ? existing_store(have_journal) : Existing::none;
    if (existing != Existing::none)
      for (const auto& f : mpi_journals) fs::remove(f);
    else if (!o_.restart && !mpi_journals.empty())
      refuse(mpi_journals.front() + " is an unfinished MPI run of this store; resume it with mpirun -n 2 to " +
             std::to_string(kBlockRanks));
    return existing;
  }

  // The journal (created, or reopened after its last whole record) and the partial HDF5
  // store, which is derived from the journal: written afresh, by replaying it.
  void open_serial_store(const std::string& jpath, const std::string& ppath, const journal::Header& header,
                         bool resume, std::optional<journal::Writer>& jw, std::optional<Store>& store) {
    if (!resume) jw.emplace(journal::Writer::create(jpath, header));
    fs::remove(ppath);
    store.emplace(writer_.create(ppath, header, signals_));
    if (!resume) return;
    const auto rep = journal::replay(jpath, [&](std::int64_t j0, std::vector<journal::FrameResult>& frames) {
      replay_chunk(&*store, j0, frames);
    });
    done_ = rep.frames;
    if (!rep.damage.empty())
      io::log_warn(jpath + ": " + rep.damage + " at byte " + std::to_string(rep.valid_bytes) + "; frames " +
                   std::to_string(done_) + ".." + std::to_string(p_.work_frames() - 1) + " are computed again");
    jw.emplace(journal::Writer::reopen(jpath, rep.valid_bytes));
    io::log_info("resuming " + d_.store + ": " + std::to_string(done_) + " of " + std::to_string(p_.work_frames()) +
                 " frames already stored");
  }

  // The frames left, chunk by chunk, until the last or a stop (sum.interrupted). A failure
  // before the first frame leaves no store and no journal; a later one leaves the store
  // showing every journaled frame. Either way the first error is the one rethrown.
  void compute_serial_frames(std::optional<Store>& store, std::optional<journal::Writer>& jw,
                             const std::string& jpath, const std::string& ppath, RunSummary& sum) {
    try {
      if (done_ >= p_.work_frames()) return;
      std::optional<io::Progress> progress;
      if (o_.progress) progress.emplace("frames", p_.work_frames() - done_);
      while (done_ < p_.work_frames()) {
        if (stopping() || (o_.stop_after_frames >= 0 && done_ >= o_.stop_after_frames)) {
          sum.interrupted = true;
          break;
        }
        // Chunks start at multiples of `chunk`, also after a stop inside one.
        const std::int64_t n = std::min<std::int64_t>(d_.chunk - done_ % d_.chunk, p_.work_frames() - done_);
        const auto got = process_chunk(&*store, *jw, done_, n, progress, sum.stage);
        sum.frames_computed += got;
        if (got < n) {  // stopped inside the chunk
          sum.interrupted = true;
          break;
        }
      }
      if (progress) progress->finish();
      if (!d_.dem) imaging::report_preprocess_warnings(d_.frames->source);  // once per run (issue 14.3)
    } catch (...) {
      if (done_ == 0) {  // failed before its first frame: no store, no journal
        store.reset();
        jw.reset();
        fs::remove(ppath);
        fs::remove(jpath);
      } else {
        try {  // the live view shows every frame the journal holds; the first error is the one said
          writer_.flush(*store, true);
        } catch (...) {
        }
      }
      throw;
    }
  }

  // ---- MPI (docs/scaling.md) -------------------------------------------------------
  // The frames are cut into blocks of whole chunks, largest first ("guided": each block is
  // 1/16 of the chunks left, down to 16 frames or fewer in a short run), and the ranks take blocks in order from a
  // shared counter as they finish the last: unequal frames (a DEM run through jamming)
  // still end close together. Each block has its own journal, STORE.journal.block-B-of-M
  // (with one rank: the serial journal), so the blocks, their journals and a resume do not
  // depend on which rank computed what, nor on the number of ranks up to kBlockRanks. The
  // frames before a block that its first distances look back to are computed again by the
  // rank that takes it, unless that rank has just computed them (no rank waits for
  // another). When every block is journaled, every rank replays every journal, in frame
  // order, through the serial run's store calls into one parallel-HDF5 file: the calls and
  // their arguments are the same on every rank (HDF5's collective rule); the rows of block
  // B are written by rank B mod N. Rank 0 then adds the analysis, completes the store and
  // writes the report, as a serial run.
  static constexpr int kBlockRanks = 8;            // blocks are laid out for up to this many ranks
  static constexpr std::int64_t kMinBlockFrames = 16;
  std::vector<std::int64_t> block_starts() const {
    const std::int64_t w = p_.work_frames(), c = d_.chunk;
    if (mpi::world().size == 1) return {0, w};
    const std::int64_t parts = 2 * std::max<std::int64_t>(kBlockRanks, mpi::world().size);
    // Small blocks balance the tail; each costs the frames its first distances look back to
    // (computed again), so a block is at least 4 of those, and 16 frames when there are
    // enough frames for it.
    const std::int64_t lookback = p_.w2_dims.empty() ? 1 : d_.w2_stride;
    const std::int64_t min_frames = std::max(4 * lookback, std::min(kMinBlockFrames, w / (4 * parts)));
    const std::int64_t min_chunks = std::max<std::int64_t>(1, (min_frames + c - 1) / c);
    std::vector<std::int64_t> starts{0};
    std::int64_t left = (w + c - 1) / c, at = 0;
    while (left > 0) {
      const std::int64_t k = std::min(left, std::max(min_chunks, left / parts));
      at += k;
      left -= k;
      starts.push_back(std::min(w, at * c));
    }
    return starts;
  }
  int block_count() const { return static_cast<int>(blocks_.size()) - 1; }
  int block_of(std::int64_t j) const {
    return static_cast<int>(std::upper_bound(blocks_.begin(), blocks_.end(), j) - blocks_.begin()) - 1;
  }
  std::string block_journal(int b) const {
    return block_count() == 1 && mpi::world().size == 1
               ? journal_path(d_.store)
               : journal_path(d_.store) + ".block-" + std::to_string(b) + "-of-" + std::to_string(block_count());
  }
  // Journals of this store written by a run of another block layout (or the serial run).
  std::vector<std::string> foreign_journals() const {
    std::vector<std::string> out;
    const fs::path sp(d_.store);
    const fs::path dir = sp.has_parent_path() ? sp.parent_path() : fs::path(".");
    const std::string base = sp.filename().string() + ".journal";
    const std::string ours = base + ".block-", suffix = "-of-" + std::to_string(block_count());
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(dir, ec)) {
      const std::string name = e.path().filename().string();
      if (name.rfind(base, 0) != 0 || name.size() > base.size() + 40 || name.ends_with(".tmp")) continue;
      if (name.size() > base.size() && name.rfind(base + ".rank-", 0) != 0 && name.rfind(ours, 0) != 0) continue;
      const bool mine = mpi::world().size == 1 ? name == base : name.rfind(ours, 0) == 0 && name.ends_with(suffix);
      if (!mine) out.push_back(sp.has_parent_path() ? e.path().string() : name);
    }
    std::sort(out.begin(), out.end());
    return out;
  }
  void remove_block_journals() const {
    for (int b = 0; b < block_count(); ++b) fs::remove(block_journal(b));
  }

  // Every rank passes here with its own error (or none): when any rank failed, the
  // lowest such rank rethrows its error (its one line), the others throw PeerFailed.
  static void agree(const std::exception_ptr& err) {
    const int n = mpi::world().size, me = mpi::world().rank;
    const auto first = mpi::allreduce_min(err ? me : n);
    if (first == n) return;
    if (first == me) std::rethrow_exception(err);
    throw mpi::PeerFailed();
  }

  // Block b into its journal: resumed from what the journal holds, the frames before it
  // that the first distances look back to computed first (or kept from the block this
  // rank computed just before). False when stopped.
  bool compute_block(int b, RunSummary& sum, std::int64_t& computed_here,
                     std::optional<io::Progress>& progress) {
    const std::int64_t first = blocks_[static_cast<std::size_t>(b)], end = blocks_[static_cast<std::size_t>(b) + 1];
    const std::string jpath = block_journal(b);
    std::optional<journal::Writer> jw;
    std::optional<journal::Header> h;
    if (fs::exists(jpath)) {
      h = journal::read_header(jpath);
      if (!h) {
        io::log_warn(jpath + ": its header is damaged; frames " + std::to_string(first) + ".." +
                     std::to_string(end - 1) + " are computed again");
        fs::remove(jpath);
      }
    }
    done_ = first;
    if (h) {
      verify_header(*h, jpath);
      const auto rep = journal::replay(
          jpath,
          [&](std::int64_t j0, std::vector<journal::FrameResult>& frames) {
            if (j0 + static_cast<std::int64_t>(frames.size()) > end) refuse(jpath + " holds frames past its block");
            replay_chunk(nullptr, j0, frames);
          },
          first);
      if (!rep.damage.empty())
        io::log_warn(jpath + ": " + rep.damage + " at byte " + std::to_string(rep.valid_bytes) + "; frames " +
                     std::to_string(done_) + ".." + std::to_string(end - 1) + " are computed again");
      sum.frames_resumed += done_ - first;
      if (done_ == end) return true;  // its last frames are in the history now
      jw.emplace(journal::Writer::reopen(jpath, rep.valid_bytes));
    } else {
      if (!fresh_) fresh_ = fresh_header();
      jw.emplace(journal::Writer::create(jpath, *fresh_));
    }
    set_global_range(h ? *h : *fresh_);
    // The frames this block's distances look back to that the history lacks (it holds the
    // last frames of the block this rank computed or replayed just before, when adjacent).
    const std::int64_t lookback = p_.w2_dims.empty() ? 0 : d_.w2_stride;
    std::int64_t from = first;
    for (std::int64_t j = std::max<std::int64_t>(0, done_ - lookback); j < first && from == first; ++j)
      if (!history_.contains(j)) from = j;
    if (from < first) {
      // This rank's DEM reader is never past `from`: it only read the blocks it computed,
      // whose last `lookback` frames are in the history.
      if (d_.dem && seq_next_ > p_.frames[static_cast<std::size_t>(from)])
        throw std::logic_error("mpi: the DEM reader is past the edge frames of block " + std::to_string(b));
      compute_edge_frames(from, first);
    }
    while (done_ < end) {
      if (stopping() || mpi::stop_requested() ||
          (o_.stop_after_frames >= 0 && computed_here >= o_.stop_after_frames))
        return false;
      const std::int64_t n = std::min<std::int64_t>(d_.chunk - done_ % d_.chunk, end - done_);
      const auto got = process_chunk(nullptr, *jw, done_, n, progress, sum.stage);
      computed_here += got;
      if (got < n) return false;
    }
    jw->close();
    return true;
  }

  RunSummary run_mpi() {
    const auto start = Clock::now();
    const auto& world = mpi::world();
    const bool root = world.rank == 0;
    RunSummary sum;
    sum.threads = threads_;
    sum.frames_total = p_.work_frames();
    blocks_ = block_starts();
    const std::string ppath = partial_path(d_.store);

    // 1. Rank 0 alone: the lock, --restart, what an existing store is to this run.
    std::optional<StoreLock> lock;
    const std::string decision = mpi_settle_existing(lock, ppath);
    if (decision != "none") {  // nothing to compute: rank 0 finishes as a serial run would
      if (!root) {
        sum.complete = true;
        return sum;
      }
      if (decision == "reanalyse") return reanalyse(start);
      remove_block_journals();
      sum.frames_resumed = p_.work_frames();
      sum.analysis_resumed = true;
      sum.complete = true;
      return with_report(sum, start);
    }
    // 2. Every rank: the signals, then its blocks.
    if (!mpi_compute_blocks(sum)) {
      sum.interrupted = true;
      sum.seconds = seconds_since(start);
      return sum;
    }
    if (root && sum.frames_resumed > 0)
      io::log_info("resuming " + d_.store + ": " + std::to_string(sum.frames_resumed) + " of " +
                   std::to_string(p_.work_frames()) + " frames already stored (" + std::to_string(world.size) +
                   " ranks)");
    if (!d_.dem) imaging::report_preprocess_warnings(d_.frames->source);
    // 3. Every rank: the one parallel-HDF5 file.
    mpi_write_store(ppath, sum);
    // 4. Rank 0: the analysis, the complete store, the report.
    if (!root) {
      sum.complete = true;
      sum.seconds = seconds_since(start);
      return sum;
    }
    const auto t = Clock::now();
    {
      std::optional<Store> store;
      store.emplace(ppath, Store::Mode::write);
      AnalysisWatch watch(o_.stop, d_.store, p_.work_frames(),
                          block_count() == 1 ? block_journal(0) : journal_path(d_.store) + ".block-*");
      sum.frames_skipped = writer_.frames_skipped();
      analyse_and_swap_in(store, true);
    }
    remove_block_journals();
    journal::crash_point("journal: removed");
    sum.stage.analysis = seconds_since(t);
    sum.complete = true;
    return with_report(sum, start);
  }

  // Step 1 of an MPI run: rank 0 takes the lock, applies --restart, refuses the journals
  // of a run of another number of ranks and decides what an existing store is to this run
  // ("none", "same", "reanalyse"); every rank gets the decision, or rank 0's error.
  std::string mpi_settle_existing(std::optional<StoreLock>& lock, const std::string& ppath) {
    const auto& world = mpi::world();
    std::exception_ptr err;
    std::string decision = "none";
    try {
      check_paths();
      fs::path sp(d_.store);
      if (sp.has_parent_path()) fs::create_directories(sp.parent_path());
      if (world.rank == 0) {
        lock.emplace(d_.store);
        if (o_.restart) {
          for (const auto& f : foreign_journals()) fs::remove(f);
          remove_block_journals();
          fs::remove(ppath);
        }
        const auto other = foreign_journals();
        if (!other.empty()) {
          const bool serial = fs::path(other.front()).filename() == fs::path(journal_path(d_.store)).filename();
          refuse(other.front() + " is an unfinished run of another number of ranks (this job has " +
                 std::to_string(world.size) + "); resume it " +
                 (serial ? std::string("without mpirun, or with mpirun -n 1")
                 : world.size > kBlockRanks
                     ? "with 2 to " + std::to_string(kBlockRanks) + " ranks (its blocks are laid out for those)"
                     : std::string("with the number of ranks it was started with")));
        }
        bool have_journal = false;
        for (int b = 0; b < block_count(); ++b) have_journal = have_journal || fs::exists(block_journal(b));
        if (!o_.restart && fs::exists(d_.store)) {
          const Existing e = existing_store(have_journal);
          decision = e == Existing::same ? "same" : e == Existing::reanalyse ? "reanalyse" : "none";
        }
      }
    } catch (...) {
      err = std::current_exception();
    }
    agree(err);
    mpi::broadcast(decision, 0);
    return decision;
  }

  // Step 2: the signals on every rank, then blocks from the shared counter until none is
  // left. A failing rank stops the others between chunks. Fills the summary's counts and
  // compute times (summed and reduced over the ranks); false when any rank was stopped.
  bool mpi_compute_blocks(RunSummary& sum) {
    const auto& world = mpi::world();
    std::exception_ptr err;
    try {
      signals_ = compute_signals();
      if (d_.frames) imaging::check_one_bit_depth(p_.files, p_.frames);  // from the headers
    } catch (...) {
      err = std::current_exception();
    }
    agree(err);
    bool interrupted = false;
    std::int64_t computed_here = 0;
    const auto compute_start = Clock::now();
    {
      mpi::SharedCounter counter;  // collective: made and freed by every rank
      try {
        std::optional<io::Progress> progress;
        if (o_.progress && world.rank == 0)
          progress.emplace("frames, rank 0's share (" + std::to_string(world.size) + " ranks)",
                           (p_.work_frames() + world.size - 1) / world.size);
        for (;;) {
          const std::int64_t b = counter.take();
          if (b >= block_count()) break;
          if (!compute_block(static_cast<int>(b), sum, computed_here, progress)) {
            interrupted = true;
            break;
          }
        }
        if (progress) progress->finish();
      } catch (...) {
        err = std::current_exception();
        mpi::send_stop();
      }
    }
    const auto compute_us = static_cast<std::int64_t>(seconds_since(compute_start) * 1e6);
    agree(err);
    sum.frames_computed = computed_here;
    sum.ranks = world.size;
    sum.compute_wall_min = static_cast<double>(mpi::allreduce_min(compute_us)) * 1e-6;
    sum.compute_wall_max = static_cast<double>(mpi::allreduce_max(compute_us)) * 1e-6;
    sum.frames_computed = mpi::allreduce_sum(sum.frames_computed);
    sum.frames_resumed = mpi::allreduce_sum(sum.frames_resumed);
    return mpi::allreduce_max(interrupted ? 1 : 0) == 0;
  }

  // Step 3: every rank writes the one parallel-HDF5 file from every journal in frame
  // order. A failure inside collective writes cannot be agreed on: the job ends at once
  // (the journals hold every frame; the same command again writes the file again).
  void mpi_write_store(const std::string& ppath, RunSummary& sum) {
    const auto& world = mpi::world();
    const auto t = Clock::now();
    try {
      history_.clear();
      std::optional<Store> store;
      const auto h0 = journal::read_header(block_journal(0));  // the same header in every block's journal
      if (!h0) throw io::InputError::at(block_journal(0), "its header is damaged");
      store.emplace(writer_.create(ppath, *h0, signals_, Store::Mode::create_parallel));
      for (int b = 0; b < block_count(); ++b) {
        const std::int64_t a = blocks_[static_cast<std::size_t>(b)], e = blocks_[static_cast<std::size_t>(b) + 1];
        done_ = a;
        const auto rep = journal::replay(
            block_journal(b),
            [&](std::int64_t j0, std::vector<journal::FrameResult>& frames) {
              replay_chunk(&*store, j0, frames, false);
            },
            a);
        if (rep.frames != e - a)
          throw io::InputError::at(block_journal(b), "holds " + std::to_string(rep.frames) + " of its " +
                                                         std::to_string(e - a) + " frames" +
                                                         (rep.damage.empty() ? "" : " (" + rep.damage + ")"));
      }
      writer_.flush(*store, true);
      writer_.finish_tracks(*store);
      store->flush();
      store->close();
    } catch (const std::exception& e) {
      std::fprintf(stderr, "forcescape run: rank %d: %s: %s\n", world.rank, ppath.c_str(), e.what());
      mpi::abort_job(1);
    }
    sum.stage.store += seconds_since(t);
    mpi::barrier();
    sum.store_wall = static_cast<double>(mpi::allreduce_max(static_cast<std::int64_t>(seconds_since(t) * 1e6))) * 1e-6;
  }

  // Only the stored dims are kept, journaled and looked back to (the engine may compute
  // more for the measures).
  void drop_unstored_dims(topology::Diagram& d) const {
    std::erase_if(d.points, [&](const topology::PersistencePoint& pt) {
      return std::find(p_.stored_dims.begin(), p_.stored_dims.end(), pt.dim) == p_.stored_dims.end();
    });
  }

  // Frames [a, first), which the distances of frame `first` look back to: computed, kept
  // in the history, not stored (a DEM frame's contacts and particles before `first` are
  // read again by read_networks on its way to `first`).
  void compute_edge_frames(std::int64_t a, std::int64_t first) {
    std::vector<FrameWork> work(static_cast<std::size_t>(first - a));
    compute_frames(a, work, /*honour_stop=*/false);  // a block's start: computed whole
    if (skip_bad_) skip_bad_frames(a, work, /*warn=*/false);  // the block that journals them says so
    for (auto& w : work) {
      if (w.error) std::rethrow_exception(w.error);
      drop_unstored_dims(w.diagram);
      w.raw.reset();
      w.processed.reset();
    }
    if (d_.dem && d_.change_maps) {
      prev_graph_ = std::move(work.back().graph);
      prev_graph_frame_ = first - 1;
    }
    if (!d_.dem) {  // the size rule of process_chunk
      const auto n = static_cast<std::int64_t>(work.size());
      if (const auto kept = check_frame_sizes(a, work, n, /*warn=*/false); kept < n)
        std::rethrow_exception(work[static_cast<std::size_t>(kept)].error);
    }
    keep_history(a, work);
  }

 private:
  // Ends the process (exit 130) when the stop flag is set while it lives.
  class AnalysisWatch {
   public:
    // `kept`: where the frames are kept for the next run (the journal, or the old store).
    AnalysisWatch(const std::atomic<bool>* stop, const std::string& store, std::int64_t frames, std::string kept)
        : stop_(stop) {
      if (!stop_) return;
      thread_ = std::thread([this, partial = partial_path(store), lock = lock_path(store), frames,
                             journal = std::move(kept)] {
        while (!done_.load()) {
          if (stop_->load()) {
            ::unlink(partial.c_str());
            ::unlink(lock.c_str());
            std::fprintf(stderr,
                         "forcescape run: interrupted in the analysis; all %lld frames are kept in %s; run "
                         "the same command again to finish\n",
                         static_cast<long long>(frames), journal.c_str());
            std::fflush(stderr);
            ::_exit(130);
          }
          std::this_thread::sleep_for(std::chrono::milliseconds(20));
        }
      });
    }
    ~AnalysisWatch() {
      done_ = true;
      if (thread_.joinable()) thread_.join();
    }
    AnalysisWatch(const AnalysisWatch&) = delete;
    AnalysisWatch& operator=(const AnalysisWatch&) = delete;

   private:
    const std::atomic<bool>* stop_;
    std::atomic<bool> done_{false};
    std::thread thread_;
  };

  bool stopping() const { return o_.stop && o_.stop->load(); }

  std::string file_of(std::int64_t j) const {
    return p_.files[static_cast<std::size_t>(p_.frames[static_cast<std::size_t>(j)])];
  }

  // No output may be an input, nor two outputs one file.
  void check_paths() const {
    std::vector<RolePath> in, out;
    if (!d_.file.empty()) in.push_back({"the run description", d_.file});
    for (const auto& f : p_.files) in.push_back({"a frame", f});
    for (const auto& s : d_.signals) in.push_back({"signal '" + s.name + "'", s.file});
    if (d_.frames && !d_.frames->mask.empty()) in.push_back({"the mask", d_.frames->mask});
    if (d_.frames && !d_.frames->timestamps.empty()) in.push_back({"the timestamps", d_.frames->timestamps});
    if (d_.dem) {
      in.push_back({"the atoms dump", d_.dem->atoms});
      in.push_back({"the contacts dump", d_.dem->contacts});
    }
    out.push_back({"the store", d_.store});
    out.push_back({"the store's journal", journal_path(d_.store)});
    out.push_back({"the store being written", partial_path(d_.store)});
    out.push_back({"the store's lock", lock_path(d_.store)});
    if (!d_.report.empty()) out.push_back({"the report", d_.report});
    check_outputs(in, out);
  }

  // rescale = "global": the range the journal's header fixed for every frame.
  void set_global_range(const journal::Header& h) {
    if (h.global_range) computer_.preprocess().global_range = imaging::Range{h.global_range->first, h.global_range->second, true};
  }

  journal::Header fresh_header() {
    journal::Header h = fresh_header_inputs();
    if (p_.global_range_pass) h.global_range = global_range();
    else if (p_.global_range) h.global_range = *p_.global_range;  // preprocess.rescale_range
    return h;
  }

  journal::Header fresh_header_inputs() {
    journal::Header h;
    h.forcescape_version = version_text();
    h.description = d_.text;
    h.frames_total = p_.work_frames();
    h.chunk = d_.chunk;
    for (const auto& s : signals_) h.inputs.push_back({"signal '" + s.name + "'", s.file, s.crc, s.bytes});
    if (d_.dem)
      for (const auto& [role, file] : dem_inputs())
        h.inputs.push_back({role, file, file_crc32(file), static_cast<std::int64_t>(fs::file_size(file))});
    if (d_.frames && !d_.frames->mask.empty())
      h.inputs.push_back({"the mask", d_.frames->mask, file_crc32(d_.frames->mask),
                          static_cast<std::int64_t>(fs::file_size(d_.frames->mask))});
    if (d_.frames && !d_.frames->timestamps.empty())  // frames.timestamps: the frame times
      h.inputs.push_back({"the timestamps", d_.frames->timestamps, file_crc32(d_.frames->timestamps),
                          static_cast<std::int64_t>(fs::file_size(d_.frames->timestamps))});
    return h;
  }

  // The DEM input files by role ("atoms": the dump's atoms, the CSV particle table or
  // PeGS2's particle positions; "contacts", absent when they are detected).
  std::vector<std::pair<std::string, std::string>> dem_inputs() const {
    if (d_.dem->contacts.empty()) return {{"atoms", d_.dem->atoms}};
    return {{"atoms", d_.dem->atoms}, {"contacts", d_.dem->contacts}};
  }

  [[noreturn]] void refuse(const std::string& why) const {
    throw io::InputError::at(d_.store, why + "; run with --restart to discard it, or choose another store path");
  }

  // The journal must be this run's: the same description, forcescape and inputs.
  void verify_header(const journal::Header& h, const std::string& jpath) {
    if (h.forcescape_version != version_text())
      refuse("the unfinished run in " + jpath + " was written by forcescape " + h.forcescape_version +
             ", this is " + version_text());
    // Only the analysis may differ: the frames it holds are those this description gives.
    if (frame_fingerprint(h.description) != frame_fingerprint(d_.text))
      refuse("the unfinished run in " + jpath + " was written from a different run description (its frames "
             "differ, not only the analysis)");
    if (h.description != d_.text)
      io::log_info(jpath + ": only the analysis of the unfinished run changed; its frames are kept");
    if (h.frames_total != p_.work_frames())
      refuse("the unfinished run selected " + std::to_string(h.frames_total) + " frames, the inputs now give " +
             std::to_string(p_.work_frames()));
    const auto now = fresh_header_inputs().inputs;  // the same list, checksummed again
    for (const auto& in : h.inputs) {
      const auto it = std::find_if(now.begin(), now.end(), [&](const journal::InputCheck& c) { return c.role == in.role; });
      if (it == now.end()) refuse("the unfinished run read " + in.role + ", which this description does not");
      if (it->crc != in.crc) refuse(in.role + " (" + in.file + ") changed since the run started (crc32 differs)");
    }
  }

  // One journal record: its frames go to the store and to the distances' history.
  // s: the HDF5 file, or null (an MPI rank resuming its block: the history only).
  // check_files: false when this very job computed or checked the frames (MPI store phase).
  void replay_chunk(Store* s, std::int64_t j0, std::vector<journal::FrameResult>& frames, bool check_files = true) {
    const auto n = static_cast<std::int64_t>(frames.size());
    if (j0 + n > p_.work_frames()) refuse("the journal holds more frames than the run selects");
    if (!d_.dem && check_files) {  // stored frames must be the same files with the same bytes
      std::vector<std::string> mismatch(frames.size());
      parallel_for(frames.size(), threads_, [&](std::size_t i) {
        const std::string f = file_of(j0 + static_cast<std::int64_t>(i));
        if (frame_crc32(f, !frames[i].bad_reason.empty()) != frames[i].crc)
          mismatch[i] = "frame file " + f + " changed since it was stored (crc32 differs)";
      });
      for (const auto& m : mismatch)
        if (!m.empty()) refuse(m);
    }
    for (const auto& f : frames) {  // a record of this run has exactly this run's columns
      bool ok = f.measures.size() == measure_names_.size() && f.w2.size() == p_.w2_dims.size() &&
                f.changes.size() == (d_.change_maps ? p_.w2_dims.size() : 0) &&
                f.previous.size() == (d_.tracks ? p_.w2_dims.size() : 0);
      for (std::size_t k = 0; ok && k < f.previous.size(); ++k)
        ok = f.previous[k].size() == f.diagram.count(p_.w2_dims[k]);
      for (const auto& c : f.cycles)
        ok = ok && d_.cycles > 0 && c.cells.size() % (d_.dem ? 2 : 3) == 0 &&
             std::find(p_.stored_dims.begin(), p_.stored_dims.end(), c.dim) != p_.stored_dims.end();
      for (const auto& pt : f.diagram.points)
        ok = ok && std::find(p_.stored_dims.begin(), p_.stored_dims.end(), pt.dim) != p_.stored_dims.end();
      if (!ok) refuse("the journal's frame " + std::to_string(j0) + " does not have this run's measures and dims");
    }
    std::vector<FrameWork> work(frames.size());
    for (std::size_t i = 0; i < frames.size(); ++i) {
      static_cast<journal::FrameResult&>(work[i]) = std::move(frames[i]);
      if (!work[i].bad_reason.empty() && !skip_bad_) refuse("the journal's frame " + std::to_string(j0) + " was skipped, and frames.skip_bad is not set");
      if (frame_w_ < 0 && work[i].bad_reason.empty()) {
        frame_w_ = work[i].width;
        frame_h_ = work[i].height;
      }
    }
    keep_history(j0, work);
    done_ = j0 + n;
    if (s) writer_.to_store(*s, std::move(work));
  }

  // Diagrams that distances of later frames look back to.
  void keep_history(std::int64_t j0, const std::vector<FrameWork>& work) {
    if (p_.w2_dims.empty()) return;
    const std::int64_t end = j0 + static_cast<std::int64_t>(work.size());
    for (std::int64_t j = std::max(j0, end - d_.w2_stride); j < end; ++j) {
      history_[j] = work[static_cast<std::size_t>(j - j0)].diagram;
      if (!work[static_cast<std::size_t>(j - j0)].bad_reason.empty()) skipped_hist_.insert(j);
      else skipped_hist_.erase(j);
    }
    while (!history_.empty() && history_.begin()->first < end - d_.w2_stride) history_.erase(history_.begin());
    while (!skipped_hist_.empty() && *skipped_hist_.begin() < end - d_.w2_stride) skipped_hist_.erase(skipped_hist_.begin());
  }



  // Reads and resamples every signal (the checks a run must pass before it starts).
  std::vector<Signal> compute_signals() const {
    std::vector<Signal> out;
    for (const auto& sig : d_.signals) {
      auto table = correlate::read_series_table(sig.file);
      auto values = table.column(sig.value_column);
      std::vector<double> v;
      if (sig.time_column.empty()) {
        for (std::int64_t k : p_.frames) {
          if (k >= static_cast<std::int64_t>(values.size()))
            throw io::InputError::at(sig.file, "signal '" + sig.name + "' has " +
                                                   std::to_string(values.size()) +
                                                   " rows but frame " + std::to_string(k) +
                                                   " is selected (one row per frame expected)");
          v.push_back(values[static_cast<std::size_t>(k)]);
        }
      } else {
        auto t = table.column(sig.time_column);
        // Frame times that miss the signal's ends by rounding only (k / rate written
        // as k * (1 / rate)) are put on them; anything further out is refused.
        std::vector<double> at = p_.times;
        if (!t.empty()) {
          const double eps = 1e-9 * (std::abs(t.front()) + std::abs(t.back()) + (t.back() - t.front()));
          for (double& x : at) {
            if (x < t.front() && x >= t.front() - eps) x = t.front();
            if (x > t.back() && x <= t.back() + eps) x = t.back();
          }
        }
        // The resampler's messages name no file ("source: times not strictly increasing
        // at sample 3", issue 14.6): said here with the signal's file and column.
        auto r = [&] {
          try {
            return correlate::resample(t, values, at);
          } catch (const io::InputError& e) {
            std::string what = e.what();
            if (what.rfind("source: ", 0) == 0) what.erase(0, 8);
            throw io::InputError::at(sig.file, "signal '" + sig.name + "', time column '" + sig.time_column + "': " + what);
          }
        }();
        if (r.overlap.dropped_before || r.overlap.dropped_after)
          throw io::InputError::at(
              sig.file, "signal '" + sig.name + "' covers t = " + io::format_number(t.front()) +
                            ".." + io::format_number(t.back()) + " s but the selected frames span " +
                            io::format_number(p_.times.front()) + ".." +
                            io::format_number(p_.times.back()) + " s (no extrapolation)");
        v = r.v;
      }
      Signal g;
      if (!table.units.empty()) g.units = table.units[table.index_of(sig.value_column)];
      g.name = sig.name;
      g.file = sig.file;
      g.column = sig.value_column;
      g.time_column = sig.time_column;
      g.values = std::move(v);
      const auto bytes = read_bytes(sig.file);
      g.crc = crc_of(bytes);
      g.bytes = static_cast<std::int64_t>(bytes.size());
      out.push_back(std::move(g));
    }
    return out;
  }

  // rescale = "global": the range over every selected frame, before the first is computed.
  std::pair<std::int64_t, std::int64_t> global_range() {
    std::vector<imaging::Range> ranges(p_.frames.size());
    std::vector<std::exception_ptr> errors(p_.frames.size());
    parallel_for(p_.frames.size(), threads_, [&](std::size_t j) {
      try {
        auto img = imaging::read_grey_image(file_of(static_cast<std::int64_t>(j)), computer_.mix());
        ranges[j] = imaging::thresholded_range(img, computer_.preprocess());
      } catch (...) {
        errors[j] = std::current_exception();
      }
    });
    imaging::Range all;
    for (std::size_t j = 0; j < ranges.size(); ++j) {
      if (errors[j] && !(skip_bad_ && is_bad_frame(errors[j]))) std::rethrow_exception(errors[j]);
      if (!errors[j]) all.merge(ranges[j]);  // frames.skip_bad: a bad frame is skipped when computed
    }
    return {all.lo, all.hi};
  }

  // What an existing store at the store path is to this run. With a journal beside it: the
  // same run's complete result (a stop between the rename and the journal's removal), or
  // nothing (the journal's run replaces it when it completes). Without one: the same run,
  // the same frames under another analysis (reanalyse: no frame is recomputed), or
  // another run (refused unless --restart).
  Existing existing_store(bool have_journal) {
    Store old(d_.store, Store::Mode::read);
    const bool complete = old.has_attr("/", "complete") && old.attr_int("/", "complete") == 1;
    if (have_journal) {
      const bool same = complete && old.has_attr("/", "format") && old.attr_string("/", "format") == kStoreFormat &&
                        old.attr_string("/", "forcescape_version") == version_text() &&
                        old.exists("/run/description") && old.read_string("/run/description") == d_.text &&
                        frames_done(old) == p_.work_frames();
      return same ? Existing::same : Existing::none;
    }
    if (!complete) refuse("an unfinished store without its journal (written by an earlier forcescape)");
    return verify_complete(old) ? Existing::same : Existing::reanalyse;
  }

  // Only the analysis changed: a new store from the old one's frames (read back, never
  // recomputed), the new description's signals and analysis, swapped in when complete.
  // The old store stays until then, so a stop here loses nothing.
  RunSummary reanalyse(Clock::time_point start) {
    io::log_info(d_.store + ": only the analysis changed; its " + std::to_string(p_.work_frames()) +
                 " frames are reused, the analysis is computed again");
    signals_ = compute_signals();
    const std::string ppath = partial_path(d_.store);
    RunSummary sum;
    sum.threads = threads_;
    sum.frames_total = sum.frames_resumed = p_.work_frames();
    {
      Store old(d_.store, Store::Mode::read);
      journal::Header h = fresh_header_inputs();
      if (p_.global_range_pass)
        h.global_range = std::pair{old.attr_int("/run", "global_lo"), old.attr_int("/run", "global_hi")};
      else if (p_.global_range)
        h.global_range = *p_.global_range;
      fs::remove(ppath);
      std::optional<Store> store;
      store.emplace(writer_.create(ppath, h, signals_));
      const auto skipped = writer_.skipped_frames(old);
      for (std::int64_t j0 = 0; j0 < p_.work_frames(); j0 += d_.chunk) {
        const std::int64_t n = std::min<std::int64_t>(d_.chunk, p_.work_frames() - j0);
        writer_.to_store(*store, writer_.load_chunk(old, j0, n, skipped));
      }
      writer_.flush(*store, true);
      sum.frames_skipped = writer_.frames_skipped();
      AnalysisWatch watch(o_.stop, d_.store, p_.work_frames(), d_.store);
      old.close();  // before the rename replaces it
      auto t = Clock::now();
      analyse_and_swap_in(store);
      sum.stage.analysis = seconds_since(t);
    }
    sum.complete = true;
    return with_report(sum, start);
  }

  // The analysis into the finished STORE.partial, then complete = 1, closed (checked),
  // synced and renamed to STORE, the folder synced: STORE exists only complete.
  void analyse_and_swap_in(std::optional<Store>& store, bool tracks_finished = false) {
    const std::string ppath = partial_path(d_.store);
    if (!tracks_finished) writer_.finish_tracks(*store);
    run_analysis(*store, d_, p_, threads_, o_.progress);
    journal::crash_point("store: analysis written");
    store->set_attr("/", "complete", std::int64_t{1});
    store->flush();
    store->close();
    store.reset();
    journal::crash_point("store: closed");
    journal::sync_path(ppath, false);
    journal::crash_point("store: synced");
    fs::rename(ppath, d_.store);
    const fs::path sp(d_.store);
    journal::sync_path(sp.has_parent_path() ? sp.parent_path().string() : ".", true);
    journal::crash_point("store: renamed");
  }

  RunSummary with_report(RunSummary sum, Clock::time_point start) {
    if (!d_.report.empty() && stopping()) {  // the store is complete; the report is left for the next run
      sum.interrupted = true;
    } else if (!d_.report.empty()) {
      Store s(d_.store, Store::Mode::read);
      const auto t = Clock::now();
      write_report(s, d_.report);
      sum.stage.report = seconds_since(t);
    }
    sum.seconds = seconds_since(start);
    return sum;
  }


  // A complete store of this run (true), or of the same frames under another analysis
  // (false: its frames are checked by name and size only, and its signals not at all, so
  // a second look at a long run takes seconds); anything else is refused.
  bool verify_complete(const Store& s) {
    if (!s.has_attr("/", "format") || s.attr_string("/", "format") != kStoreFormat)
      refuse("not a forcescape store");
    if (s.attr_string("/", "forcescape_version") != version_text())
      refuse("written by forcescape " + s.attr_string("/", "forcescape_version") + ", this is " +
             version_text());
    if (!s.exists("/run/description")) refuse("the store has no run description");
    const std::string text = s.read_string("/run/description");
    if (text != d_.text && frame_fingerprint(text) != frame_fingerprint(d_.text))
      refuse("the store was written from a different run description (its frames differ, not only the analysis)");
    const bool same = text == d_.text;
    if (s.attr_int("/frames", "frames_total") != p_.work_frames())
      refuse("the store has " + std::to_string(s.attr_int("/frames", "frames_total")) +
             " frames selected, the inputs now give " + std::to_string(p_.work_frames()));
    if (!same) return quick_check_frames(s);
    for (const auto& sig : d_.signals) {
      const std::string in = "/inputs/signals/" + sig.name;
      if (!s.exists(in)) refuse("signal '" + sig.name + "' is not in the store");
      if (s.attr_int(in, "crc32") != static_cast<std::int64_t>(file_crc32(sig.file)))
        refuse("signal file " + sig.file + " changed since the store was written (crc32 differs)");
    }
    const std::int64_t done = frames_done(s);
    if (done != p_.work_frames()) refuse("the store holds " + std::to_string(done) + " of " +
                                         std::to_string(p_.work_frames()) + " frames");
    if (d_.dem) {
      for (const auto& [key, file] : dem_inputs()) {
        const std::string g = "/inputs/dem/" + key;
        if (!s.exists(g) || s.attr_int(g, "crc32") != static_cast<std::int64_t>(file_crc32(file)))
          refuse("dump file " + file + " changed since the store was written (crc32 differs)");
      }
      return true;
    }
    // Stored frames must be the same files with the same bytes.
    auto files = s.read_strings("/frames/file");
    auto crcs = s.read<std::uint32_t>("/frames/crc32");
    const auto skipped = s.exists("/frames/skipped") ? s.read<std::uint8_t>("/frames/skipped") : std::vector<std::uint8_t>{};
    if (static_cast<std::int64_t>(files.size()) < done || static_cast<std::int64_t>(crcs.size()) < done)
      refuse("the store is damaged: fewer frame records than frames_done");
    std::vector<std::string> mismatch(static_cast<std::size_t>(done));
    parallel_for(static_cast<std::size_t>(done), threads_, [&](std::size_t j) {
      const std::string f = file_of(static_cast<std::int64_t>(j));
      if (fs::path(f).filename() != fs::path(files[j]).filename())
        mismatch[j] = "stored frame " + std::to_string(j) + " is " + files[j] + ", the input now has " + f;
      else if (frame_crc32(f, skipped.size() > j && skipped[j] != 0) != crcs[j])
        mismatch[j] = "frame file " + f + " changed since it was stored (crc32 differs)";
    });
    for (const auto& m : mismatch)
      if (!m.empty()) refuse(m);
    return true;
  }

  // The frames of a store to reanalyse: the same files (names) of the same sizes, the same
  // dump files by size; nothing is re-read.
  bool quick_check_frames(const Store& s) {
    if (frames_done(s) != p_.work_frames()) refuse("the store does not hold every frame");
    if (d_.dem) {
      for (const auto& [key, file] : dem_inputs()) {
        const std::string g = "/inputs/dem/" + key;
        if (!s.exists(g) || s.attr_int(g, "bytes") != static_cast<std::int64_t>(fs::file_size(file)))
          refuse("dump file " + file + " changed since the store was written (its size differs)");
      }
      return false;
    }
    const auto files = s.read_strings("/frames/file");
    const auto bytes = s.read<std::int64_t>("/frames/bytes");
    for (std::int64_t j = 0; j < p_.work_frames(); ++j) {
      const auto k = static_cast<std::size_t>(j);
      const std::string f = file_of(j);
      if (k >= files.size() || fs::path(f).filename() != fs::path(files[k]).filename())
        refuse("stored frame " + std::to_string(j) + " is not " + f);
      std::error_code ec;
      if (k >= bytes.size() || static_cast<std::int64_t>(fs::file_size(f, ec)) != bytes[k])
        refuse("frame file " + f + " changed since it was stored (its size differs)");
    }
    return false;
  }

  // frames.skip_bad (series images --skip-bad): a bad frame is a frame the input cannot
  // give (unreadable, undecodable, a preprocessing the frame cannot take, another size);
  // the memory budget, running out of memory and a stop are not, and still end the run.
  static bool is_bad_frame(const std::exception_ptr& e) {
    try {
      std::rethrow_exception(e);
    } catch (const io::BudgetError&) {
      return false;
    } catch (const io::InputError&) {
      return true;
    } catch (...) {
      return false;
    }
  }
  static std::string error_line(const std::exception_ptr& e) {
    try {
      std::rethrow_exception(e);
    } catch (const std::exception& x) {
      return x.what();
    } catch (...) {
      return "unknown error";
    }
  }
  // The frame keeps its row: no points, NaN measures, no distances (the W2 pass leaves them
  // NaN), and the reason, said now and stored in /skipped.
  // warn: false for an MPI edge frame (the block that journals it says so).
  void skip_frame(std::int64_t j, FrameWork& w, std::string why, bool warn = true) {
    if (why.size() > kSkippedReasonBytes) why = why.substr(0, kSkippedReasonBytes - 3) + "...";
    if (warn)
      io::log_warn(why + " (frame " + std::to_string(p_.frames[static_cast<std::size_t>(j)]) +
                   " skipped: frames.skip_bad)");
    const std::uint32_t crc = w.crc;
    const std::int64_t bytes = w.bytes;
    w = FrameWork{};
    w.crc = crc, w.bytes = bytes;  // the file as it was read (0, 0: unreadable)
    w.measures.assign(measure_names_.size(), std::numeric_limits<double>::quiet_NaN());
    w.bad_reason = std::move(why);
  }
  void skip_bad_frames(std::int64_t j0, std::vector<FrameWork>& work, bool warn = true) {
    for (std::size_t i = 0; i < work.size(); ++i)
      if (work[i].error && is_bad_frame(work[i].error))
        skip_frame(j0 + static_cast<std::int64_t>(i), work[i], error_line(work[i].error), warn);
  }
  // Frames 0..n-1 of `work` (frames j0..) against the run's frame size, the first computed
  // frame's: one of another size is skipped with frames.skip_bad, else it gets the error
  // and is the first frame not kept. Returns how many frames are kept.
  std::int64_t check_frame_sizes(std::int64_t j0, std::vector<FrameWork>& work, std::int64_t n, bool warn = true) {
    for (std::int64_t i = 0; i < n; ++i) {
      auto& w = work[static_cast<std::size_t>(i)];
      if (!w.bad_reason.empty()) continue;
      if (frame_w_ < 0) {
        frame_w_ = w.width;
        frame_h_ = w.height;
      }
      if (w.width == frame_w_ && w.height == frame_h_) continue;
      const auto j = static_cast<std::size_t>(j0 + i);
      const io::InputError e = io::InputError::at(
          file_of(j0 + i), "frame " + std::to_string(p_.frames[j]) + " is " + std::to_string(w.width) +
                               "x" + std::to_string(w.height) + ", earlier frames are " +
                               std::to_string(frame_w_) + "x" + std::to_string(frame_h_) +
                               "; preprocess.common_crop = true crops every frame to the smallest width and height");
      if (skip_bad_) {
        skip_frame(j0 + i, w, e.what(), warn);
        continue;
      }
      w.error = std::make_exception_ptr(e);
      return i;
    }
    return n;
  }
  // A frame file's CRC-32 as the journal has it: a skipped frame that could not be read at
  // all has 0 (so it matches while it stays unreadable).
  static std::uint32_t frame_crc32(const std::string& f, bool skipped) {
    if (!skipped) return file_crc32(f);
    try {
      return file_crc32(f);
    } catch (const io::InputError&) {
      return 0;
    }
  }


  // dem input: the dump pair is a stream, read in order on this thread; frames outside
  // the selection (or already stored, on resume) are read past, never computed.
  void read_networks(std::int64_t j0, std::vector<FrameWork>& work) {
    for (std::size_t i = 0; i < work.size(); ++i) {
      auto& w = work[i];
      if (stopping()) {
        for (std::size_t k = i; k < work.size(); ++k) work[k].skipped = true;
        return;
      }
      try {
        const std::int64_t want = p_.frames[static_cast<std::size_t>(j0) + i];
        double t = thread_cpu_seconds();
        while (seq_next_ <= want) {
          if (!reader_->next(net_))
            throw io::InputError::at(d_.dem->atoms, "the input ends at frame " + std::to_string(seq_next_) +
                                                        ", frame " + std::to_string(want) + " was expected");
          // Resumed: the frame before the first one computed is read again, for the
          // dynamic measures against it and for its contacts (change maps).
          const bool previous_of_resume =
              i == 0 && j0 > 0 && seq_next_ == p_.frames[static_cast<std::size_t>(j0) - 1];
          if (previous_of_resume && d_.dynamic && prev_net_frame_ != j0 - 1) {
            prev_net_ = net_;
            prev_net_frame_ = j0 - 1;
          }
          if (previous_of_resume && d_.change_maps && prev_graph_frame_ != j0 - 1) {
            dem::graph_view(net_, gv_, prev_graph_);
            prev_graph_frame_ = j0 - 1;
          }
          ++seq_next_;
        }
        w.t.read += cpu_since(t);
        w.timestep = net_.timestep;
        dem::graph_view(net_, gv_, w.graph);
        if (!classical_->empty()) {
          // Dynamic measures against the previous frame of the selection (the convention
          // of the w2 series; NaN on the first frame): `measures` gives row t against
          // t + 1, so a run's frame j holds what `measures` writes at frame j - 1.
          const std::int64_t j = j0 + static_cast<std::int64_t>(i);
          if (d_.dynamic && j > 0 && prev_net_frame_ != j - 1)
            throw std::logic_error("dynamic measures: the previous frame is not at hand");
          classical_->compute(net_, d_.dynamic && j > 0 ? &prev_net_ : nullptr, w.classical);
          if (d_.dynamic) {
            prev_net_ = net_;
            prev_net_frame_ = j;
          }
        }
        w.t.preprocess += cpu_since(t);
      } catch (...) {
        w.error = std::current_exception();
        for (std::size_t k = i + 1; k < work.size(); ++k)  // the stream cannot go on
          work[k].error = w.error;
        return;
      }
    }
  }


  // One chunk of frames [j0, j0 + n): computed on the threads, their distances to earlier
  // frames, then journaled and handed to the store. s: the HDF5 file the frames go to, or
  // null (an MPI rank's compute phase: the journal only). Returns how many frames were
  // kept: all, or those before the first that failed (its error is rethrown after the
  // others are journaled) or that a stop left uncomputed.
  std::int64_t process_chunk(Store* s, journal::Writer& jw, std::int64_t j0, std::int64_t n,
                             std::optional<io::Progress>& progress, StageSeconds& stage) {
    std::vector<FrameWork> work(static_cast<std::size_t>(n));
    compute_frames(j0, work);
    const std::int64_t good = good_prefix(j0, work);
    if (!p_.w2_dims.empty()) compute_distances(j0, work, good);
    if (d_.dem && d_.change_maps) {  // the last good frame's contacts for the next chunk's first map
      if (good > 0) {
        prev_graph_ = std::move(work[static_cast<std::size_t>(good - 1)].graph);
        prev_graph_frame_ = j0 + good - 1;
      }
      for (auto& w : work) w.graph = {};
    }
    auto t = Clock::now();
    std::vector<FrameWork> kept(std::make_move_iterator(work.begin()),
                                std::make_move_iterator(work.begin() + good));
    std::vector<const journal::FrameResult*> rec;
    for (auto& w : kept) {
      drop_unstored_dims(w.diagram);
      rec.push_back(&w);
    }
    jw.append(j0, rec);  // on disk from here on
    for (std::int64_t i = 0; i < good; ++i) {
      const auto& w = kept[static_cast<std::size_t>(i)].t;
      stage.read += w.read;
      stage.decode += w.decode;
      stage.preprocess += w.preprocess;
      stage.persistence += w.persistence;
      stage.distance += w.distance;
    }
    keep_history(j0, kept);
    done_ = j0 + good;
    if (s) writer_.to_store(*s, std::move(kept));
    stage.store += seconds_since(t);
    if (progress) progress->tick(good);
    if (good < n && work[static_cast<std::size_t>(good)].error)
      std::rethrow_exception(work[static_cast<std::size_t>(good)].error);
    return good;
  }

  // Each frame of `work` (frames j0, ...) on the threads (DEM contacts are read first, in
  // order); a frame's error is kept in its work item. With honour_stop, a stop leaves the
  // frames not yet started uncomputed (honoured frame by frame, not chunk by chunk); the
  // reader's own stop leaves the frames it did not read uncomputed either way.
  void compute_frames(std::int64_t j0, std::vector<FrameWork>& work, bool honour_stop = true) {
    if (d_.dem) read_networks(j0, work);
    parallel_for(work.size(), threads_, [&](std::size_t i) {
      if (work[i].error || work[i].skipped) return;
      if (honour_stop && stopping()) {
        work[i].skipped = true;
        return;
      }
      try {
        if (d_.dem)
          computer_.network(work[i]);
        else
          computer_.image(j0 + static_cast<std::int64_t>(i), work[i]);
      } catch (...) {
        work[i].error = std::current_exception();
      }
    });
  }

  // The frames kept: under frames.skip_bad a bad frame becomes a skipped row first; then
  // every frame before the first failed (or uncomputed) one, and before the first whose
  // size differs from the run's.
  std::int64_t good_prefix(std::int64_t j0, std::vector<FrameWork>& work) {
    if (skip_bad_) skip_bad_frames(j0, work);
    const auto n = static_cast<std::int64_t>(work.size());
    std::int64_t good = n;
    for (std::int64_t i = 0; i < n; ++i) {
      const auto& w = work[static_cast<std::size_t>(i)];
      if (w.error || w.skipped) {
        good = i;
        break;
      }
    }
    if (!d_.dem) good = check_frame_sizes(j0, work, good);
    return good;
  }

  // Distances of the kept frames to earlier ones (this chunk's or the history's), with
  // their tracks and change maps; a frame without an earlier one gets NaN, every point a
  // new track and an empty map. No distance to or from a skipped frame (frames.skip_bad):
  // the frame after one starts afresh, as frame 0 does.
  void compute_distances(std::int64_t j0, std::vector<FrameWork>& work, std::int64_t good) {
    const std::size_t nd = p_.w2_dims.size();
    std::vector<std::pair<std::int64_t, std::size_t>> tasks;
    for (std::int64_t i = 0; i < good; ++i) {
      auto& w = work[static_cast<std::size_t>(i)];
      w.w2.assign(nd, std::numeric_limits<double>::quiet_NaN());
      if (d_.tracks) {  // no earlier frame: every point starts a track
        w.previous.clear();
        for (int dim : p_.w2_dims) w.previous.emplace_back(w.diagram.count(dim), -1);
      }
      if (d_.change_maps) {  // no earlier frame: an empty map, a raster of NaN
        const std::int64_t nx = (w.width + d_.change_block - 1) / d_.change_block;
        const std::int64_t ny = (w.height + d_.change_block - 1) / d_.change_block;
        w.changes.assign(nd, {});
        for (auto& c : w.changes) {
          c.nx = nx;
          c.ny = ny;
          c.raster.assign(static_cast<std::size_t>(nx * ny), std::numeric_limits<double>::quiet_NaN());
        }
      }
      const std::int64_t prev = j0 + i - d_.w2_stride;
      const bool prev_skipped = prev >= j0 ? !work[static_cast<std::size_t>(prev - j0)].bad_reason.empty()
                                           : skipped_hist_.contains(prev);
      if (prev >= 0 && w.bad_reason.empty() && !prev_skipped)
        for (std::size_t k = 0; k < nd; ++k) tasks.emplace_back(i, k);
    }
    parallel_for(tasks.size(), threads_, [&](std::size_t t) {
      const auto [i, k] = tasks[t];
      const std::int64_t prev = j0 + i - d_.w2_stride;
      const topology::Diagram& b = prev >= j0 ? work[static_cast<std::size_t>(prev - j0)].diagram : history_.at(prev);
      auto start = thread_cpu_seconds();
      auto& w = work[static_cast<std::size_t>(i)];
      const topology::WeightedGraph* ga = nullptr;
      if (d_.dem && d_.change_maps) {
        if (prev >= j0) {
          ga = &work[static_cast<std::size_t>(prev - j0)].graph;
        } else {
          if (prev_graph_frame_ != prev) throw std::logic_error("change map: the earlier frame's contacts are not at hand");
          ga = &prev_graph_;
        }
      }
      computer_.distance(b, w, k, ga);
      w.t.distance += cpu_since(start);
    });
  }

  const RunDescription& d_;
  const Plan& p_;
  const RunOptions& o_;
  std::vector<std::string> measure_names_;
  int threads_ = 1;
  StoreWriter writer_;      // the HDF5 store's rows, in frame order (run_store.hpp)
  FrameComputer computer_;  // one frame's persistence, measures and distances (run_compute.hpp)
  std::int64_t done_ = 0;
  std::int64_t frame_w_ = -1, frame_h_ = -1;
  std::map<std::int64_t, topology::Diagram> history_;
  std::set<std::int64_t> skipped_hist_;  // frames.skip_bad: the frames of history_ that were skipped
  bool skip_bad_ = false;                // frames.skip_bad
  topology::WeightedGraph prev_graph_;        // DEM change maps: the contacts of frame prev_graph_frame_
  std::int64_t prev_graph_frame_ = -1;
  dem::ContactNetwork prev_net_;              // dynamic measures: frame prev_net_frame_ as read
  std::int64_t prev_net_frame_ = -1;
  std::vector<Signal> signals_;
  // MPI: the first frame of each block and the end (block_starts()); the journal header of
  // this run's inputs, made once per rank when a block journal is new.
  std::vector<std::int64_t> blocks_;
  std::optional<journal::Header> fresh_;
  // dem input
  std::optional<dem::FrameSource> reader_;
  std::int64_t seq_next_ = 0;  // sequence index of the next frame the reader returns
  dem::ContactNetwork net_;
  dem::GraphViewOptions gv_;
  std::optional<ClassicalMeasures> classical_;  // dem input: classical_series(), set up once
};

}  // namespace

std::uint32_t file_crc32(const std::string& path) { return crc_of(read_bytes(path)); }

std::string run_detail::version_text() {
  return std::string(forcescape::version) + " (commit " + forcescape::commit + ")";
}

RunSummary execute_run(const RunDescription& d, const Plan& p, const RunOptions& opt) {
  Runner r(d, p, opt);
  return r.run();
}

}  // namespace forcescape::pipeline
