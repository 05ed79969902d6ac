// RunDescription: what one analysis run reads, computes and writes, as given by the user
// in a run description file (docs/run-description.md; strict TOML subset). Parsing
// checks everything it can without touching the inputs: unknown tables or keys, wrong
// types, out-of-range values and references to series that nothing produces are errors
// "<file>:<line>: <what>".
#pragma once
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "forcescape/topology/measures.hpp"
#include "forcescape/topology/wasserstein.hpp"

namespace forcescape::pipeline {

struct FramesInput {         // [frames]: an image sequence
  std::string source;        // folder of numbered frames or a glob (resolved path)
  std::string channel = "luminance";
  double rate = 1;           // frames per second; frame time = t0 + index / rate
  double t0 = 0;
  // preprocessing ([preprocess]); threshold < 0 = none
  double threshold = 90;
  std::string threshold_mode = "absolute";  // absolute | percentile
  std::string rescale = "frame";            // frame | global | none
  int close_radius = 2;
  int connectivity = 8;      // 8: pixels are top cells; 4: pixels are vertices
  std::string roi;           // "x,y,w,h" in input pixels; empty = the whole frame
  std::string mask;          // mask image (resolved path; non-zero pixels kept); empty = none
  std::string mask_circle;   // "X,Y,R": pixels whose centre is in the disc are kept (series images --mask-circle)
  std::string mask_polygon;  // "X1,Y1,X2,Y2,...": pixels whose centre is inside (--mask-polygon)
  bool common_crop = false;  // every frame cut to the smallest width and height, from the top-left (--common-crop)
  int downscale = 1;         // integer block-mean factor >= 1
  std::optional<std::pair<std::int64_t, std::int64_t>> rescale_range;  // rescale = global: [lo, hi] given, no range pass
  bool gradient = false;     // the filtration is G^2 of the processed frame (series images --gradient)
  std::string timestamps;    // frame times from this file (resolved path; one per frame); empty: t0 + i / rate
  // An unreadable frame (or one of another size) is skipped with a warning, not the end of
  // the run: its row stays (NaN measures, no points, NaN distances to and from it) and the
  // store lists it with its reason (/skipped, docs/store.md). series images --skip-bad.
  bool skip_bad = false;
};

struct DemInput {            // [dem]: a DEM source (dem::FrameSource)
  std::string format = "dump";  // dump (LAMMPS/LIGGGHTS pair), csv (in-house tables), pegs2, h5md
  std::string atoms;            // dump: atoms; csv: particle table; pegs2: particle_positions.txt;
                                // h5md: the H5MD file (key `file`)
  std::string contacts;         // empty: detected from geometry (dump), or in the file (h5md)
  std::string columns;
  bool detect_contacts = false;  // contacts from positions and radii, forces by the model:
  std::string force_model = "linear";
  double kn = 1, gamma_n = 0, density = 1;
  std::string frame_column = "frame", particle_columns;  // csv
  std::string h5md_group, h5md_contacts;  // h5md: /particles/<group>, /connectivity/<contacts> ("": defaults)
  std::string weight = "normal";
  double rate = 1;           // output frames per second of simulated time (for lags)
  double t0 = 0;
  double dt = 0;             // > 0: frame time = timestep * dt (else t0 + index / rate)
  double mu = 0;             // friction coefficient for the sliding fraction (0: not computed)
  std::vector<int> wall_types;  // particle types that are walls
  std::vector<std::int64_t> wall_ids;  // particle ids that are walls
  int dimension = 0;            // 0: 2 when every z is equal, else 2 or 3
  bool skip_unmatched = false;  // dump pair: skip frames whose timestep the other file lacks
  // The classical measures' options (`measures`): gravity for pe_grav, the stiffness and
  // law of the elastic energy pe_elastic (kn given: kn_given), the rattler rule.
  std::optional<std::vector<double>> gravity;  // 2 or 3 components
  bool kn_given = false;
  std::string elastic_model = "linear";        // linear | hertz (measures --hertz)
  int rattler_contacts = 2;
  bool exclude_walls = false;   // leave wall contacts out of the force network
  double cutoff = 0;            // leave contacts lighter than this out
};

struct SignalInput {         // [signals.NAME]: a macroscopic signal from CSV
  std::string name;
  std::string file;          // resolved path
  std::string time_column;   // empty: row k is at frame time k (same sampling as frames)
  std::string value_column;
  int line = 0;
};

struct CorrelationRequest {  // "x:y" -> r_xy(k), y leads x for k > 0
  std::string x, y;
  int line = 0;
};

struct RunDescription {
  std::string file;          // where it was read from ("" for text)
  std::string text;          // the exact text (stored in the run's store)
  std::string name = "run";
  std::string store;         // resolved path of the HDF5 store
  std::string report;        // resolved path of the HTML report; empty = none
  int chunk = 32;            // frames per flush to the store (resume granularity)

  std::optional<FramesInput> frames;
  std::optional<DemInput> dem;
  std::int64_t first = 0, last = -1, stride = 1;  // frame selection; last inclusive, -1 = end

  std::vector<SignalInput> signals;

