"""Each output table is the same table through every path that writes it (issue 15, item 2).

The per-frame series and the diagrams, written by the commands and by a run's store read
back through `forcescape export`, on the same inputs with the same settings:
- images: `series images` (raw frames, --w2) and a run's series.csv share their columns
  by name, and every shared column holds the same values; `diagram image` of a frame and
  the run's diagrams.csv rows of that frame (its frame column left out) are the same
  table: the same header, the same rows in the same order;
- DEM, on ../shared/data's B_shear dumps: the same for `series dem --w2` and
  `diagram dem --frame K` against a DEM run.
A column that one path names differently (mean_lifespan0 against life0) or places in
other terms (pixel x, y against a linear cell index) fails here. A DEM point's location is
the one difference left: the store keeps the contact's index (birth_cell), `diagram dem`
gives its two particle ids, so there the points (dim, birth, death, essential) are compared. The DEM part fails (does
not skip) without the data under FORCESCAPE_REQUIRE_DATA=1.

    tables_test.py FORCESCAPE WORKDIR SHARED_DATA
"""
import csv
import os
import shutil
import subprocess
import sys

here = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(here, "..", "support"))
from require import missing_data  # noqa: E402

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


# ---- images: the demo's frames, raw ----
run([exe, "demo", "--out", os.path.join(work, "demo"), "--frames", "60", "--quiet"])
frames = os.path.join(work, "demo", "frames")
raw = ["--threshold", "none", "--rescale", "none", "--close-radius", "0"]
run([exe, "series", "images", frames] + raw + ["--w2", "--threads", "2", "--out", "series.csv"])
with open(os.path.join(work, "images.toml"), "w") as f:
    f.write('[run]\nstore = "images.h5"\n\n[frames]\nsource = "%s/"\nrate = 30.0\n\n'
            '[preprocess]\nthreshold = "none"\nrescale = "none"\nclose_radius = 0\n\n'
            '[compute]\ndims = [0, 1]\nmeasures = ["tp", "count", "mean_lifespan"]\nw2 = [0, 1]\n' % frames)
run([exe, "run", "images.toml", "--quiet"])
run([exe, "export", "images.h5", "--out", "images_export"])
compare_series("images series", os.path.join(work, "series.csv"),
               os.path.join(work, "images_export", "series.csv"), "frame", {"width", "height"})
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
print("ok: series and diagrams agree through the commands and the run's export (images and DEM)")
