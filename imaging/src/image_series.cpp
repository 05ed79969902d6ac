// The streamed, threaded per-frame series (image_series.hpp). One pool of workers takes
// two kinds of job: "fetch frame i" (decode, preprocess, persistence, measures) and
// "W2 of two consecutive good frames". The calling thread resolves finished frames in
// order (size check, which frame is the previous good one, W2 job), then emits rows in
// order. At most `window_` frames are fetched but not yet emitted. Every frame's complex
// is checked against the memory budget (io/budget.hpp) before it is built. Previews are
// handed to one writer thread (a queue of at most kPreviewQueue images), so that a
// worker never waits for their encoding and fsync (the last frame is a preview frame,
// and was on the run's critical path); they are PNGs from forcescape's own encoder
// (png_encode.hpp), so that a series of PNG frames never loads the OpenCV codecs plugin: loading it and cv::imencode cost ~0.2 s of CPU, a quarter of a
// 40-frame 1 MP series. A cancellation (common::Cancelled, polled once per frame here and
// inside the engine) and a budget refusal are not bad frames: they stop the run, with
// --skip-bad too, and reach the caller as they were thrown.
#include "forcescape/imaging/image_series.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <exception>
#include <filesystem>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <ostream>
#include <set>
#include <stdexcept>
#include <system_error>

#include <sys/resource.h>
#include <time.h>

#include <opencv2/core.hpp>

#include "forcescape/common/cancel.hpp"
#include "forcescape/imaging/apparatus.hpp"
#include "forcescape/imaging/image_measures.hpp"
#include "forcescape/imaging/png_encode.hpp"
#include "forcescape/common/out_of_memory.hpp"
#include "forcescape/common/parallel.hpp"
#include "forcescape/io/budget.hpp"
#include "forcescape/io/diagram_csv.hpp"
#include "forcescape/io/error.hpp"
#include "forcescape/io/log.hpp"
#include "forcescape/io/output_file.hpp"
#include "forcescape/topology/measures.hpp"
#include "forcescape/topology/wasserstein.hpp"

namespace forcescape::imaging {

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// Stage times are this thread's CPU time, so they say where the work goes even when
// other processes share the cores (wall time is reported separately).
double thread_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

double process_cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

// A preview PNG through the one encoder (png_encode.hpp: filter Up, deflate level 1)
// and io::OutputFile, as write_png writes; no codecs plugin. Encoded once for every path
// (raw frames: the processed frame is the frame as read).
void write_preview(const std::vector<std::string>& paths, const GreyImage& img) {
  if (paths.empty()) return;
  if ((img.bits == 8 || img.bits == 16) && !img.empty() &&
      (img.bits == 8 ? img.u8.size() : img.u16.size()) == static_cast<std::size_t>(img.size())) {
    const std::string png = img.bits == 8 ? encode_png(img.u8, img.width, img.height)
                                          : encode_png16(img.u16, img.width, img.height);
    for (const std::string& p : paths) {
      io::OutputFile f(p);
      f.write(png);
      f.commit();
    }
    return;
  }
  for (const std::string& p : paths) write_png(p, img);
}

constexpr std::int64_t kNoEnd = std::numeric_limits<std::int64_t>::max();
constexpr std::size_t kPreviewQueue = 4;  // images waiting for the preview writer

std::string frame_error(const FrameSource& src, std::int64_t i, const std::string& what) {
  return src.path(i) + ": frame " + std::to_string(i) + ": " + what;
}

// Keeps OpenCV's own thread pool out of the way while our pool runs (so "1 thread" means
// one core) and restores it afterwards.
class OpenCvThreadsGuard {
 public:
  OpenCvThreadsGuard() : saved_(cv::getNumThreads()) { cv::setNumThreads(1); }
  ~OpenCvThreadsGuard() { cv::setNumThreads(saved_); }
  OpenCvThreadsGuard(const OpenCvThreadsGuard&) = delete;
  OpenCvThreadsGuard& operator=(const OpenCvThreadsGuard&) = delete;

