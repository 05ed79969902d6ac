"""The run keys whose effect is computed per frame (issue 16, item 2): two front ends, one
answer. A run with each key stores what the command-line option gives on the same input:
  dem.gravity, dem.kn + dem.elastic_model, dem.rattler_contacts, compute.slabs, slab_axis,
  slab_tp                              -> `measures dem` --gravity --kn --hertz
                                          --rattler-contacts --slabs --slab-axis --slab-tp
                                          (every stored classical series, frame by frame);
  compute.floor                        -> `diagram dem --floor`, `diagram image --floor`
                                          (each frame's diagram, as multisets);
  compute.essentials_separately        -> `distance --essentials-separately` (w2 series);
  compute.cycles_dims                  -> the cycles of the dims asked for only, the same as
                                          without the key in those dims;
  frames.timestamps                    -> `series images --timestamps` (the time column);
  preprocess.rescale_range             -> `series images --rescale global --rescale-range`;
  preprocess.gradient                  -> `series images --gradient` (G^2 as the filtration).
usage: run_keys_test.py FORCESCAPE WORK_DIR"""
import csv
import math
import os
import random
import shutil
import subprocess
import sys

import h5py

exe, work = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
fails = []


def check(ok, msg):
    if not ok:
        fails.append(msg)
        print("FAIL: " + msg)


def run(args, ok=True):
    r = subprocess.run([exe] + args, capture_output=True, text=True, cwd=work)
    if ok:
        check(r.returncode == 0, "%s: exit %d: %s" % (" ".join(args[:3]), r.returncode, r.stderr.strip()[-600:]))
    return r


sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from tiny_png import png  # noqa: E402  (an 8-bit grey PNG, no dependencies)


def num(text):
    return float("nan") if text == "" else float(text)


def same(a, b):
    return (math.isnan(a) and math.isnan(b)) or a == b


def diagram_rows(path):  # multiset of (dim, birth, death, essential) of a diagram CSV
    with open(path) as f:
        return sorted((int(r["dim"]), float(r["birth"]), float(r["death"]), int(r["essential"]))
                      for r in csv.DictReader(f))


def stored_diagram(f, frame, dims):
    out = []
    for dim in dims:
        g = f["diagrams/dim%d" % dim]
        off = g["offsets"][:]
        a, b = off[frame], off[frame + 1]
        ess = g["essential"][a:b] if "essential" in g else [0] * (b - a)
        out += [(dim, float(x), float(y), int(e)) for x, y, e in zip(g["birth"][a:b], g["death"][a:b], ess)]
    return sorted(out)


def write(name, text):
    with open(os.path.join(work, name), "w") as f:
        f.write(text)
    return os.path.join(work, name)


# ---- inputs -------------------------------------------------------------------------
# A 2D packing of 40 disks over 5 frames (seeded), its contacts with normal forces, and
# one light contact per frame below the floor used further down.
rng = random.Random(16)
atoms, contacts = [], []
pos = [(rng.uniform(0.5, 9.5), rng.uniform(0.5, 9.5), rng.uniform(0.4, 0.7)) for _ in range(40)]
for step in range(5):
    pos = [(x + rng.uniform(-0.05, 0.05), y + rng.uniform(-0.05, 0.05), r) for x, y, r in pos]
    rows = ["%d %d %r %r 0 %r" % (i + 1, 2 if i < 3 else 1, x, y, r) for i, (x, y, r) in enumerate(pos)]
    atoms.append("ITEM: TIMESTEP\n%d\nITEM: NUMBER OF ATOMS\n40\nITEM: BOX BOUNDS ff ff ff\n0 10\n0 10\n-1 1\n"
                 "ITEM: ATOMS id type x y z radius\n%s\n" % (step * 100, "\n".join(rows)))
    pairs = []
    for i in range(40):
        for j in range(i + 1, 40):
            (xi, yi, ri), (xj, yj, rj) = pos[i], pos[j]
            d = math.hypot(xi - xj, yi - yj)
            if d < ri + rj:
                pairs.append("%d %d %r" % (i + 1, j + 1, round(1 + 40 * (ri + rj - d), 3)))
    contacts.append("ITEM: TIMESTEP\n%d\nITEM: NUMBER OF ENTRIES\n%d\nITEM: BOX BOUNDS ff ff ff\n0 10\n0 10\n-1 1\n"
                    "ITEM: ENTRIES a b fn\n%s\n" % (step * 100, len(pairs), "\n".join(pairs)))
write("a.dump", "".join(atoms))
write("c.dump", "".join(contacts))
os.makedirs(work + "/frames")
noise = [[rng.randrange(40) for _ in range(40)] for _ in range(36)]  # peaks of unequal heights
for k in range(6):
    png("%s/frames/f%02d.png" % (work, k), 40, 36,
        lambda x, y, k=k: min(255, int(120 + 90 * math.sin(0.35 * x + 0.2 * k) * math.cos(0.3 * y - 0.15 * k)) % 256 +
                          noise[y][(x + k) % 40]))
