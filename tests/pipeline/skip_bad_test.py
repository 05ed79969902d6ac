"""frames.skip_bad (issue 16, the run key of `series images --skip-bad`): a run over frames
of which some are unreadable or of another size skips them, keeps their rows and says why.

Twelve 64x48 frames; frame 3 is a truncated PNG, frame 6 is 64x40, frame 9 is not a PNG.
  - without the key: the run stops at frame 3 with one line naming the file and frame;
  - with it: exit 0, one warning per skipped frame and one summary line; the store's
    /skipped lists frames 3, 6, 9 with reasons naming their files, /frames/skipped flags
    them; their measures are NaN and they have no points; W2 to and from them is NaN;
  - every other frame equals a run over the good frames alone (its diagram, measures, and
    W2 wherever both runs measure the same two frames), bit for bit;
  - killed at 12 crash points spread over the run and resumed: the same store, byte for byte;
  - a second look ([correlate] edited) recomputes no frame and gives the store a fresh run
    of the edited description gives (tests/pipeline/compare_stores.py);
  - the report (its preview frame a skipped one) and the export are written;
  - `series images --skip-bad` skips the same three frames.
usage: skip_bad_test.py FORCESCAPE WORK_DIR"""
import math
import os
import random
import shutil
import signal
import subprocess
import sys

import h5py
import numpy as np

exe, work = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
here = os.path.dirname(os.path.abspath(__file__))
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
fails = []


def check(ok, msg):
    if not ok:
        fails.append(msg)
        print("FAIL: " + msg)


def run(args, env=None):
    e = dict(os.environ)
    e.pop("FORCESCAPE_CRASH_POINT", None)
    e.update(env or {})
    return subprocess.run([exe] + args, capture_output=True, text=True, cwd=work, env=e)


sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from tiny_png import png  # noqa: E402  (an 8-bit grey PNG, no dependencies)


rng = random.Random(16)
BAD = {3: "truncated", 6: "size", 9: "text"}
for d in ("frames", "good"):
    os.makedirs(os.path.join(work, d))