 private:
  int saved_;
};

int resolve_threads(int t) { return static_cast<int>(common::thread_count(t)); }

// What a frame's failure says: an OutOfMemory says what it was building.
std::string error_text(const std::exception& e) {
  if (dynamic_cast<const std::bad_alloc*>(&e) && !dynamic_cast<const common::OutOfMemory*>(&e))
    return "out of memory";
  return e.what();
}

std::set<std::int64_t> preview_indices(std::int64_t n, int count) {
  std::set<std::int64_t> out;
  if (count <= 0) return out;
  if (n < 0) {  // unknown length: the first frames
    for (int k = 0; k < count; ++k) out.insert(k);
    return out;
  }
  if (n == 0) return out;
  if (count == 1 || n == 1) return {0};
  for (int k = 0; k < count; ++k)
    out.insert(static_cast<std::int64_t>(std::llround(static_cast<double>(k) *
                                                      static_cast<double>(n - 1) /
                                                      static_cast<double>(count - 1))));
  return out;
}

// Everything one frame produces.
struct FrameWork {
  FrameRow row;
  std::int64_t frame_w = 0, frame_h = 0;  // the frame as read (the size refusal names it)
  std::shared_ptr<const topology::Diagram> diagram;  // kept only for W2
  StageTimes t;
};

class Runner {
 public:
  Runner(FrameSource& src, const ImageSeriesOptions& opt,
         const std::function<void(const FrameRow&)>& sink)
      : src_(src), opt_(opt), sink_(sink) {}

  SeriesSummary run();

 private:
  struct Slot {
    enum class State { pending, done, bad } state = State::pending;
    FrameRow row;
    std::int64_t frame_w = 0, frame_h = 0;
    std::shared_ptr<const topology::Diagram> diagram;
    std::string error;
    std::exception_ptr fatal;  // rethrown even with skip_bad (budget refusal, cancellation)
    bool w2_pending = false;
  };
  struct PreviewJob {
    std::vector<std::string> paths;  // the same image under each name
    GreyImage img;
  };
  struct PairJob {
    std::int64_t target;
    std::shared_ptr<const topology::Diagram> a, b;
  };

  void global_range_pass();
  void common_crop_pass();
  std::int64_t crop_cut_ = 0;  // frames the common crop made smaller
  // The outline of run(), in order.
  void check_options() const;
  void plan_frames(SeriesSummary& sum);
  void first_passes(SeriesSummary& sum);
  void start_preview_writer();
  void start_workers(unsigned threads);
  void emit_frames(SeriesSummary& sum, std::optional<io::Progress>& progress);
  void finish_run(SeriesSummary& sum, std::optional<io::Progress>& progress);
  // The main loop's steps, under mu_: finished frames resolved in order (the size check,
  // the W2 pair to the previous good frame), resolved frames emitted in order.
  struct ResolveState {
    std::shared_ptr<const topology::Diagram> prev_good;
    std::int64_t first_w = -1, first_h = -1, first_fw = -1, first_fh = -1;
    std::int64_t first_good = -1;
  };
  void resolve_finished(ResolveState& rs);
  void check_frame_size(Slot& s, ResolveState& rs);
  void emit_resolved(std::unique_lock<std::mutex>& lk, SeriesSummary& sum, std::optional<io::Progress>& progress);
  // A worker: waits for work, computes a W2 pair or fetches and computes the next frame.
  void worker();
  void run_pair(std::unique_lock<std::mutex>& lk);
  void fetch_frame(std::unique_lock<std::mutex>& lk);
  FrameWork process(std::int64_t i, const GreyImage& img);
  void queue_frame_previews(std::int64_t i, const GreyImage& img, const GreyImage& processed, const FloatImage& g2);
  void check_frame_budget(std::int64_t i, const GreyImage& processed, const FloatImage& g2) const;
  topology::Diagram frame_diagram(const GreyImage& processed, const FloatImage& g2, const PreprocessInfo& info,
                                  FrameRow& row) const;
  void stop_workers();
  void stop_and_join();
  void queue_preview(std::vector<std::string> paths, GreyImage img);
  void preview_writer();
  void finish_previews();
  bool fetchable() const {
    return next_fetch_ < end_ && next_fetch_ < next_emit_ + window_ &&
           (src_.random_access() || !reader_busy_);
  }

  FrameSource& src_;
  ImageSeriesOptions opt_;
  const std::function<void(const FrameRow&)>& sink_;
  std::set<std::int64_t> previews_;

  std::mutex mu_;
  std::condition_variable work_cv_, main_cv_;
  std::map<std::int64_t, Slot> slots_;
  std::vector<PairJob> pairs_;
  std::int64_t next_fetch_ = 0, end_ = kNoEnd, next_resolve_ = 0, next_emit_ = 0;
  std::int64_t window_ = 4;
  bool reader_busy_ = false, stop_ = false;
  std::uint64_t budget_ = 0;  // io::memory_budget(), read once per run
  // Bumped (under mu_) by every worker event; the main loop waits for it to change, so an
  // event that happens while it is writing a row (mu_ released) is never missed.
  std::uint64_t events_ = 0;
  StageTimes stage_;
  // Set (under mu_) when an exception escaped a worker's own handling (out of memory in
  // the bookkeeping): the main loop stops and workers_.join() rethrows it.
  bool worker_failed_ = false;
  common::ThreadGroup workers_;

