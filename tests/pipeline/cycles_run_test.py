#!/usr/bin/env python3
"""[compute] cycles = K in a run (docs/representatives.md), read back with h5py:
  * /cycles/dimD holds, for every frame, exactly the K most persistent classes of dim D
    (lifespan desc, ties in diagram order), each class's rows consecutive;
  * every dim-1 cycle has boundary zero mod 2 and passes by its birth pixel; every dim-0
    cluster contains its birth pixel, not its death pixel, and is 8-connected;
    DEM (../shared/data B_shear, skipped visibly without it): every loop has even degree
    at every particle, the particles are the contacts' ends;
  * the run killed at a sample of its crash points (FORCESCAPE_CRASH_POINT, docs/store.md)
    and resumed gives the uninterrupted run's bytes; the same run twice, too;
  * a second look (an analysis key changed) keeps /cycles as it was;
  * the report draws them; bad keys are one line naming the line.
Usage: cycles_run_test.py FORCESCAPE WORKDIR SHARED_DATA
"""
import os
import re
import shutil
import signal
import subprocess
import sys
from collections import Counter

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import dem_frames  # noqa: E402
from require import missing_oracle  # noqa: E402

try:
    import h5py
    import numpy as np
except ImportError as e:
    missing_oracle("h5py/numpy for /usr/bin/python3 (%s)" % e)

exe, work, shared = sys.argv[1], sys.argv[2], sys.argv[3]
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
failures = []


def check(cond, what):
    if not cond:
        failures.append(what)
        print("FAIL:", what, flush=True)


def run(desc, *extra, env=None):
    e = dict(os.environ)
    e.pop("FORCESCAPE_CRASH_POINT", None)
    e.update(env or {})
    return subprocess.run([exe, "run", desc, "--quiet", "--threads", "2", *extra], capture_output=True, text=True,
                          env=e, timeout=300)


def clean(store):
    for suffix in ("", ".journal", ".partial", ".lock", ".journal.tmp"):
        if os.path.exists(store + suffix):
            os.remove(store + suffix)


def frame_points(f, dim, j):
    g = f["diagrams/dim%d" % dim]
    a, b = g["offsets"][j], g["offsets"][j + 1]
    return [(g["birth"][k], g["death"][k], g["birth_cell"][k], g["death_cell"][k], g["essential"][k])
            for k in range(a, b)]


def top_k(points, k):
    return sorted(sorted(range(len(points)), key=lambda i: (-(points[i][0] - points[i][1]), i))[:k])