stamps = write("stamps.txt", "time\n" + "".join("%r\n" % (0.5 * k + 0.01 * k * k) for k in range(6)))

DEM = '[run]\nstore = "%s"\n[dem]\natoms = "a.dump"\ncontacts = "c.dump"\ncolumns = "id1=1,id2=2,fn=3"\n'
IMG = ('[run]\nstore = "%s"\n[frames]\nsource = "frames/"\n[preprocess]\nthreshold = "none"\nrescale = "none"\n'
       'close_radius = 0\n')

# ---- the classical measures' options and the slabs: `measures dem` ------------------
desc = write("m.toml", DEM % "m.h5" + "kn = 50\nelastic_model = \"hertz\"\ngravity = [0, -9.81]\nrattler_contacts = 3\n"
             "wall_types = [2]\n[compute]\ndims = [0, 1]\nclassical = true\nslabs = 3\nslab_axis = \"x\"\nslab_tp = true\n")
run(["run", desc, "--quiet"])
out = os.path.join(work, "m.csv")
run(["measures", "dem", "--atoms", "a.dump", "--contacts", "c.dump", "--columns", "id1=1,id2=2,fn=3", "--kn", "50",
     "--hertz", "--gravity", "0,-9.81", "--rattler-contacts", "3", "--wall-types", "2", "--slabs", "3",
     "--slab-axis", "x", "--slab-tp", "--out", out])
with open(out) as fcsv:
    rows = list(csv.DictReader(fcsv))
with h5py.File(os.path.join(work, "m.h5"), "r") as f:
    names = sorted(f["series"].keys())
    for must in ("pe_grav", "pe_elastic", "n_rattlers", "c_star", "slab0_n_particles", "slab2_coordination",
                 "slab1_tp0", "slab2_tp1"):
        check(must in names, "the run stores %s (it has %s)" % (must, ", ".join(names)))
    compared = 0
    for name in names:
        if name not in rows[0] or name.startswith("tp") or name.startswith("n0") or name.startswith("n1"):
            continue
        v = f["series/" + name][:]
        check(len(v) == len(rows), "%s: %d frames stored, measures wrote %d rows" % (name, len(v), len(rows)))
        for k, row in enumerate(rows[:len(v)]):
            if not same(float(v[k]), num(row[name])):
                check(False, "%s at frame %d: run %r, measures %r" % (name, k, float(v[k]), row[name]))
                break
        compared += 1
    check(compared >= 20, "only %d classical series compared" % compared)
    check(float(f["series/pe_elastic"][0]) > 0 and float(f["series/pe_grav"][0]) != 0,
          "pe_elastic and pe_grav are computed (not 0): %r %r" % (f["series/pe_elastic"][0], f["series/pe_grav"][0]))

# ---- compute.floor: `diagram dem --floor`, `diagram image --floor` -------------------
desc = write("f.toml", DEM % "f.h5" + "[compute]\ndims = [0, 1]\nfloor = 2.5\n")
run(["run", desc, "--quiet"])
with h5py.File(os.path.join(work, "f.h5"), "r") as f:
    for k in range(5):
        o = os.path.join(work, "fd%d.csv" % k)
        run(["diagram", "dem", "--atoms", "a.dump", "--contacts", "c.dump", "--columns", "id1=1,id2=2,fn=3",
             "--frame", str(k), "--floor", "2.5", "--out", o])
        want = diagram_rows(o)
        check(stored_diagram(f, k, [0, 1]) == want, "dem frame %d with floor 2.5: the run's diagram is diagram dem's" % k)
        check(all(d >= 2.5 for _, _, d, _ in want) and any(e for *_, e in want), "dem frame %d: the floor is used" % k)
desc = write("fi.toml", IMG % "fi.h5" + "[compute]\ndims = [0, 1]\nfloor = 150\nw2 = [0]\nessentials_separately = true\n")
run(["run", desc, "--quiet"])
with h5py.File(os.path.join(work, "fi.h5"), "r") as f:
    w2 = f["series/w2_0"][:]
    differ = 0
    for k in range(6):
        o = os.path.join(work, "fi%d.csv" % k)
        run(["diagram", "image", "frames/f%02d.png" % k, "--floor", "150", "--out", o])
        check(stored_diagram(f, k, [0, 1]) == diagram_rows(o), "image frame %d with floor 150: the run's is diagram image's" % k)
        if k > 0:  # compute.essentials_separately: distance --essentials-separately
            d = run(["distance", os.path.join(work, "fi%d.csv" % (k - 1)), o, "--dim", "0", "--essentials-separately"])
            check(same(float(w2[k]), float(d.stdout.strip())),
                  "w2_0 at frame %d: run %r, distance --essentials-separately %s" % (k, w2[k], d.stdout.strip()))
            plain = run(["distance", os.path.join(work, "fi%d.csv" % (k - 1)), o, "--dim", "0"])
            differ += float(plain.stdout) != float(d.stdout)
    check(differ > 0, "the option changes no W2 here: essentials_separately is untested")