  // The preview writer (started only when there are previews).
  std::mutex pmu_;
  std::condition_variable pcv_;
  std::deque<PreviewJob> pq_;
  bool previews_done_ = false, preview_thread_ = false;
  double preview_cpu_ = 0;  // the writer's CPU time, under pmu_
  common::ThreadGroup preview_group_;
};

void Runner::queue_preview(std::vector<std::string> paths, GreyImage img) {
  if (!preview_thread_) {  // no writer thread could be started: write it here
    const double t0 = thread_cpu_seconds();
    try {
      write_preview(paths, img);
    } catch (const std::exception& e) {
      io::log_warn(std::string("preview not written: ") + e.what());
    }
    std::lock_guard<std::mutex> lk(pmu_);
    preview_cpu_ += thread_cpu_seconds() - t0;
    return;
  }
  std::unique_lock<std::mutex> lk(pmu_);
  pcv_.wait(lk, [&] { return pq_.size() < kPreviewQueue; });
  pq_.push_back({std::move(paths), std::move(img)});
  lk.unlock();
  pcv_.notify_all();
}

void Runner::preview_writer() {
  std::unique_lock<std::mutex> lk(pmu_);
  for (;;) {
    pcv_.wait(lk, [&] { return previews_done_ || !pq_.empty(); });
    if (pq_.empty()) return;  // done, and every queued preview written
    PreviewJob job = std::move(pq_.front());
    pq_.pop_front();
    lk.unlock();
    pcv_.notify_all();  // room for a waiting worker
    const double t0 = thread_cpu_seconds();
    // Nothing may end this thread early: a worker waiting for room in the queue would
    // wait for ever. A preview that fails is a warning (and if even that fails, nothing).
    try {
      write_preview(job.paths, job.img);
    } catch (const std::exception& e) {
      try {
        io::log_warn(std::string("preview not written: ") + e.what());
      } catch (...) {
      }
    } catch (...) {
    }
    job.img = GreyImage{};
    const double dt = thread_cpu_seconds() - t0;
    lk.lock();
    preview_cpu_ += dt;
  }
}

// Writes what is queued and joins the writer (after the workers, who queue).
void Runner::finish_previews() {
  {
    std::lock_guard<std::mutex> lk(pmu_);
    previews_done_ = true;
  }
  pcv_.notify_all();
  preview_group_.join();
}

void Runner::stop_workers() {
  {
    std::lock_guard<std::mutex> lk(mu_);
    stop_ = true;
  }
  work_cv_.notify_all();
}

// Joins the workers and rethrows the exception of the lowest one that failed.
void Runner::stop_and_join() {
  stop_workers();
  workers_.join();
}

// Preprocessing (and the image measures of the frame as read), previews, the budget, the
// diagram and its per-dim numbers.
FrameWork Runner::process(std::int64_t i, const GreyImage& img) {
  FrameWork w;
  w.row.frame = i;
  w.row.file = src_.name(i);
  w.frame_w = img.width, w.frame_h = img.height;
  double t0 = thread_cpu_seconds();
  PreprocessInfo info;
  const bool masked = opt_.pre.masked();
  GreyImage processed = preprocess(img, opt_.pre, masked ? &info : nullptr);
  FloatImage g2;
  if (opt_.gradient_squared) g2 = gradient_squared(processed);
  // The frame as read (image_measures.hpp), timed with the preprocessing as the run does.
  if (opt_.image_measures) w.row.image = image_measures(img, opt_.pre, opt_.slabs, opt_.slab_axis);
  w.t.preprocess = thread_cpu_seconds() - t0;

  if (previews_.count(i)) {  // copies for the writer thread (the frame goes on here)
    const double tp = thread_cpu_seconds();
    queue_frame_previews(i, img, processed, g2);
    w.t.previews = thread_cpu_seconds() - tp;
  }
  check_frame_budget(i, processed, g2);

  t0 = thread_cpu_seconds();
  topology::Diagram d = frame_diagram(processed, g2, info, w.row);
  using topology::SeriesMeasure, topology::series_column;
  for (int dim = 0; dim < 2; ++dim) {
    if (!opt_.cubical.dims.has(dim)) continue;
    w.row.has_dim[dim] = true;
    w.row.tp[dim] = series_column(SeriesMeasure::tp).of_frame(d, dim);
    w.row.n[dim] = static_cast<std::int64_t>(series_column(SeriesMeasure::count).of_frame(d, dim));
    w.row.mean_lifespan[dim] = series_column(SeriesMeasure::mean_lifespan).of_frame(d, dim);
  }
  w.t.persistence = thread_cpu_seconds() - t0;
  if (opt_.times) w.row.time = opt_.times->at(i);
  if (opt_.w2) w.diagram = std::make_shared<const topology::Diagram>(std::move(d));
  return w;
}

// The raw and processed previews of frame i (one encoding when they are the same image).
void Runner::queue_frame_previews(std::int64_t i, const GreyImage& img, const GreyImage& processed,
                                  const FloatImage& g2) {
  namespace fs = std::filesystem;
  char stem[32];
  std::snprintf(stem, sizeof stem, "frame_%06lld", static_cast<long long>(i));
  std::string raw_path = (fs::path(opt_.preview_dir) / (std::string(stem) + "_raw.png")).string();
  std::string pro_path = (fs::path(opt_.preview_dir) / (std::string(stem) + "_processed.png")).string();
  if (!opt_.gradient_squared && processed.bits == img.bits && processed.width == img.width &&
      processed.height == img.height && processed.u8 == img.u8 && processed.u16 == img.u16) {
    queue_preview({std::move(raw_path), std::move(pro_path)}, img);  // one encoding
  } else {
    queue_preview({std::move(raw_path)}, img);
    queue_preview({std::move(pro_path)}, opt_.gradient_squared ? to_8bit_preview(g2) : processed);
  }
}

// The memory budget, before the complex is built (as `diagram image` checks it).
void Runner::check_frame_budget(std::int64_t i, const GreyImage& processed, const FloatImage& g2) const {
  const std::int64_t fw = opt_.gradient_squared ? g2.width : processed.width;
  const std::int64_t fh = opt_.gradient_squared ? g2.height : processed.height;
  const bool dim1 = opt_.cubical.dims.has(1);
  const double need =
      io::estimate_cubical_bytes(static_cast<std::uint64_t>(fw) * static_cast<std::uint64_t>(fh), dim1);
  if (need > static_cast<double>(budget_))
    io::check_memory_budget(src_.path(i) + ": frame " + std::to_string(i),
                            "the cubical complex of " + std::to_string(fw) + " x " + std::to_string(fh) +
                                " pixels" + (dim1 ? " with dim 1" : ""),
                            need);
}

// The diagram of the processed frame (or of its squared gradient), masked pixels outside
// the complex (apparatus.hpp); the grid's size into row.
topology::Diagram Runner::frame_diagram(const GreyImage& processed, const FloatImage& g2, const PreprocessInfo& info,
                                        FrameRow& row) const {
  topology::Diagram d;
  if (opt_.pre.masked()) {
    d = opt_.gradient_squared ? MaskedFiltration(g2, info.kept, opt_.cubical).diagram()
                              : MaskedFiltration(processed, info.kept, opt_.cubical).diagram();
    row.width = opt_.gradient_squared ? g2.width : processed.width;
    row.height = opt_.gradient_squared ? g2.height : processed.height;
  } else if (opt_.gradient_squared) {
    d = topology::cubical_persistence(
        topology::GridView<float>{g2.data.data(), g2.width, g2.height, 1}, opt_.cubical);
    row.width = g2.width;
    row.height = g2.height;
  } else {
    if (processed.bits == 8)
      d = topology::cubical_persistence(
          topology::GridView<std::uint8_t>{processed.u8.data(), processed.width, processed.height, 1},
          opt_.cubical);
    else
      d = topology::cubical_persistence(
          topology::GridView<std::uint16_t>{processed.u16.data(), processed.width,
                                            processed.height, 1},
          opt_.cubical);
    row.width = processed.width;
    row.height = processed.height;
  }
  return d;
}

// Waits (under mu_) for a stop, a W2 pair or a frame to fetch; pairs first.
void Runner::worker() {
  std::unique_lock<std::mutex> lk(mu_);
  for (;;) {
    if (!(stop_ || !pairs_.empty() || fetchable())) {
      const auto t_wait = Clock::now();
      work_cv_.wait(lk, [&] { return stop_ || !pairs_.empty() || fetchable(); });
      stage_.idle += seconds_since(t_wait);
    }
    if (stop_) return;
    if (!pairs_.empty()) run_pair(lk);
    else fetch_frame(lk);
  }
}

// The last queued W2 pair, computed outside the lock, its values (or error) into the
// target's slot.
void Runner::run_pair(std::unique_lock<std::mutex>& lk) {
  PairJob job = std::move(pairs_.back());
  pairs_.pop_back();
  lk.unlock();
  const double t0 = thread_cpu_seconds();
  std::array<double, 2> v{0, 0};
  std::string err;
  std::exception_ptr fatal;
  try {
    topology::WassersteinOptions wo;
    wo.q = 2;
    const auto& w2 = topology::series_column(topology::SeriesMeasure::w2);
    for (int dim = 0; dim < 2; ++dim)
      if (opt_.cubical.dims.has(dim)) v[dim] = w2.of_pair(*job.a, *job.b, dim, wo);
  } catch (const common::Cancelled& e) {
    err = e.what();
    fatal = std::current_exception();
  } catch (const std::exception& e) {
    err = error_text(e);
  }
  const double dt = thread_cpu_seconds() - t0;
  lk.lock();
  stage_.distance += dt;
  Slot& s = slots_[job.target];
  for (int dim = 0; dim < 2; ++dim)
    if (opt_.cubical.dims.has(dim)) s.row.w2[dim] = v[dim];
  if (!err.empty()) {
    s.state = Slot::State::bad;
    s.error = frame_error(src_, job.target, "W2: " + err);
    s.fatal = fatal;
  }
  s.w2_pending = false;
  ++events_;
  main_cv_.notify_one();
}

// The next frame read (a sequential source under reader_busy_) and processed outside the
// lock; its row (or error) into its slot, or the end of the source noted.
void Runner::fetch_frame(std::unique_lock<std::mutex>& lk) {
  const std::int64_t i = next_fetch_++;
  slots_[i];
  const bool sequential = !src_.random_access();
  if (sequential) reader_busy_ = true;
  lk.unlock();

  std::optional<GreyImage> img;
  std::string err;
  std::exception_ptr fatal;
  // One step of the frame's work: an error is the frame's (its line in err); a stop or a
  // budget refusal is also fatal, rethrown even with --skip-bad.
  const auto step = [&](auto&& work) {
    try {
      work();
    } catch (const common::Cancelled& e) {
      err = e.what();
      fatal = std::current_exception();
    } catch (const io::BudgetError& e) {
      err = e.what();
      fatal = std::current_exception();
    } catch (const io::InputError& e) {
      err = e.what();
    } catch (const std::exception& e) {
      err = frame_error(src_, i, error_text(e));
    }
  };
  const double t0 = thread_cpu_seconds();
  step([&] {
    common::poll_cancel();  // once a frame (the engine polls within it)
    img = src_.read(i);
  });
  const double t_decode = thread_cpu_seconds() - t0;
  if (sequential) {
    lk.lock();
    reader_busy_ = false;
    lk.unlock();
    work_cv_.notify_all();
  }
  if (err.empty() && !img) {  // past the end
    lk.lock();
    end_ = std::min(end_, i);
    slots_.erase(i);
    ++events_;
    main_cv_.notify_one();
    work_cv_.notify_all();
    return;
  }
  FrameWork w;
  if (err.empty()) step([&] { w = process(i, *img); });
  img.reset();
  lk.lock();
  stage_.decode += t_decode;
  stage_.preprocess += w.t.preprocess;
  stage_.persistence += w.t.persistence;
  stage_.previews += w.t.previews;
  Slot& s = slots_[i];
  if (err.empty()) {
    s.state = Slot::State::done;
    s.row = std::move(w.row);
    s.frame_w = w.frame_w, s.frame_h = w.frame_h;
    s.diagram = std::move(w.diagram);
  } else {
    s.state = Slot::State::bad;
    s.error = err;
    s.fatal = fatal;
  }
  ++events_;
  main_cv_.notify_one();
}

// The common crop (issue 16.4): apparatus.hpp's one pass (the run makes the same), before
// any frame is computed; unreadable frames are left for the series to report in order.
void Runner::common_crop_pass() {
  const CommonCrop c = common_crop(src_, opt_.max_frames, opt_.threads);
  if (c.frames > 0) {
    opt_.pre.crop_width = c.width, opt_.pre.crop_height = c.height;
    crop_cut_ = c.cut;
  }
}

void Runner::global_range_pass() {
  // Pass 1: the range after threshold over every readable frame of the first frame's
  // size. Unreadable frames are left for pass 2 to report in order.
  struct Entry {
    std::int64_t w = 0, h = 0;
    Range r;
  };
  std::map<std::int64_t, Entry> seen;
  std::mutex m;
  std::int64_t next = 0;
  const std::int64_t end = opt_.max_frames >= 0 && src_.size() >= 0
                               ? std::min(src_.size(), opt_.max_frames)
                               : (src_.size() >= 0 ? src_.size() : opt_.max_frames);
  bool done = false;
  auto body = [&] {
    for (;;) {
      common::poll_cancel();  // once a frame
      std::optional<GreyImage> img;
      std::int64_t i = 0;
      {
        std::unique_lock<std::mutex> lk(m, std::defer_lock);
        lk.lock();
        if (done || (end >= 0 && next >= end)) return;
        i = next++;
        if (!src_.random_access()) {  // read in order, under the lock
          try {
            img = src_.read(i);
            if (!img) done = true;
          } catch (const common::Cancelled&) {
            throw;
          } catch (const std::exception&) {
          }
          if (!img) continue;
        }
      }
      try {
        if (src_.random_access()) img = src_.read(i);
        if (!img) continue;
        const bool cropped = opt_.pre.crop_width > 0;  // every frame is cut to one size
        Entry e{cropped ? opt_.pre.crop_width : img->width, cropped ? opt_.pre.crop_height : img->height,
                thresholded_range(*img, opt_.pre)};
        std::lock_guard<std::mutex> lk(m);
        seen[i] = e;
      } catch (const common::Cancelled&) {
        throw;
      } catch (const std::exception&) {
      }
    }
  };
  // n workers, each running body() until the frames run out (the caller is one).
  const int n = src_.random_access() ? resolve_threads(opt_.threads) : 1;
  common::parallel_for(static_cast<std::size_t>(n), n, [&](std::size_t) { body(); });
  Range r;
  if (!seen.empty()) {
    const Entry first = seen.begin()->second;
    for (const auto& [i, e] : seen)
      if (e.w == first.w && e.h == first.h) r.merge(e.r);
  }
  if (!r.valid) r = Range{0, 0, true};
  opt_.pre.global_range = r;
  src_.rewind();
}

// The options checked, the frames planned, the first passes (common crop, global range),
// the preview writer and the workers started, the frames emitted in order, the end.
SeriesSummary Runner::run() {
  check_options();
  const auto t_start = Clock::now();
  const double cpu_start = process_cpu_seconds();
  budget_ = io::memory_budget();
  OpenCvThreadsGuard cv_threads;
  SeriesSummary sum;
  plan_frames(sum);
  first_passes(sum);

  std::optional<io::Progress> progress;
  if (opt_.progress) progress.emplace("series", end_ == kNoEnd ? -1 : end_);
  // Destroyed after JoinGuard (declared before it): the workers, who queue previews, are
  // joined first, then what they queued is written.
  struct PreviewGuard {
    Runner* r;
    ~PreviewGuard() {
      try {
        r->finish_previews();
      } catch (...) {
      }
    }
  } preview_guard{this};
  start_preview_writer();
  struct JoinGuard {  // on any exit: stop and join (a worker's error is then not news)
    Runner* r;
    ~JoinGuard() {
      r->stop_workers();
      try {
        r->workers_.join();
      } catch (...) {
      }
    }
  } guard{this};
  start_workers(static_cast<unsigned>(sum.threads));
  emit_frames(sum, progress);
  finish_run(sum, progress);
  sum.wall_seconds = seconds_since(t_start);
  sum.cpu_seconds = process_cpu_seconds() - cpu_start;
  return sum;
}

void Runner::check_options() const {
  for (int dim = 0; dim < 32; ++dim)
    if (opt_.cubical.dims.has(dim) && dim > 1)
      throw std::invalid_argument("images are 2D: dims must be 0 and/or 1");
  if (opt_.cubical.dims.empty()) throw std::invalid_argument("no dims asked for");
  if (opt_.slabs < 0 || (opt_.slabs > 0 && !opt_.image_measures))
    throw std::invalid_argument("image measure slabs need the image measures (and a count >= 0)");
  if (opt_.slab_axis != 'x' && opt_.slab_axis != 'y') throw std::invalid_argument("the slab axis must be x or y");
}

// Threads, the fetch window, the last frame, the preview frames.
void Runner::plan_frames(SeriesSummary& sum) {
  sum.threads = resolve_threads(opt_.threads);
  // Frames are the unit of parallelism here: the engine runs one thread per grid, so
  // --threads N uses N cores (and its own CPU time is the worker's, as measured).
  opt_.cubical.threads = 1;
  window_ = 2 * sum.threads + 2;
  if (src_.size() >= 0) end_ = src_.size();
  if (opt_.max_frames >= 0) end_ = std::min(end_, opt_.max_frames);
  if (opt_.previews > 0) {
    std::filesystem::create_directories(opt_.preview_dir);
    previews_ = preview_indices(end_ == kNoEnd ? -1 : end_, opt_.previews);
  }
}

// The passes over every frame before the series: the common crop, the global range.
void Runner::first_passes(SeriesSummary& sum) {
  if (opt_.common_crop) {
    auto t0 = Clock::now();
    common_crop_pass();
    sum.crop_width = opt_.pre.crop_width, sum.crop_height = opt_.pre.crop_height;
    char took[32];
    std::snprintf(took, sizeof took, "%.2f", seconds_since(t0));
    io::log_info("common crop " + std::to_string(opt_.pre.crop_width) + "x" + std::to_string(opt_.pre.crop_height) +
                 " from the top-left corner (" + std::to_string(crop_cut_) + " frame" + (crop_cut_ == 1 ? "" : "s") +
                 " cut; size pass: " + took + " s)");
  }
  if (opt_.pre.rescale == Rescale::global && !opt_.pre.global_range) {
    auto t0 = Clock::now();
    global_range_pass();
    io::log_info("global rescale range " + std::to_string(opt_.pre.global_range->lo) + ".." +
                 std::to_string(opt_.pre.global_range->hi) + " (pass 1: " +
                 io::format_double(seconds_since(t0)) + " s)");
  }
  sum.global_range = opt_.pre.global_range.value_or(Range{});
}

void Runner::start_preview_writer() {
  if (previews_.empty()) return;
  try {
    preview_thread_ = preview_group_.start(1, [this](unsigned) { preview_writer(); }) == 1;
  } catch (const std::system_error&) {
    preview_thread_ = false;  // written by the workers themselves
  }
}

void Runner::start_workers(unsigned threads) {
  workers_.start(threads, [this](unsigned) {
    try {
      worker();
    } catch (...) {
      {
        std::lock_guard<std::mutex> lk(mu_);
        worker_failed_ = true;
        stop_ = true;
        ++events_;
      }
      main_cv_.notify_all();
      work_cv_.notify_all();
      throw;  // kept by workers_, rethrown by its join()
    }
  });
}

// The main loop: after every worker event, the finished frames resolved and the resolved
// ones emitted, in order, until the last; a failed worker's exception rethrown.
void Runner::emit_frames(SeriesSummary& sum, std::optional<io::Progress>& progress) {
  ResolveState rs;
  std::unique_lock<std::mutex> lk(mu_);
  for (;;) {
    common::poll_cancel();  // between frames (the workers poll too)
    if (worker_failed_) {
      lk.unlock();
      if (progress) progress->finish();
      stop_and_join();  // rethrows the worker's exception
      throw std::logic_error("series: a worker failed without an exception");
    }
    const std::uint64_t seen = events_;
    resolve_finished(rs);
    emit_resolved(lk, sum, progress);
    if (next_emit_ >= end_) break;
    main_cv_.wait(lk, [&] { return events_ != seen; });
  }
}

// Resolve finished frames in order.
void Runner::resolve_finished(ResolveState& rs) {
  for (auto it = slots_.find(next_resolve_); it != slots_.end() && it->second.state != Slot::State::pending;
       it = slots_.find(next_resolve_)) {
    Slot& s = it->second;
    if (s.state == Slot::State::done) check_frame_size(s, rs);
    if (s.state == Slot::State::done && opt_.w2) {
      if (rs.prev_good) {
        pairs_.push_back({next_resolve_, rs.prev_good, s.diagram});
        s.w2_pending = true;
        work_cv_.notify_one();
      }
      rs.prev_good = std::move(s.diagram);
    }
    s.diagram.reset();
    ++next_resolve_;
  }
}

// The first good frame sets the size; a later one of another size is bad.
void Runner::check_frame_size(Slot& s, ResolveState& rs) {
  if (rs.first_w < 0) {
    rs.first_w = s.row.width, rs.first_h = s.row.height, rs.first_good = next_resolve_;
    rs.first_fw = s.frame_w, rs.first_fh = s.frame_h;
  } else if (s.row.width != rs.first_w || s.row.height != rs.first_h) {
    // Hand-cropped shots (issue 16.4): which frame, by how much, and the way out.
    s.state = Slot::State::bad;
    s.error = frame_error(src_, next_resolve_,
                          s.frame_w != rs.first_fw || s.frame_h != rs.first_fh
                              ? size_mismatch(s.frame_w, s.frame_h, rs.first_good, rs.first_fw, rs.first_fh)
                              : "size " + std::to_string(s.row.width) + "x" + std::to_string(s.row.height) +
                                    " differs from frame " + std::to_string(rs.first_good) + "'s " +
                                    std::to_string(rs.first_w) + "x" + std::to_string(rs.first_h));
  }
}

// Emit resolved frames in order (a row to the sink outside the lock; a bad frame skipped
// with a warning or thrown).
void Runner::emit_resolved(std::unique_lock<std::mutex>& lk, SeriesSummary& sum,
                           std::optional<io::Progress>& progress) {
  while (next_emit_ < next_resolve_) {
    auto it = slots_.find(next_emit_);
    Slot& s = it->second;
    if (s.w2_pending) break;
    if (s.state == Slot::State::bad) {
      if (!opt_.skip_bad || s.fatal) {
        std::string msg = s.error;
        const std::exception_ptr fatal = s.fatal;
        lk.unlock();
        if (progress) progress->finish();
        if (fatal) std::rethrow_exception(fatal);
        throw io::InputError(msg);
      }
      io::log_warn(s.error + " (skipped)");
      ++sum.skipped;
    } else {
      FrameRow row = std::move(s.row);
      lk.unlock();
      const double tw = thread_cpu_seconds();
      sink_(row);
      if (progress) progress->tick();
      const double dw = thread_cpu_seconds() - tw;
      lk.lock();
      stage_.write += dw;
      ++sum.frames;
    }
    slots_.erase(next_emit_);
    ++next_emit_;
    work_cv_.notify_all();
  }
}

// The workers joined, the previews written, the stage times; no readable frame at all
// is an error.
void Runner::finish_run(SeriesSummary& sum, std::optional<io::Progress>& progress) {
  stop_and_join();
  finish_previews();
  sum.stage = stage_;
  sum.stage.previews += preview_cpu_;
  if (progress) progress->finish();
  if (sum.frames == 0 && sum.skipped > 0)
    throw io::InputError(src_.description() + ": no readable frames (" +
                         std::to_string(sum.skipped) + " skipped)");
}

void put_cell(std::ostream& out, double x) {
  out << ',';
  out << io::format_or_empty(x);
}

// The row's value of a per-frame series column (topology::series_columns()); NaN when
// the row has none (a dimension not computed, W2 on the first row).
double series_value(const FrameRow& r, topology::SeriesMeasure m, int d) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const auto i = static_cast<std::size_t>(d);
  switch (m) {
    case topology::SeriesMeasure::tp: return r.has_dim[i] ? r.tp[i] : nan;
    case topology::SeriesMeasure::count: return r.has_dim[i] ? static_cast<double>(r.n[i]) : nan;
    case topology::SeriesMeasure::w2: return r.w2[i] ? *r.w2[i] : nan;
    case topology::SeriesMeasure::mean_lifespan: return r.has_dim[i] ? r.mean_lifespan[i] : nan;
  }
  return nan;
}

