"""Every analysis of the command line has a run-description key (issue 16, item 2).

Reads the options of every analysis command from `forcescape <command> --help` and looks
each up in RUN_KEYS below, which says where a run description asks for the same thing:
  "table.key"            the run key; it must be read by the run-description parser
                         (`run --dry-run` on a valid description plus that key must not say
                         "unknown key" / "unknown table");
  NA("why")              not an analysis (an output path, a report format, threads...);
  "table.key"   a key whose effect is computed in pipeline/src/run.cpp: read by the
                         parser once run.cpp applies it (a plain key then), missing until then;
  MISSING("table.key")   an analysis without a run key yet, under the name it should get.
                         Each is a failure of issue 16.2 kept visible here: the test fails if
                         one of them gets its key (move it up to a plain "table.key"), and
                         fails on any option that is in no list (a new analysis must come
                         with its run key or an entry here).
The test prints the MISSING list, so the gap is in the test log, not only in this file.
usage: analyses_have_run_keys_test.py FORCESCAPE WORK_DIR"""
import os
import re
import shutil
import subprocess
import sys

exe, work = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
failures = []


def check(cond, what):
    if not cond:
        failures.append(what)
        print("FAIL:", what)


class NA:
    def __init__(self, why):
        self.why = why


class MISSING:
    def __init__(self, key):
        self.key = key


# The analysis commands (cli/main.cpp's table): every option of their --help.
COMMANDS = ["measures", "series dem", "series images", "diagram dem", "diagram image", "distance",
            "preprocess", "xcorr", "movcorr", "events", "epoch"]

OUT = NA("an output file (a run writes the store, the export and the report)")
DEM_SOURCE = {
    "--atoms": "dem.atoms", "--contacts": "dem.contacts", "--columns": "dem.columns",
    "--particles": "dem.particles", "--positions": "dem.particles", "--adjacency": "dem.contacts",
    "--particle-columns": "dem.particle_columns", "--frame-column": "dem.frame_column",
    "--h5md": "dem.file", "--h5md-group": "dem.h5md_group", "--h5md-contacts": "dem.h5md_contacts",
    "--detect-contacts": "dem.detect_contacts", "--force-model": "dem.force_model", "--kn": "dem.kn",
    "--gamma-n": "dem.gamma_n", "--density": "dem.density", "--wall-types": "dem.wall_types",
    "--wall-ids": "dem.wall_ids", "--dimension": "dem.dimension",
    "--skip-unmatched": "dem.skip_unmatched",
}
IMAGE_PREP = {
    "--channel": "frames.channel", "--threshold": "preprocess.threshold", "--rescale": "preprocess.rescale",
    "--rescale-range": "preprocess.rescale_range", "--close-radius": "preprocess.close_radius",
    "--roi": "preprocess.roi", "--mask": "preprocess.mask", "--downscale": "preprocess.downscale",
    "--mask-circle": "preprocess.mask_circle", "--mask-polygon": "preprocess.mask_polygon",
    "--common-crop": "preprocess.common_crop",
    "--gradient": "preprocess.gradient", "--connectivity": "preprocess.connectivity",
}
GRAPH = {"--weight": "dem.weight", "--cutoff": "dem.cutoff", "--exclude-walls": "dem.exclude_walls",
         "--dims": "compute.dims", "--floor": "compute.floor"}