  // [compute]
  std::vector<int> dims{0, 1};               // diagrams stored and per-frame measures
  bool tp = true, counts = true, mean_lifespan = false;
  std::vector<double> bands;                 // birth-band edges (× band_ref); empty = off
  double band_ref = 1;
  // The measures (TP, counts, mean lifespan, bands) over the points that live longer
  // than min_lifespan only, and with or without the essential classes. The stored
  // diagrams are always whole. (On real frames most dim-0 points live one grey level.)
  double min_lifespan = 0;
  bool measure_essentials = true;
  bool classical = false;                    // DEM classical measures
  bool dynamic = false;                      // DEM: broken contacts, differential-network percolation
  int slabs = 0;                             // DEM: per-slab measures of `slabs` slabs along slab_axis
  int slab_axis = 1;                         // 0 x, 1 y, 2 z
  bool slab_tp = false;                      // ... and each slab's tp0, tp1 per particle
  double floor = 0;                          // where the filtration stops (diagram --floor)
  std::vector<int> cycles_dims;              // dims with representative cycles; empty: stored dims of 0, 1
  bool essentials_separately = false;        // W_q: essential points matched only among themselves
  bool image_measures = false;               // images: mean brightness and mean G^2 per frame
  std::vector<int> w2_dims;                  // W_q to the frame w2_stride earlier
  int w2_stride = 1;
  double q = 2, rel_error = 0;
  // Change maps (where the W_q cost between consecutive frames lies): images only, exact
  // distances; one sparse map and one raster of change_block-pixel blocks per frame.
  bool change_maps = false;
  int change_block = 16;
  // Tracked generators (topology/tracks.hpp): each w2 dim's matchings of consecutive
  // frames chained into tracks; exact distances, finite q, w2_stride = 1.
  bool tracks = false;
  // Representative cycles (docs/representatives.md): the `cycles` most persistent classes
  // of each stored dim 0 and 1 per frame, their cells in the store; 0 = off.
  int cycles = 0;
  std::optional<std::pair<std::int64_t, std::int64_t>> heatmap;  // [first, count] (selected frames)
  int heatmap_dim = 0;

  // [correlate]
  std::vector<CorrelationRequest> correlations;
  int max_lag = 50;          // in frames
  int surrogates = 0;        // phase-randomised surrogates for the peak's significance
  int difference = 0;        // 0: the series as stored; 1, 2: their first / second differences
  int window = 0;            // > 0: moving-window correlation of every pair, window of this many frames
  int window_step = 1, window_lag = 0;
  int window_first = 0;      // selected-frame index of the first window centre (movcorr --first)
  std::uint64_t seed = 1;
  std::string nan;           // refuse | skip (xcorr --nan); "": skip when a series has gaps
  double level = 0.95;       // confidence level of the white-noise and surrogate bands
  std::string surrogate = "phase";  // phase | block (xcorr --surrogate)
  int surrogate_block = 0;   // block length of block surrogates; 0: about sqrt(n)

  // [events]
  std::string events_velocity;               // signal name; empty = no events
  std::optional<double> events_coarse;       // coarse threshold; default: mean velocity
  double events_merge_fraction = 0.5;        // correlate::SlipEventOptions (docs/correlate.md)
  double events_min_size_fraction = 0.1;
  bool events_raw = false;
  int events_min_samples = 1;                // drop candidates shorter than this (frames)
  std::string events_position;               // signal name: slip size = its travel; empty: integral of v
  bool events_stats = false;                 // /events/stats: size and duration statistics
  int events_before = 20, events_after = 10;
  std::vector<std::string> events_series;
  std::vector<std::string> predict_series;   // ROC AUC of each for the coming slips
  int predict_horizon = 10;                  // frames: a slip within (t, t + h] is "coming"
  int predict_bootstrap = 0;                 // block-bootstrap replicates for an honest interval
  int events_block = 0;                      // bootstrap block length (0: 10 horizon)
  std::optional<std::uint64_t> events_seed;  // bootstrap seed; default: correlate.seed
  double events_level = 0.95;                // confidence level of the AUC intervals
  bool events_derivative = false;            // average / predict the time derivative of each series
  bool events_keep_into_previous = false;    // keep windows that run into the previous slip
  bool events_exclude_into_next = false;     // drop windows whose post-part reaches the next slip
  int events_size_groups = 0;                // > 0: also per slip-size group (equal-count groups)
  std::vector<double> events_size_edges;     // ... or per group between these size edges

  // [report]
  std::vector<std::int64_t> report_diagram_frames;  // selected-frame indices; empty: auto
  std::optional<std::int64_t> report_frame;         // raw/processed frame shown

  int line_of(const std::string& key) const;  // "table.key" -> line (0 if unknown)
  std::map<std::string, int> lines;
};

// Parses the text of a run description; relative paths are resolved against base_dir.
RunDescription parse_run_description(std::string_view text, const std::string& file,
                                     const std::string& base_dir);
// Reads and parses a file (paths relative to its folder).
RunDescription load_run_description(const std::string& path);

// The names of the per-frame series a description produces, in store order
// (tp0, n0, mean_lifespan0, tp0_band0.., the classical DEM measures, w2_0.., then the signals).
std::vector<std::string> produced_series(const RunDescription& d);
// The per-frame series of a frame's own diagram that a description asks for
// (compute.measures "tp", "count", "mean_lifespan"), in the order the run stores them
// for each dimension; their names and values are topology::series_columns()'. (w2_ is
// apart: it needs the frame before, compute.w2.)
std::vector<const topology::SeriesColumn*> frame_series_columns(const RunDescription& d);
// The classical DEM measures stored per frame: the static ones when compute.classical =
// true, the dynamic ones (against the previous frame of the selection) when
// compute.dynamic = true. Names of dem::measure_columns().
std::vector<std::string> classical_series(const RunDescription& d);
// compute.slabs: slab<k>_n_particles, _n_contacts, _mean_fn, _coordination (and _tp0,
// _tp1 with slab_tp) for k = 0..slabs-1, as `measures --slabs` names its columns; the
// last of classical_series().
std::vector<std::string> slab_series(const RunDescription& d);
// [compute]'s distance options (q, rel_error, essentials_separately), for every W_q a run
// computes: to the earlier frame, the heat map, and the plan's cost estimate of both.
topology::WassersteinOptions wasserstein_options(const RunDescription& d);

}  // namespace forcescape::pipeline