// A series cell: a count as an integer, NaN as an empty cell.
void put_series_cell(std::ostream& out, const topology::SeriesColumn& c, double x) {
  if (!c.integer || std::isnan(x)) {
    put_cell(out, x);
    return;
  }
  out << ',' << static_cast<std::int64_t>(x);
}

void put_text(std::ostream& out, const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) {
    out << s;
    return;
  }
  out << '"';
  for (char c : s) {
    if (c == '"') out << '"';
    out << c;
  }
  out << '"';
}

}  // namespace

SeriesSummary run_image_series(FrameSource& src, const ImageSeriesOptions& opt,
                               const std::function<void(const FrameRow&)>& sink) {
  Runner r(src, opt, sink);
  return r.run();
}

void write_series_header(std::ostream& out, bool w2, bool time, int image_slabs) {
  // frame,file,tp0,tp1,n0,n1[,w2_0,w2_1],mean_lifespan0,mean_lifespan1 (the command
  // contract, docs/cli.md): topology::series_columns(), in its order
  out << "frame,file";
  for (const auto& c : topology::series_columns())
    if (w2 || !c.pairwise()) out << ',' << c.name(0) << ',' << c.name(1);
  out << ",width,height";
  if (time) out << ",time";
  if (image_slabs >= 0) {
    out << ",mean_brightness,mean_g2";
    for (const char* m : {"mean_brightness", "mean_g2"})
      for (int k = 0; k < image_slabs; ++k) out << ',' << m << "_s" << k;
  }
  out << '\n';
}

void write_series_row(std::ostream& out, const FrameRow& r, bool w2, bool time, int image_slabs) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  out << r.frame << ',';
  put_text(out, r.file);
  for (const auto& c : topology::series_columns())
    if (w2 || !c.pairwise())
      for (int d = 0; d < 2; ++d) put_series_cell(out, c, series_value(r, c.measure, d));
  out << ',' << r.width << ',' << r.height;
  if (time) put_cell(out, r.time ? *r.time : nan);
  if (image_slabs >= 0) {
    const ImageMeasures none;  // a row without them: empty cells
    const ImageMeasures& m = r.image ? *r.image : none;
    put_cell(out, r.image ? m.mean_brightness : nan);
    put_cell(out, r.image ? m.mean_g2 : nan);
    for (const auto* v : {&m.slab_brightness, &m.slab_g2})
      for (int k = 0; k < image_slabs; ++k)
        put_cell(out, static_cast<std::size_t>(k) < v->size() ? (*v)[static_cast<std::size_t>(k)] : nan);
  }
  out << '\n';
}

}  // namespace forcescape::imaging