RUN_KEYS = {
    "measures": {**DEM_SOURCE, "--mu": "dem.mu", "--out": OUT,
                 "--gravity": "dem.gravity", "--hertz": "dem.elastic_model",
                 "--rattler-contacts": "dem.rattler_contacts", "--slabs": "compute.slabs",
                 "--slab-axis": "compute.slab_axis", "--slab-tp": "compute.slab_tp"},
    "series dem": {**DEM_SOURCE, **GRAPH, "--w2": "compute.w2", "--out": OUT},
    "diagram dem": {**DEM_SOURCE, **GRAPH, "--frame": "select.first", "--out": OUT},
    "diagram image": {**DEM_SOURCE, **IMAGE_PREP, **GRAPH, "--frame": "select.first", "--out": OUT,
                      "--summary": NA("prints the diagram's summary instead of its points; a run stores both"),
                      "--cycles": "compute.cycles", "--cycles-top": "compute.cycles",
                      "--cycles-dims": "compute.cycles_dims"},
    "series images": {**IMAGE_PREP, "--dims": "compute.dims", "--w2": "compute.w2", "--rate": "frames.rate",
                      "--max-frames": "select.last", "--out": OUT,
                      "--threads": NA("how many cores, not what is computed"),
                      "--timings": NA("prints the stages' CPU times"),
                      "--previews": NA("preview images for a look at the frames (the report shows frames)"),
                      "--preview-dir": NA("where the previews go"),
                      "--skip-bad": "frames.skip_bad", "--timestamps": "frames.timestamps",
                      "--image-measures": "compute.image_measures",
                      "--slabs": "compute.slabs", "--slab-axis": "compute.slab_axis"},
    "preprocess": dict(IMAGE_PREP),
    "distance": {"--dim": "compute.w2", "--q": "compute.q", "--rel-error": "compute.rel_error",
                 "--bounds": NA("prints the lower/upper bounds of an approximate distance"),
                 "--matching": NA("writes the optimal matching of two diagrams (one pair, a look, not a series)"),
                 "--essentials-separately": "compute.essentials_separately"},
    "xcorr": {"--max-lag": "correlate.max_lag", "--rate": "frames.rate", "--surrogates": "correlate.surrogates",
              "--seed": "correlate.seed", "--x-column": "signals.force.column", "--y-column": "signals.force.column",
              "--x-time": "signals.force.time", "--y-time": "signals.force.time", "--out": OUT,
              "--method": NA("direct or FFT: the same r to 1e-14, a speed choice (auto in runs)"),
              "--peak": NA("writes the peak's line; a run stores the peak attributes"),
              "--nan": "correlate.nan", "--level": "correlate.level",
              "--surrogate": "correlate.surrogate", "--block": "correlate.block"},
    "movcorr": {"--window": "correlate.window", "--step": "correlate.window_step", "--lag": "correlate.window_lag",
                "--rate": "frames.rate", "--x-column": "signals.force.column", "--y-column": "signals.force.column",
                "--first": "correlate.window_first", "--out": OUT},
    "events": {"--column": "events.velocity", "--time-column": "signals.force.time", "--rate": "frames.rate",
               "--coarse": "events.coarse", "--min-samples": "events.min_samples",
               "--merge-fraction": "events.merge_fraction", "--min-size-fraction": "events.min_size_fraction",
               "--raw": "events.raw",
               "--position-column": "events.position", "--stats": "events.stats",
               "--out": OUT},
    "epoch": {"--events": "events.velocity", "--before": "events.before", "--after": "events.after",
              "--column": "events.series", "--rate": "frames.rate", "--auc-horizon": "events.horizon",
              "--bootstrap": "events.bootstrap", "--out": OUT, "--auc-out": OUT,
              "--excluded": NA("writes the left-out events and why; the report lists them"),
              "--derivative": "events.derivative", "--keep-into-previous": "events.keep_into_previous",
              "--exclude-into-next": "events.exclude_into_next", "--size-groups": "events.size_groups",
              "--size-edges": "events.size_edges", "--block": "events.block",
              "--seed": "events.seed", "--level": "events.level"},
}
GLOBAL = {"--help", "--memory-budget"}  # every command's; not an analysis


sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from tiny_png import png  # noqa: E402  (an 8-bit grey PNG, no dependencies)


# Two valid descriptions (images, DEM) with a signal, a correlation and events, so that a
# key added to any table is parsed in a context where that table is legal.
os.makedirs(work + "/frames")
for k in range(4):
    png("%s/frames/f%02d.png" % (work, k), 24, 24, lambda x, y, k=k: (x * 7 + y * 3 + 40 * k) % 256)
