// The subcommands of the forcescape executables. Each lives in its own cmd_*.cpp, parses
// its arguments with Args, calls the libraries and writes results; main.cpp dispatches
// (one table for both binaries) and turns InputError / UsageError into one line on stderr
// and a non-zero exit.
//
// Two executables are built from these sources (docs/cli.md): the light `forcescape`
// (no OpenCV, no HDF5) and the full `forcescape-cv` next to it. The light one has the
// commands marked [light]; for the others it execv()s forcescape-cv with the same argv.
#pragma once
#include <string>
#include <vector>

namespace forcescape::cli {

using Argv = std::vector<std::string>;  // arguments after the subcommand name(s)

// [light]: topology, io, dem, correlate only (both binaries).
int cmd_diagram(const Argv& args);        // diagram [--help]: help / unknown kind (cmd_diagram.cpp)
int cmd_diagram_graph(const Argv& args);  // diagram graph FILE.csv           (cmd_diagram.cpp)
int cmd_diagram_dem(const Argv& args);    // diagram dem --atoms A ...        (cmd_diagram_dem.cpp)
int cmd_distance(const Argv& args);       // distance A B --dim D             (cmd_distance.cpp)
int cmd_series(const Argv& args);         // series [--help]: help / unknown  (cmd_series.cpp)
int cmd_series_dem(const Argv& args);     // series dem --atoms A ...         (cmd_series_dem.cpp)
int cmd_measures(const Argv& args);       // measures dem                     (cmd_measures.cpp)
int cmd_xcorr(const Argv& args);          // xcorr X Y --max-lag K            (cmd_xcorr.cpp)
int cmd_movcorr(const Argv& args);        // movcorr: moving-window correlation (cmd_movcorr.cpp)
int cmd_events(const Argv& args);         // events: slip events              (cmd_events.cpp)
int cmd_epoch(const Argv& args);          // epoch: event-aligned averages    (cmd_epoch.cpp)

// [full]: imaging (OpenCV) or pipeline (HDF5, and imaging through it): forcescape-cv only.
int cmd_diagram_image(const Argv& args);  // diagram image FILE               (cmd_diagram_image.cpp)
int cmd_series_images(const Argv& args);  // series images FRAMES             (cmd_series_images.cpp)
int cmd_preprocess(const Argv& args);     // preprocess IN OUT                (cmd_preprocess.cpp)
int cmd_demo(const Argv& args);           // demo [--out DIR]                 (cmd_demo.cpp)
int cmd_run(const Argv& args);            // run FILE [--dry-run]             (cmd_run.cpp)
int cmd_export(const Argv& args);         // export STORE --out DIR           (cmd_export.cpp)

}  // namespace forcescape::cli