for i in range(12):
    cx, cy = rng.uniform(10, 54), rng.uniform(8, 40)
    h = 40 if BAD.get(i) == "size" else 48
    pix = lambda x, y: min(255, int(200 * math.exp(-((x - cx) ** 2 + (y - cy) ** 2) / 90) + rng.randrange(40)))
    path = os.path.join(work, "frames", "f%03d.png" % i)
    png(path, 64, h, pix)
    if i not in BAD:
        shutil.copy(path, os.path.join(work, "good", "f%03d.png" % i))
    elif BAD[i] == "truncated":
        data = open(path, "rb").read()
        open(path, "wb").write(data[:len(data) // 2])
    elif BAD[i] == "text":
        open(path, "w").write("not an image\n")
GOOD = [i for i in range(12) if i not in BAD]
with open(os.path.join(work, "force.csv"), "w") as f:
    f.write("time,force\n" + "".join("%d,%.6f\n" % (i, math.sin(i / 2)) for i in range(12)))


def description(name, source, skip, pairs='["force:tp1", "force:w2_0"]', frame=None):
    return ('[run]\nname = "%s"\nstore = "%s.h5"\nreport = "%s.html"\nchunk = 4\n'
            '[frames]\nsource = "%s"\nrate = 1\n%s'
            '[preprocess]\nthreshold = "none"\nclose_radius = 0\n'
            '[compute]\ndims = [0, 1]\nw2 = [0, 1]\ntracks = true\nimage_measures = true\n'
            '[signals.force]\nfile = "force.csv"\ntime = "time"\ncolumn = "force"\n'
            '[correlate]\npairs = %s\nmax_lag = 3\n%s' %
            (name, name, name, source, "skip_bad = true\n" if skip else "", pairs,
             "[report]\nframe = %d\n" % frame if frame is not None else ""))


def write(name, text):
    open(os.path.join(work, name + ".toml"), "w").write(text)
    return name + ".toml"


def points(store, row):  # frame `row`'s stored points: per dim, its columns
    out = []
    for dim in (0, 1):
        off = store["/diagrams/dim%d/offsets" % dim]
        a, b = off[row], off[row + 1]
        out.append([store["/diagrams/dim%d/%s" % (dim, c)][a:b] for c in ("birth", "death", "birth_cell", "death_cell")])
    return out


# ---- without the key: one line, the first bad frame --------------------------------------
r = run(["run", write("strict", description("strict", "frames", False)), "--quiet"])
lines = r.stderr.strip().splitlines()
check(r.returncode == 1 and len(lines) == 1 and "f003.png" in lines[0] and "frame 3" in lines[0],
      "without skip_bad: exit 1, one line naming f003.png, frame 3 (%d, %r)" % (r.returncode, r.stderr))

# ---- with it ------------------------------------------------------------------------------
desc = write("skip", description("skip", "frames", True, frame=6))
r = run(["run", desc])
check(r.returncode == 0, "skip_bad: exit 0 (%d, %s)" % (r.returncode, r.stderr.strip()[-500:]))
warn = [l for l in r.stderr.splitlines() if "skipped: frames.skip_bad" in l]
check(len(warn) == 3 and all("f%03d.png" % i in warn[k] for k, i in enumerate(sorted(BAD))),
      "one warning per skipped frame, in frame order, naming its file (%r)" % warn)
check(any("3 of 12 frames skipped" in l for l in r.stderr.splitlines()), "the summary says 3 of 12 frames skipped")
ref = open(os.path.join(work, "skip.h5"), "rb").read()

with h5py.File(os.path.join(work, "skip.h5"), "r") as s:
    check(list(s["/skipped/frame"][:]) == sorted(BAD), "/skipped/frame = %r" % list(s["/skipped/frame"][:]))
    check(int(s["/skipped"].attrs["count"]) == 3, "/skipped count 3")
    reasons = [x.decode() for x in s["/skipped/reason"][:]]
    check(all("f%03d.png" % i in reasons[k] for k, i in enumerate(sorted(BAD))), "reasons name the files: %r" % reasons)
    check("truncated" in reasons[0] and "64x40" in reasons[1], "reasons say what is wrong: %r" % reasons[:2])
    flags = list(s["/frames/skipped"][:])
    check(flags == [1 if i in BAD else 0 for i in range(12)], "/frames/skipped flags %r" % flags)
    check(int(s["/frames"].attrs["width"]) == 64 and int(s["/frames"].attrs["height"]) == 48, "frame size 64x48")
    for name in ("tp0", "tp1", "n0", "mean_brightness", "mean_g2"):
        v = s["/series/" + name][:]
        check(all(math.isnan(v[i]) for i in BAD) and not any(math.isnan(v[i]) for i in GOOD),
              "%s: NaN exactly at the skipped frames (%r)" % (name, list(v)))
    w2 = s["/series/w2_0"][:]
    nan_w2 = {i for i in range(12) if math.isnan(w2[i])}
    check(nan_w2 == {0} | set(BAD) | {i + 1 for i in BAD}, "w2_0 NaN at 0, the skipped frames and the next (%r)" % sorted(nan_w2))
    for dim in (0, 1):
        off = s["/diagrams/dim%d/offsets" % dim][:]
        check(all(off[i + 1] == off[i] for i in BAD), "dim %d: no points at the skipped frames" % dim)
    mine = {}
    for i in range(12):
        mine[i] = {n: s["/series/" + n][i] for n in ("tp0", "tp1", "n0", "n1", "mean_brightness", "mean_g2",
                                                     "w2_0", "w2_1")}
        mine[i]["points"] = points(s, i)

# ---- the good frames alone give the same numbers ------------------------------------------
r = run(["run", write("good", description("good", "good", False)), "--quiet"])
check(r.returncode == 0, "the good frames alone: exit 0 (%s)" % r.stderr.strip()[-300:])
with h5py.File(os.path.join(work, "good.h5"), "r") as g:
    for k, i in enumerate(GOOD):
        theirs = {n: g["/series/" + n][k] for n in mine[i] if n != "points"}
        theirs["points"] = points(g, k)
        same_pair = k > 0 and GOOD[k - 1] == i - 1  # both runs measure W2 between frames i-1 and i
        for n, v in theirs.items():
            if n.startswith("w2") and not same_pair:
                continue
            a = mine[i][n]
            if n == "points":
                ok = all(np.array_equal(p, q) for x, y in zip(a, v) for p, q in zip(x, y))
            else:
                ok = a == v or (math.isnan(a) and math.isnan(v))
            check(ok, "frame %d: %s equals the good-frames run's (%r vs %r)" % (i, n, a if n != "points" else "...", v if n != "points" else "..."))

# ---- killed at crash points and resumed: the same bytes ----------------------------------
def clean(name):
    for suffix in ("", ".journal", ".partial", ".lock"):
        p = os.path.join(work, name + ".h5" + suffix)
        if os.path.exists(p):
            os.remove(p)


clean("skip")
r = run(["run", desc], env={"FORCESCAPE_CRASH_POINT": "list"})
points = r.stderr.count("crash point ")
check(points > 10, "crash points listed (%d)" % points)
tried = 0
# A spread of 12 points (every point: tests/pipeline/crash_test.py's job; this one checks
# that skipped frames survive a resume), the first and the last among them.
for point in sorted({1, points} | {1 + k * (points - 1) // 11 for k in range(12)}):
    clean("skip")
    r = run(["run", desc, "--quiet"], env={"FORCESCAPE_CRASH_POINT": str(point)})
    if r.returncode != -signal.SIGKILL:
        check(False, "crash point %d not reached (exit %d)" % (point, r.returncode))
        continue
    r = run(["run", desc, "--quiet"])
    got = open(os.path.join(work, "skip.h5"), "rb").read() if r.returncode == 0 else b""
    check(r.returncode == 0 and got == ref, "crash point %d, resumed: exit %d, store %s" %
          (point, r.returncode, "identical" if got == ref else "differs"))
    tried += 1
print("crash points: %d of %d tried, each resumed to the same bytes" % (tried, points))

# ---- a second look: the analysis edited, no frame recomputed -----------------------------
second = description("skip", "frames", True, pairs='["force:tp0", "force:mean_g2"]', frame=6)
write("skip", second)
r = run(["run", desc])
check(r.returncode == 0 and "0 frames computed" in r.stderr, "second look: exit 0, 0 frames computed (%s)" % r.stderr.strip()[-400:])
shutil.copy(os.path.join(work, "skip.h5"), os.path.join(work, "second.h5"))
clean("skip")
r = run(["run", desc, "--quiet"])
check(r.returncode == 0, "the edited description afresh: exit 0")
cmp = subprocess.run([sys.executable, os.path.join(here, "compare_stores.py"), os.path.join(work, "second.h5"),
                      os.path.join(work, "skip.h5"), "--ignore-attr", "seconds", "--ignore-attr", "created"],
                     capture_output=True, text=True)
check(cmp.returncode == 0, "second look = a fresh run of the edited description: %s" % cmp.stdout.strip()[-600:])
html = open(os.path.join(work, "skip.html")).read()
check(len(html) > 1000, "the report is written (preview frame 6 skipped)")
check("<h2>Skipped frames</h2>" in html and "3 of 12 frames were skipped" in html and
      all("f%03d.png" % i in html for i in BAD), "the report lists the 3 skipped frames with their files")
r = run(["export", "skip.h5", "--out", "export"])
check(r.returncode == 0 and os.path.exists(os.path.join(work, "export", "series.csv")), "export: exit 0 (%s)" % r.stderr.strip())

# ---- series images --skip-bad skips the same frames --------------------------------------
r = run(["series", "images", "frames", "--threshold", "none", "--close-radius", "0", "--skip-bad", "--previews", "0",
         "--out", "series.csv"])
rows = open(os.path.join(work, "series.csv")).read().strip().splitlines()[1:] if r.returncode == 0 else []
check(r.returncode == 0 and len(rows) == 9, "series images --skip-bad: 9 rows (%d, %d)" % (r.returncode, len(rows)))

if fails:
    print("%d failures" % len(fails))
    sys.exit(1)
print("skip_bad: all checks passed")