with open(work + "/force.csv", "w") as f:
    f.write("time,force,velocity\n" + "".join("%d,%g,%g\n" % (t, 1 + t % 3, (t % 2) * 0.5) for t in range(4)))
with open(work + "/a.dump", "w") as fa, open(work + "/c.dump", "w") as fc:
    for step in range(4):
        fa.write("ITEM: TIMESTEP\n%d\nITEM: NUMBER OF ATOMS\n3\nITEM: BOX BOUNDS ff ff ff\n0 4\n0 4\n0 0\n"
                 "ITEM: ATOMS id type x y z radius\n1 1 1 1 0 0.6\n2 1 2 1 0 0.6\n3 1 1.5 1.9 0 0.6\n" % step)
        fc.write("ITEM: TIMESTEP\n%d\nITEM: NUMBER OF ENTRIES\n3\nITEM: BOX BOUNDS ff ff ff\n0 4\n0 4\n0 0\n"
                 "ITEM: ENTRIES a b f\n1 2 %d\n2 3 2\n1 3 3\n" % (step, step + 1))
TAIL = ('[signals.force]\nfile = "force.csv"\ntime = "time"\ncolumn = "force"\n'
        '[signals.velocity]\nfile = "force.csv"\ntime = "time"\ncolumn = "velocity"\n'
        '[compute]\ndims = [0, 1]\nmeasures = ["tp"]\n[correlate]\npairs = ["force:tp1"]\n'
        '[events]\nvelocity = "velocity"\n')
BASE = {
    "images": '[run]\nstore = "s.h5"\n[frames]\nsource = "frames/"\nrate = 1.0\n[preprocess]\nthreshold = 10\n' + TAIL,
    "dem": '[run]\nstore = "s.h5"\n[dem]\natoms = "a.dump"\ncontacts = "c.dump"\ncolumns = "id1=1,id2=2,fn=3"\n' + TAIL,
}
# A plausible value per key (the parser only has to read the key; a refused value is fine).
VALUES = {"dem.detect_contacts": "false", "dem.exclude_walls": "false", "dem.wall_types": "[]",
          "compute.dims": "[0]", "compute.w2": "[0]", "compute.cycles": "1", "select.first": "0",
          "select.last": "1", "frames.rate": "1.0", "frames.channel": '"grey"', "dem.rate": "1.0",
          "preprocess.threshold": "10", "preprocess.close_radius": "0", "preprocess.downscale": "1",
          "preprocess.connectivity": "8", "correlate.max_lag": "1", "correlate.surrogates": "0",
          "correlate.seed": "1", "correlate.window": "2", "correlate.window_step": "1",
          "correlate.window_lag": "0", "events.coarse": "0.1", "events.before": "1", "events.after": "1",
          "events.bootstrap": "0", "events.min_samples": "1", "events.merge_fraction": "0.5",
          "events.min_size_fraction": "0.1", "events.raw": "false", "events.min_drop": "0", "events.merge_gap": "0",
          "compute.q": "2", "compute.rel_error": "0", "dem.mu": "0", "dem.kn": "1", "dem.gamma_n": "0",
          "dem.density": "1", "dem.cutoff": "0", "preprocess.common_crop": "true", "compute.image_measures": "true",
          "preprocess.mask_circle": '"5,5,3"', "preprocess.mask_polygon": '"0,0,9,0,0,9"'}


def with_key(base, key):
    """The base description with `key` set: replaced in its table when the base has it,
    else appended to the table (created when missing)."""
    table, name = key.rsplit(".", 1)
    value = VALUES.get(key, '"x"')
    lines = base.split("\n")
    head = "[%s]" % table
    if head in lines:
        i = lines.index(head) + 1
        j = i
        while j < len(lines) and not lines[j].startswith("["):
            j += 1
        body = [l for l in lines[i:j] if not l.startswith(name + " =")]
        lines[i:j] = body + ["%s = %s" % (name, value)]
    else:
        lines += [head, "%s = %s" % (name, value)]
    return "\n".join(lines) + "\n"


