"""Each output table is the same table through every path that writes it (issue 15, item 2).

The per-frame series, the diagrams and the correlations, written by the commands, by a
run's store (read with h5py) and by `forcescape export` of that store, on the same inputs
with the same settings:
- images: `series images` (raw frames, --w2), the run's /series/<name> datasets and its
  series.csv share their columns by name (topology::series_columns()), and every shared
  column holds the same values; `diagram image` of a frame and the run's diagrams.csv rows
  of that frame (its frame column left out) are the same table: the same header, the same
  rows in the same order;
- correlations (correlate/correlation_table.hpp), on the images run's series: `xcorr
  --peak --surrogates` of two of the command's columns (their leading undefined rows left
  out, as a run trims them), the run's /correlation/X__Y (datasets lag, lag_seconds, r;
  the summary as attributes) and the export's correlation_X__Y.csv and correlations.csv
  row: the same names, the same values;
- DEM, on ../shared/data's B_shear dumps: the same for `series dem --w2` and
  `diagram dem --frame K` against a DEM run.
A column that one path names differently (mean_lifespan0 against life0, white_band against
white_noise_band) or places in other terms (pixel x, y against a linear cell index) fails
here. Seconds are the one place where two paths may differ by an ulp: xcorr computes
k / rate, a run k times its frame spacing (1/30 s here); they are compared to 2 ulps. A
DEM point's location is the other difference left: the store keeps the contact's index
(birth_cell), `diagram dem` gives its two particle ids, so there the points (dim, birth,
death, essential) are compared. The DEM part fails (does not skip) without the data under
FORCESCAPE_REQUIRE_DATA=1, the store part without h5py under FORCESCAPE_REQUIRE_ORACLES=1.

    tables_test.py FORCESCAPE WORKDIR SHARED_DATA
"""
import csv
import math
import os
import shutil
import subprocess
import sys

here = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(here, "..", "support"))
from require import missing_data, missing_oracle  # noqa: E402

try:
    import h5py
except ImportError as e:  # the store's part is left out, and said at the end
    h5py, no_h5py = None, str(e)

exe, work, shared = (os.path.abspath(a) for a in sys.argv[1:4])
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
failures = []


def run(args, cwd=work):
    r = subprocess.run(args, capture_output=True, text=True, cwd=cwd, timeout=300)
    if r.returncode != 0:
        print("FAIL %s: exit %d\n%s%s" % (" ".join(args), r.returncode, r.stdout, r.stderr))
        sys.exit(1)
    return r.stdout


def table(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], rows[1:]


def same_value(a, b):
    if a == b:
        return True
    try:
        return float(a) == float(b)
    except ValueError:
        return False


def close_seconds(a, b):
    """Two times in seconds as k / rate and k * (1 / rate): within 2 ulps."""
    if same_value(a, b):
        return True
    try:
        x, y = float(a), float(b)
    except ValueError:
        return False
    return abs(x - y) <= 2 * math.ulp(max(abs(x), abs(y)))


def text(v):
    """A store value as the CSV writers write it: integers as integers, floats by repr
    (the shortest round trip, as io::format_double), NaN empty, strings decoded."""
    if isinstance(v, bytes):
        return v.decode()
    if hasattr(v, "item"):
        v = v.item()
    if isinstance(v, float):
        return "" if math.isnan(v) else repr(v)
    return str(v)


def compare_store_series(what, cli_csv, store, key, skip):
    """Every column of the command's table (but `skip`) is a /series dataset of the store,
    same values row by row."""
    if h5py is None:
        return
    ch, crows = table(cli_csv)
    with h5py.File(store, "r") as f:
        for name in ch:
            if name in skip or name == key or name == "file":
                continue
            if "series/" + name not in f:
                failures.append("%s: column %s of the command is not /series/%s in the store (%s)"
                                % (what, name, name, ",".join(f["series"])))
                continue
            v = f["series/" + name][:]
            if len(v) != len(crows):
                failures.append("%s: /series/%s has %d values, the command %d rows" % (what, name, len(v), len(crows)))
                continue
            ci = ch.index(name)
            for k, (cr, x) in enumerate(zip(crows, v)):
                if not same_value(cr[ci], text(x)):
                    failures.append("%s: %s row %d: command %r, store %r" % (what, name, k, cr[ci], text(x)))
                    break