# ---- compute.cycles_dims --------------------------------------------------------------
for name, extra in (("c_all", ""), ("c_one", "cycles_dims = [1]\n")):
    desc = write(name + ".toml", IMG % (name + ".h5") + "[compute]\ndims = [0, 1]\ncycles = 2\n" + extra)
    run(["run", desc, "--quiet"])
with h5py.File(os.path.join(work, "c_all.h5"), "r") as a, h5py.File(os.path.join(work, "c_one.h5"), "r") as b:
    check(sorted(b["cycles"].keys()) == ["dim1"] and sorted(a["cycles"].keys()) == ["dim0", "dim1"],
          "cycles_dims = [1]: only /cycles/dim1 (%s; without it %s)" % (list(b["cycles"].keys()), list(a["cycles"].keys())))
    for col in a["cycles/dim1"].keys():
        check((a["cycles/dim1/" + col][:] == b["cycles/dim1/" + col][:]).all(), "cycles/dim1/%s: the same as without the key" % col)

# ---- frames.timestamps and preprocess.rescale_range: `series images` ------------------
desc = write("t.toml", IMG.replace('rescale = "none"', 'rescale = "global"\nrescale_range = [20, 200]') % "t.h5" +
             "[compute]\ndims = [0, 1]\n")
desc_text = open(desc).read().replace('source = "frames/"\n', 'source = "frames/"\ntimestamps = "stamps.txt"\n')
write("t.toml", desc_text)
run(["run", desc, "--quiet"])
out = os.path.join(work, "t.csv")
run(["series", "images", "frames", "--threshold", "none", "--rescale", "global", "--rescale-range", "20,200",
     "--close-radius", "0", "--timestamps", stamps, "--previews", "0", "--out", out])
with open(out) as fcsv:
    rows = list(csv.DictReader(fcsv))
with h5py.File(os.path.join(work, "t.h5"), "r") as f:
    t = f["frames/time"][:]
    check([float(x) for x in t] == [float(r["time"]) for r in rows], "frame times: run %s, series images %s" %
          (list(t), [r["time"] for r in rows]))
    for s in ("tp0", "tp1", "n0", "n1"):
        check([float(x) for x in f["series/" + s][:]] == [float(r[s]) for r in rows], "%s: the run's is series images'" % s)
    check((f["run"].attrs["global_lo"], f["run"].attrs["global_hi"]) == (20, 200),
          "the given range is the store's: %r" % dict(f["run"].attrs))
    rr = run(["series", "images", "frames", "--threshold", "none", "--rescale", "global", "--close-radius", "0",
              "--previews", "0", "--out", os.path.join(work, "t2.csv")])
    with open(os.path.join(work, "t2.csv")) as fcsv:
        other = [float(r["tp0"]) for r in csv.DictReader(fcsv)]
    check(other != [float(x) for x in f["series/tp0"][:]], "the range changes tp0 here (else untested)")

# ---- preprocess.gradient: `series images --gradient` -----------------------------------
desc = write("g.toml", (IMG % "g.h5").replace("close_radius = 0\n", "close_radius = 0\ngradient = true\n") +
             "[compute]\ndims = [0, 1]\ncycles = 1\n")
run(["run", desc, "--quiet"])
out = os.path.join(work, "g.csv")
run(["series", "images", "frames", "--threshold", "none", "--rescale", "none", "--close-radius", "0", "--gradient",
     "--previews", "0", "--out", out])
with open(out) as fcsv:
    rows = list(csv.DictReader(fcsv))
with h5py.File(os.path.join(work, "g.h5"), "r") as f, h5py.File(os.path.join(work, "c_all.h5"), "r") as plain:
    for s in ("tp0", "tp1", "n0", "n1"):
        check([float(x) for x in f["series/" + s][:]] == [float(r[s]) for r in rows], "gradient %s: the run's is series images'" % s)
    check(list(f["series/tp0"][:]) != list(plain["series/tp0"][:]), "the gradient changes tp0 (else untested)")
    check(f["cycles/dim0/offsets"][-1] > 0, "cycles on the G^2 field are stored")

if fails:
    print("%d failure(s)" % len(fails))
    sys.exit(1)
print("run_keys: all checks passed")