def parser_reads(key):
    """True when `run --dry-run` does not call the key (or its table) unknown."""
    base = BASE["images" if key.split(".")[0] in ("frames", "preprocess") else "dem"]
    if key.startswith("dem.") and key.split(".")[1] in ("file", "h5md_group", "h5md_contacts"):
        base = base.replace('atoms = "a.dump"\ncontacts = "c.dump"\ncolumns = "id1=1,id2=2,fn=3"\n',
                            'format = "h5md"\n')
    if key in ("dem.particles", "dem.particle_columns", "dem.frame_column"):
        base = base.replace('atoms = "a.dump"', 'format = "csv"')
    desc = os.path.join(work, "k.toml")
    with open(desc, "w") as f:
        f.write(with_key(base, key))
    r = subprocess.run([exe, "run", desc, "--dry-run"], capture_output=True, text=True, cwd=work)
    return not re.search(r"unknown (key|table)", r.stderr), r.stderr.strip()


# The bases themselves are valid (else every key would look "read").
for kind, text in BASE.items():
    desc = os.path.join(work, "base_%s.toml" % kind)
    with open(desc, "w") as f:
        f.write(text)
    r = subprocess.run([exe, "run", desc, "--dry-run"], capture_output=True, text=True, cwd=work)
    check(r.returncode == 0, "the %s base description is valid: %s" % (kind, r.stderr.strip()))

seen_keys = {}
missing = []
n_options = 0
for cmd in COMMANDS:
    r = subprocess.run([exe] + cmd.split() + ["--help"], capture_output=True, text=True)
    check(r.returncode == 0, "forcescape %s --help exits 0" % cmd)
    options = sorted(set(re.findall(r"--[a-z][a-z0-9-]*", r.stdout)) - GLOBAL)
    table = RUN_KEYS.get(cmd, {})
    for opt in options:
        n_options += 1
        entry = table.get(opt)
        if entry is None:
            check(False, "forcescape %s %s: an analysis without a run key: give it one (pipeline/src/"
                         "run_description.cpp) and list it in RUN_KEYS, or say there why it is none" % (cmd, opt))
        elif isinstance(entry, str):
            seen_keys.setdefault(entry, []).append("%s %s" % (cmd, opt))
        elif isinstance(entry, MISSING):
            missing.append((cmd, opt, entry.key))
    shared = set(DEM_SOURCE) | set(IMAGE_PREP) | set(GRAPH)  # tables shared by several commands
    for opt in table:
        check(opt in options or opt in shared, "RUN_KEYS lists %s %s, which its --help does not show" % (cmd, opt))

for key, users in sorted(seen_keys.items()):
    ok, err = parser_reads(key)
    check(ok, "run key %s (for %s) is not read by the run-description parser: %s" % (key, ", ".join(users), err))
for cmd, opt, key in missing:
    ok, _ = parser_reads(key)
    check(not ok, "%s %s now has its run key %s: make it a plain entry of RUN_KEYS" % (cmd, opt, key))

print("%d options of %d commands: %d with a run key (%d keys, all read by the parser), %d not analyses, "
      "%d still without a run key (issue 16.2):" % (n_options, len(COMMANDS), sum(len(u) for u in seen_keys.values()),
                                                    len(seen_keys), n_options - sum(len(u) for u in seen_keys.values())
                                                    - len(missing), len(missing)))
for cmd, opt, key in missing:
    print("  MISSING  %-14s %-22s -> %s" % (cmd, opt, key))
if failures:
    print("%d failure(s)" % len(failures))
    sys.exit(1)
print("analyses_have_run_keys: all checks passed")