def compare_series(what, cli_csv, export_csv, key, skip):
    """Every column of the command's table (but `skip`) is in the export, same values."""
    ch, crows = table(cli_csv)
    eh, erows = table(export_csv)
    if len(crows) != len(erows):
        failures.append("%s: %d rows from the command, %d in the export" % (what, len(crows), len(erows)))
        return
    ek = eh.index(key)
    for name in ch:
        if name in skip:
            continue
        if name not in eh:
            failures.append("%s: column %s of the command is not in the export's series.csv (%s)"
                            % (what, name, ",".join(eh)))
            continue
        ci, ei = ch.index(name), eh.index(name)
        for cr, er in zip(crows, erows):
            if not same_value(cr[ch.index(key)], er[ek]):
                failures.append("%s: row %s of the command is row %s of the export" % (what, cr[0], er[ek]))
                return
            if not same_value(cr[ci], er[ei]):
                failures.append("%s: %s at %s %s: command %r, export %r" % (what, name, key, er[ek], cr[ci], er[ei]))
                break


def compare_diagram(what, cli_csv, export_csv, frame, columns=None):
    """The command's diagram table is the export's rows of that frame, frame column out
    (only their first `columns` columns when given)."""
    ch, crows = table(cli_csv)
    eh, erows = table(export_csv)
    if "frame" not in eh:
        failures.append("%s: the export's diagrams.csv has no frame column (%s)" % (what, ",".join(eh)))
        return
    fi = eh.index("frame")
    mine = [r[:fi] + r[fi + 1:] for r in erows if r[fi] == str(frame)]
    eh = eh[:fi] + eh[fi + 1:]
    if columns is not None:
        ch, eh = ch[:columns], eh[:columns]
        crows, mine = [r[:columns] for r in crows], [r[:columns] for r in mine]
    if ch != eh:
        failures.append("%s: diagram columns %s from the command, %s in the export (without frame)"
                        % (what, ",".join(ch), ",".join(eh)))
        return
    if len(mine) != len(crows):
        failures.append("%s: frame %d has %d points from the command, %d in the export"
                        % (what, frame, len(crows), len(mine)))
        return
    for k, (x, y) in enumerate(zip(crows, mine)):
        if len(x) != len(y) or not all(same_value(u, v) for u, v in zip(x, y)):
            failures.append("%s: frame %d row %d: command %s, export %s" % (what, frame, k, x, y))
            return