def check_image_store(path, k, label):
    f = h5py.File(path, "r")
    width = int(f["frames"].attrs["width"])
    frames = int(f["frames"].attrs["frames_done"])
    n_classes = Counter()
    for dim in (0, 1):
        g = f["cycles/dim%d" % dim]
        last = "length" if dim == 0 else "axis"  # dim 0: runs of pixels along x
        off, point, x, y, axis = (g[c][:] for c in ("offsets", "point", "x", "y", last))
        check(len(off) == frames + 1, f"{label}: dim {dim}: {len(off)} offsets for {frames} frames")
        for j in range(frames):
            a, b = off[j], off[j + 1]
            pts = frame_points(f, dim, j)
            ids = point[a:b]
            classes = [int(v) for i, v in enumerate(ids) if i == 0 or ids[i - 1] != v]
            check(classes == top_k(pts, k), f"{label}: frame {j} dim {dim}: classes {classes}, want {top_k(pts, k)}")
            check(len(set(classes)) == len(classes), f"{label}: frame {j} dim {dim}: a class's rows are not consecutive")
            n_classes[dim] += len(classes)
            for c in classes:
                sel = ids == c
                cx, cy, ca = x[a:b][sel], y[a:b][sel], axis[a:b][sel]
                bcell, dcell, ess = pts[c][2], pts[c][3], pts[c][4]
                bx, by = bcell % width, bcell // width
                if dim == 0:
                    check(bool((ca >= 1).all()), f"{label}: frame {j} class {c}: a run of no pixels")
                    px = {(u + i, v) for u, v, w in zip(cx.tolist(), cy.tolist(), ca.tolist()) for i in range(w)}
                    check(len(px) == int(ca.sum()), f"{label}: frame {j} class {c}: runs overlap")
                    check(all(u + w <= width for u, w in zip(cx.tolist(), ca.tolist())), f"{label}: frame {j} class {c}: a run past the frame")
                    check((bx, by) in px, f"{label}: frame {j} class {c}: birth pixel not in the cluster")
                    if not ess:
                        check((dcell % width, dcell // width) not in px, f"{label}: frame {j} class {c}: death pixel in the cluster")
                    seen, todo = {(bx, by)}, [(bx, by)]  # 8-connected
                    while todo:
                        u, v = todo.pop()
                        for du in (-1, 0, 1):
                            for dv in (-1, 0, 1):
                                q = (u + du, v + dv)
                                if q in px and q not in seen:
                                    seen.add(q)
                                    todo.append(q)
                    check(seen == px, f"{label}: frame {j} class {c}: the cluster is not connected")
                else:
                    check(bool(((ca == 0) | (ca == 1)).all()), f"{label}: frame {j} class {c}: dim-1 rows are not edges")
                    deg = Counter()
                    for u, v, w in zip(cx.tolist(), cy.tolist(), ca.tolist()):
                        deg[(u, v)] += 1
                        deg[(u + 1, v) if w == 0 else (u, v + 1)] += 1
                    check(all(d % 2 == 0 for d in deg.values()), f"{label}: frame {j} class {c}: boundary not zero mod 2")
                    near = {(bx + du, by + dv) for du in (0, 1) for dv in (0, 1)}
                    check(any(q in near for q in deg), f"{label}: frame {j} class {c}: the cycle does not pass by its birth pixel")
    check(n_classes[0] > 0 and n_classes[1] > frames, f"{label}: classes stored {dict(n_classes)}")
    f.close()
    return n_classes


# ---- images: the demo's inputs, chunk 4, cycles = 3
r = subprocess.run([exe, "demo", "--out", os.path.join(work, "img"), "--frames", "60", "--size", "48", "--quiet"],
                   capture_output=True, text=True)
if r.returncode != 0:
    sys.exit("demo failed: " + r.stderr)
d = os.path.join(work, "img")
text = open(os.path.join(d, "demo.toml")).read()
text = text.replace('store = "demo.h5"', 'store = "cyc.h5"').replace("chunk = 32", "chunk = 4")
text = re.sub(r"^(change_maps|change_block|tracks|cycles) *=.*\n", "", text, flags=re.M)  # the demo's own
text = text.replace("[compute]\n", "[compute]\ncycles = 3\n", 1).replace("surrogates = 99", "surrogates = 9")
desc = os.path.join(d, "cyc.toml")
open(desc, "w").write(text)
store = os.path.join(d, "cyc.h5")
r = run(desc)
check(r.returncode == 0, "images: run failed: " + r.stderr.strip())
ref = open(store, "rb").read()
n = check_image_store(store, 3, "images")
print("images: classes stored", dict(n), flush=True)
report = open(os.path.join(d, "report.html")).read() if os.path.exists(os.path.join(d, "report.html")) else ""
check("<h2>Representative cycles</h2>" in report, "images: the report has no cycles section")

clean(store)
r = run(desc, env={"FORCESCAPE_CRASH_POINT": "list"})
points = len(re.findall(r"^crash point \d+:", r.stderr, re.M))
check(r.returncode == 0 and open(store, "rb").read() == ref, "images: the same run twice gave different stores")
tried = 0
for point in sorted(set(range(1, points + 1, max(1, points // 12))) | {points}):
    clean(store)
    r = run(desc, env={"FORCESCAPE_CRASH_POINT": str(point)})
    if r.returncode != -signal.SIGKILL:
        check(False, f"images: crash point {point} not reached (exit {r.returncode})")
        continue
    r = run(desc)
    tried += 1
    check(r.returncode == 0 and open(store, "rb").read() == ref, f"images: resumed after crash point {point}: store differs")
print(f"images: {tried} of {points} crash points tried, resumed stores compared", flush=True)

# a second look: an analysis key changed, the frames (and their cycles) reused
text2 = re.sub(r"max_lag = \d+", "max_lag = 7", text)
check(text2 != text, "images: no max_lag key to change")
open(desc, "w").write(text2)
r = run(desc)
check(r.returncode == 0, "images: second look failed: " + r.stderr.strip())
open(os.path.join(d, "ref.h5"), "wb").write(ref)
with h5py.File(store, "r") as a, h5py.File(os.path.join(d, "ref.h5"), "r") as b:
    for dim in (0, 1):
        for c in ("offsets", "point", "x", "y", "length" if dim == 0 else "axis"):
            key = "cycles/dim%d/%s" % (dim, c)
            check(np.array_equal(a[key][:], b[key][:]), f"images: second look changed {key}")

# bad keys: one line naming the description's line
for bad, msg in ((text.replace("cycles = 3", "cycles = -1"), "must be in 0.."),
                 (text.replace("cycles = 3", "cycles = true"), "cycles")):
    open(desc, "w").write(bad)
    clean(store)
    r = run(desc)
    err = r.stderr.strip().splitlines()
    check(r.returncode != 0 and len(err) == 1 and msg in err[0] and "cyc.toml" in err[0],
          f"images: bad key: exit {r.returncode}, {r.stderr.strip()!r}")
    check(not os.path.exists(store), "images: a store was left by a bad description")

# ---- DEM: the real B_shear dumps
src = os.path.join(shared, "dem", "B_shear")
if not os.path.isdir(src):
    if os.environ.get("FORCESCAPE_REQUIRE_DATA", "") not in ("", "0"):
        check(False, "shared data not found: " + src)
    else:
        print("SKIPPED: shared data not found: %s (DEM case)" % src)
else:
    dd = os.path.join(work, "dem")
    os.makedirs(dd)
    for name in ("B_shear_particles.dump", "B_shear_contacts.dump"):
        shutil.copy(os.path.join(src, name), dd)
    dem_desc = os.path.join(dd, "c.toml")
    base = ('[run]\nstore = "dem.h5"\nchunk = 4\n' + dem_frames.B_SHEAR_DEM + 'rate = 10.0\n'
            '[compute]\ndims = [0, 1]\nmeasures = ["tp", "count"]\ncycles = 2\n')
    open(dem_desc, "w").write(base)
    r = run(dem_desc)
    check(r.returncode == 0, "dem: run failed: " + r.stderr.strip())
    if r.returncode == 0:
        with h5py.File(os.path.join(dd, "dem.h5"), "r") as f:
            frames = int(f["frames"].attrs["frames_done"])
            loops = 0
            for dim in (0, 1):
                g = f["cycles/dim%d" % dim]
                off, point, u, v = (g[c][:] for c in ("offsets", "point", "u", "v"))
                for j in range(frames):
                    a, b = off[j], off[j + 1]
                    pts = frame_points(f, dim, j)
                    ids = point[a:b]
                    classes = [int(x) for i, x in enumerate(ids) if i == 0 or ids[i - 1] != x]
                    check(classes == top_k(pts, 2), f"dem: frame {j} dim {dim}: classes {classes}")
                    for c in classes:
                        sel = ids == c
                        cu, cv = u[a:b][sel].tolist(), v[a:b][sel].tolist()
                        contacts = [(p, q) for p, q in zip(cu, cv) if q >= 0]
                        parts = sorted(p for p, q in zip(cu, cv) if q < 0)
                        check(parts == sorted({x for e in contacts for x in e}), f"dem: frame {j} class {c}: particles")
                        check(len(contacts) >= (3 if dim == 1 else 1), f"dem: frame {j} class {c}: {len(contacts)} contacts")
                        if dim == 1:
                            loops += 1
                            deg = Counter(x for e in contacts for x in e)
                            check(all(x % 2 == 0 for x in deg.values()), f"dem: frame {j} class {c}: boundary not zero mod 2")
            print(f"dem: {frames} frames, {loops} loops checked", flush=True)
    open(dem_desc, "w").write(base.replace("dims = [0, 1]", "dims = [2]"))
    clean(os.path.join(dd, "dem.h5"))
    r = run(dem_desc)
    err = r.stderr.strip().splitlines()
    check(r.returncode != 0 and len(err) == 1 and "representative cycles" in err[0],
          f"dem: cycles with dims = [2]: exit {r.returncode}, {r.stderr.strip()!r}")

print(f"{0 if failures else 1} passed, {len(failures)} failed")
sys.exit(1 if failures else 0)