def compare_correlation(x, y, series_csv, store, export_dir, max_lag, surrogates, rate):
    """xcorr of the command's columns x, y against the run's store and its export."""
    what = "correlation %s:%s" % (x, y)
    h, rows = table(series_csv)
    xi, yi = h.index(x), h.index(y)
    start = 0  # the leading rows where either is undefined, as a run trims them
    while start < len(rows) and (rows[start][xi] == "" or rows[start][yi] == ""):
        start += 1
    pair = "pair_%s_%s.csv" % (x, y)
    with open(os.path.join(work, pair), "w") as f:
        f.write("%s,%s\n" % (x, y))
        for r in rows[start:]:
            f.write("%s,%s\n" % (r[xi], r[yi]))
    lags, peak = "xcorr_%s_%s.csv" % (x, y), "peak_%s_%s.csv" % (x, y)
    run([exe, "xcorr", pair, pair, "--x-column", x, "--y-column", y, "--max-lag", str(max_lag),
         "--rate", str(rate), "--surrogates", str(surrogates), "--peak", peak, "--out", lags])
    lh, lrows = table(os.path.join(work, lags))
    ph, prow = table(os.path.join(work, peak))
    prow = prow[0]
    name = "%s__%s" % (x, y)

    def same(col, a, b):
        return close_seconds(a, b) if col.endswith("_seconds") else same_value(a, b)

    # the export: correlation_X__Y.csv is the per-lag table, correlations.csv's row the summary
    eh, erows = table(os.path.join(export_dir, "correlation_%s.csv" % name))
    if eh != lh:
        failures.append("%s: per-lag columns %s from xcorr, %s in the export" % (what, ",".join(lh), ",".join(eh)))
    elif len(erows) != len(lrows):
        failures.append("%s: %d lags from xcorr, %d in the export" % (what, len(lrows), len(erows)))
    else:
        for a, b in zip(lrows, erows):
            if not all(same(c, u, v) for c, u, v in zip(lh, a, b)):
                failures.append("%s: xcorr row %s, export row %s" % (what, a, b))
                break
    sh, srows = table(os.path.join(export_dir, "correlations.csv"))
    if sh != ["x", "y"] + ph + ["error"]:
        failures.append("%s: correlations.csv's columns %s are not x,y, xcorr --peak's %s, error"
                        % (what, ",".join(sh), ",".join(ph)))
    else:
        mine = [r for r in srows if r[:2] == [x, y]]
        if len(mine) != 1:
            failures.append("%s: %d rows of correlations.csv for the pair" % (what, len(mine)))
        elif not all(same(c, u, v) for c, u, v in zip(ph, prow, mine[0][2:-1])) or mine[0][-1] != "":
            failures.append("%s: xcorr --peak %s, correlations.csv %s" % (what, prow, mine[0]))
    # the store: the same datasets and the summary as attributes of the same names
    if h5py is None:
        return
    with h5py.File(store, "r") as f:
        g = f["correlation/" + name]
        for k, col in enumerate(lh):
            if col not in g:
                failures.append("%s: per-lag column %s is not a dataset of /correlation/%s (%s)"
                                % (what, col, name, ",".join(g)))
                continue
            v = [text(t) for t in g[col][:]]
            if len(v) != len(lrows) or not all(same(col, r[k], t) for r, t in zip(lrows, v)):
                failures.append("%s: /correlation/%s/%s differs from xcorr's column" % (what, name, col))
        for col, want in zip(ph, prow):
            if col not in g.attrs:
                failures.append("%s: summary field %s is not an attribute of /correlation/%s (%s)"
                                % (what, col, name, ",".join(sorted(g.attrs))))
            elif not same(col, want, text(g.attrs[col])):
                failures.append("%s: %s: xcorr %r, store %r" % (what, col, want, text(g.attrs[col])))


# ---- images: the demo's frames, raw ----
run([exe, "demo", "--out", os.path.join(work, "demo"), "--frames", "60", "--quiet"])
frames = os.path.join(work, "demo", "frames")
raw = ["--threshold", "none", "--rescale", "none", "--close-radius", "0"]
run([exe, "series", "images", frames] + raw + ["--w2", "--threads", "2", "--out", "series.csv"])
with open(os.path.join(work, "images.toml"), "w") as f:
    f.write('[run]\nstore = "images.h5"\n\n[frames]\nsource = "%s/"\nrate = 30.0\n\n'
            '[preprocess]\nthreshold = "none"\nrescale = "none"\nclose_radius = 0\n\n'
            '[compute]\ndims = [0, 1]\nmeasures = ["tp", "count", "mean_lifespan"]\nw2 = [0, 1]\n\n'
            '[correlate]\npairs = ["tp0:tp1", "n1:w2_0"]\nmax_lag = 12\nsurrogates = 19\n' % frames)
run([exe, "run", "images.toml", "--quiet"])
run([exe, "export", "images.h5", "--out", "images_export"])
compare_series("images series", os.path.join(work, "series.csv"),
               os.path.join(work, "images_export", "series.csv"), "frame", {"width", "height"})
compare_store_series("images series", os.path.join(work, "series.csv"), os.path.join(work, "images.h5"),
                     "frame", {"width", "height"})
for x, y in (("tp0", "tp1"), ("n1", "w2_0")):
    compare_correlation(x, y, os.path.join(work, "series.csv"), os.path.join(work, "images.h5"),
                        os.path.join(work, "images_export"), 12, 19, 30)
# A store written before the correlation table was declared once (93d2f8e) names three
# summary attributes otherwise: export (and the report, through the same reader) must
# still read it, to the same table.
if h5py is not None:
    shutil.copy(os.path.join(work, "images.h5"), os.path.join(work, "former.h5"))
    with h5py.File(os.path.join(work, "former.h5"), "r+") as f:
        for g in f["correlation"].values():
            for new, old in (("white_noise_band", "white_band"), ("white_noise_band_all_lags", "white_band_all_lags"),
                             ("surrogate", "surrogate_kind")):
                if new in g.attrs:  # the same value, stored as the same HDF5 type
                    g.attrs.create(old, g.attrs[new], dtype=g.attrs.get_id(new).dtype)
                    del g.attrs[new]
    run([exe, "export", "former.h5", "--out", "former_export"])
    for name in ("correlations.csv", "correlation_tp0__tp1.csv"):
        if table(os.path.join(work, "former_export", name)) != table(os.path.join(work, "images_export", name)):
            failures.append("a store with the former attribute names exports another %s" % name)
names = sorted(n for n in os.listdir(frames) if n.endswith(".png"))
for k in (0, 7, 59):
    out = "diagram_%d.csv" % k
    run([exe, "diagram", "image", os.path.join(frames, names[k]), "--dims", "0,1", "--out", out])
    compare_diagram("images diagram", os.path.join(work, out), os.path.join(work, "images_export", "diagrams.csv"), k)

# ---- DEM: the shared B_shear dumps ----
dem = os.path.join(shared, "dem", "B_shear")
atoms, contacts = (os.path.join(dem, "B_shear_%s.dump" % n) for n in ("particles", "contacts"))
if not (os.path.exists(atoms) and os.path.exists(contacts)):
    for f in failures:
        print("FAIL " + f)
    if failures:
        sys.exit(1)
    missing_data("the B_shear dumps in %s (the DEM half of this test)" % dem)
cols = "id1=2,id2=3,fn=5,fnx=6,fny=7,fnz=8,ftx=9,fty=10,ftz=11,ft=12"
src = ["--atoms", atoms, "--contacts", contacts, "--columns", cols]
run([exe, "series", "dem"] + src + ["--w2", "--out", "dem_series.csv"])
with open(os.path.join(work, "dem.toml"), "w") as f:
    f.write('[run]\nstore = "dem.h5"\n\n[dem]\natoms = "%s"\ncontacts = "%s"\ncolumns = "%s"\n\n'
            '[compute]\ndims = [0, 1]\nmeasures = ["tp", "count"]\nw2 = [0, 1]\n' % (atoms, contacts, cols))
run([exe, "run", "dem.toml", "--quiet"])
run([exe, "export", "dem.h5", "--out", "dem_export"])
compare_series("DEM series", os.path.join(work, "dem_series.csv"),
               os.path.join(work, "dem_export", "series.csv"), "timestep", set())
compare_store_series("DEM series", os.path.join(work, "dem_series.csv"), os.path.join(work, "dem.h5"),
                     "timestep", set())
for k in (0, 3):
    out = "dem_diagram_%d.csv" % k
    run([exe, "diagram", "dem"] + src + ["--frame", str(k), "--dims", "0,1", "--out", out])
    # The store keeps a DEM point's contact index, not its particle ids (birth_u, birth_v
    # of `diagram dem`): the points themselves are compared.
    compare_diagram("DEM diagram", os.path.join(work, out), os.path.join(work, "dem_export", "diagrams.csv"), k, 4)

for f in failures:
    print("FAIL " + f)
if failures:
    sys.exit(1)
if h5py is None:
    missing_oracle("python3-h5py for the store's part (%s); the commands and the export agree" % no_h5py)
print("ok: series, diagrams and correlations agree through the commands, the run's store and its export"
      " (images and DEM)")
