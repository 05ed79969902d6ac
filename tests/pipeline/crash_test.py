"""Kills `forcescape run` at random moments (kill -9), at every crash point it passes
(FORCESCAPE_CRASH_POINT, docs/store.md), and damages its journal (cut at random lengths,
random bytes flipped); after each, the same command again must finish with a store
byte-identical to an uninterrupted run's. Never a wrong value, never an unresumable store.

usage: crash_test.py FORCESCAPE WORK_DIR SHARED_DATA [--kills N] [--points every|K] [--seed S]
Cases: a synthetic photoelastic image run (`forcescape demo` inputs) at chunk 1, 4 and 32,
and a DEM run on the real LAMMPS B_shear dumps (../shared/data, repeated to 40 frames) at
chunk 1 and 4. Without the shared data the DEM cases are skipped visibly, or fail with
FORCESCAPE_REQUIRE_DATA=1 (as in CI)."""
import argparse
import os
import random
import re
import shutil
import signal
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import dem_frames  # noqa: E402

ap = argparse.ArgumentParser()
ap.add_argument("exe")
ap.add_argument("work")
ap.add_argument("shared")
ap.add_argument("--kills", type=int, default=200)
ap.add_argument("--points", default="every", help="'every' crash point, or every K-th")
ap.add_argument("--damage", type=int, default=40, help="journal cuts and byte flips")
ap.add_argument("--seed", type=int, default=1)
args = ap.parse_args()
rng = random.Random(args.seed)
failures = []


def fail(msg):
    failures.append(msg)
    print("FAIL: " + msg, flush=True)


def run(desc, env=None, timeout=120):
    e = dict(os.environ)
    e.pop("FORCESCAPE_CRASH_POINT", None)
    if env:
        e.update(env)
    return subprocess.run([args.exe, "run", desc, "--quiet", "--threads", "2"], capture_output=True, text=True,
                          env=e, timeout=timeout)


def clean(store):
    for suffix in ("", ".journal", ".partial", ".lock", ".journal.tmp"):
        if os.path.exists(store + suffix):
            os.remove(store + suffix)


def read(path):
    with open(path, "rb") as f:
        return f.read()


def finish(case, what):
    """Runs the case's command until it completes (at most twice: resume) and compares."""
    r = run(case["desc"])
    if r.returncode != 0:
        fail("%s: %s: the resumed run failed (exit %d): %s" % (case["name"], what, r.returncode, r.stderr.strip()))
        return
    if "terminate" in r.stderr or "Abort" in r.stderr:
        fail("%s: %s: %s" % (case["name"], what, r.stderr.strip()))
    for leftover in (".journal", ".partial", ".journal.tmp"):
        if os.path.exists(case["store"] + leftover):
            fail("%s: %s: %s left behind after completion" % (case["name"], what, leftover))
    if read(case["store"]) != case["ref"]:
        fail("%s: %s: resumed store differs from the uninterrupted run's" % (case["name"], what))


# ---- the cases --------------------------------------------------------------------------
def image_cases():
    d = os.path.join(args.work, "img")
    shutil.rmtree(d, ignore_errors=True)
    r = subprocess.run([args.exe, "demo", "--out", d, "--frames", "60", "--size", "48", "--quiet"],
                       capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit("demo failed: " + r.stderr)
    text = read(os.path.join(d, "demo.toml")).decode()
    text = text.replace('heatmap = [0, 90]', 'heatmap = [0, 20]').replace("surrogates = 99", "surrogates = 9")
    # the demo's where-and-which keys only in the chunk-4 case (below), as before
    text = re.sub(r"^(change_maps|change_block|tracks|cycles) *=.*\n", "", text, flags=re.M)
    out = []
    for chunk in (1, 4, 32):
        t = re.sub(r'store = "demo.h5"', 'store = "img_c%d.h5"' % chunk, text)
        t = re.sub(r'report = "report.html"\n', "", t)
        t = re.sub(r"chunk = 32", "chunk = %d" % chunk, t)
        if chunk == 4:  # the change maps, the tracks' matchings and the cycles travel in the journal too
            t = t.replace("[compute]\n", "[compute]\nchange_maps = true\nchange_block = 8\ntracks = true\ncycles = 2\n", 1)
        desc = os.path.join(d, "c%d.toml" % chunk)
        with open(desc, "w") as f:
            f.write(t)
        out.append({"name": "images chunk %d" % chunk, "desc": desc, "store": os.path.join(d, "img_c%d.h5" % chunk)})
    return out


def dem_cases():
    src = os.path.join(args.shared, "dem", "B_shear")
    if not os.path.isdir(src):
        msg = "shared data not found: %s (DEM crash cases)" % src
        if os.environ.get("FORCESCAPE_REQUIRE_DATA") == "1":
            fail(msg)
        else:
            print("SKIPPED: " + msg)
        return []
    d = os.path.join(args.work, "dem")
    shutil.rmtree(d, ignore_errors=True)
    os.makedirs(d)

    for name in ("B_shear_particles.dump", "B_shear_contacts.dump"):  # the real frames five times over
        dem_frames.write_repeated(os.path.join(src, name), os.path.join(d, name), times=5)
    out = []
    for chunk in (1, 4):
        desc = os.path.join(d, "c%d.toml" % chunk)
        with open(desc, "w") as f:
            f.write('[run]\nstore = "dem_c%d.h5"\nchunk = %d\n' % (chunk, chunk) + dem_frames.B_SHEAR_DEM +
                    'rate = 10.0\n[compute]\ndims = [0, 1]\nmeasures = ["tp", "count"]\nclassical = true\nw2 = [0, 1]\n'
                    'heatmap = [0, 20]\n%s' % ("tracks = true\ncycles = 2\n" if chunk == 4 else ""))
        out.append({"name": "dem chunk %d" % chunk, "desc": desc, "store": os.path.join(d, "dem_c%d.h5" % chunk)})
    return out


cases = image_cases() + dem_cases()
for c in cases:  # the uninterrupted run: reference bytes and wall time
    clean(c["store"])
    t = time.monotonic()
    r = run(c["desc"])
    c["seconds"] = time.monotonic() - t
    if r.returncode != 0:
        sys.exit("%s: the uninterrupted run failed: %s" % (c["name"], r.stderr))
    c["ref"] = read(c["store"])
    clean(c["store"])
    r = run(c["desc"], env={"FORCESCAPE_CRASH_POINT": "list"})
    c["points"] = len(re.findall(r"^crash point \d+:", r.stderr, re.M))
    if read(c["store"]) != c["ref"]:
        fail("%s: the same run twice gave different stores" % c["name"])
    print("%s: %.2f s uninterrupted, %d crash points" % (c["name"], c["seconds"], c["points"]), flush=True)

# ---- 1. kill -9 at random moments ---------------------------------------------------------
t0 = time.monotonic()
kills_landed = 0
for k in range(args.kills):
    c = cases[k % len(cases)]
    clean(c["store"])
    # One or two kills per run, each at a random moment of what is left.
    for attempt in range(rng.choice((1, 1, 2))):
        e = dict(os.environ)
        e.pop("FORCESCAPE_CRASH_POINT", None)
        p = subprocess.Popen([args.exe, "run", c["desc"], "--quiet", "--threads", "2"], stdout=subprocess.DEVNULL,
                             stderr=subprocess.PIPE, env=e)
        time.sleep(rng.uniform(0, c["seconds"] * 1.1))
        if p.poll() is None:
            p.send_signal(signal.SIGKILL)
            kills_landed += 1
        _, err = p.communicate()
        if p.returncode not in (0, -signal.SIGKILL):
            fail("%s: kill %d: the run failed on its own (exit %d): %s" % (c["name"], k, p.returncode, err.decode()))
    finish(c, "kill %d" % k)
print("random kills: %d runs, %d kills landed mid-run, %.1f s" % (args.kills, kills_landed, time.monotonic() - t0),
      flush=True)

# ---- 2. every crash point (between every two writes; inside a record) ------------------------
t0 = time.monotonic()
step = 1 if args.points == "every" else int(args.points)
tried = 0
for c in cases:
    for point in range(1, c["points"] + 1, step):
        clean(c["store"])
        r = run(c["desc"], env={"FORCESCAPE_CRASH_POINT": str(point)})
        if r.returncode != -signal.SIGKILL:
            fail("%s: crash point %d was not reached (exit %d)" % (c["name"], point, r.returncode))
            continue
        tried += 1
        finish(c, "crash point %d" % point)
print("crash points: %d tried, %.1f s" % (tried, time.monotonic() - t0), flush=True)

# ---- 3. a damaged journal: cut at random lengths, bytes flipped -------------------------------
t0 = time.monotonic()
for k in range(args.damage):
    c = cases[k % len(cases)]
    clean(c["store"])
    # Stop just before the store is renamed: the journal holds every frame.
    r = run(c["desc"], env={"FORCESCAPE_CRASH_POINT": str(c["points"] - 3)})
    j = c["store"] + ".journal"
    if not os.path.exists(j):
        fail("%s: no journal after a crash before completion" % c["name"])
        continue
    data = bytearray(read(j))
    if k % 2 == 0:
        data = data[:rng.randrange(0, len(data))]
        what = "journal cut to %d bytes" % len(data)
    else:
        at = rng.randrange(0, len(data))
        data[at] ^= 1 << rng.randrange(8)
        what = "journal byte %d flipped" % at
    with open(j, "wb") as f:
        f.write(data)
    if os.path.exists(c["store"] + ".partial"):
        os.remove(c["store"] + ".partial")
    finish(c, what)
print("damaged journals: %d, %.1f s" % (args.damage, time.monotonic() - t0), flush=True)

# ---- 4. a full disk (ulimit -f: writes past the limit fail with EFBIG) --------------------------
t0 = time.monotonic()
for k in range(args.damage // 2):
    c = cases[k % len(cases)]
    clean(c["store"])
    limit_kb = max(1, int(rng.uniform(0.05, 1.0) * len(c["ref"]) / 1024))
    r = subprocess.run(["bash", "-c", 'ulimit -f %d; exec "$0" run "$1" --quiet --threads 2' % limit_kb, args.exe,
                        c["desc"]], capture_output=True, text=True)
    if r.returncode == 0:
        if read(c["store"]) != c["ref"]:
            fail("%s: a run under ulimit -f %d exited 0 with a different store" % (c["name"], limit_kb))
        continue
    lines = [x for x in r.stderr.splitlines() if x.strip()]
    if r.returncode < 0 or len(lines) != 1 or "File too large" not in lines[0] or ".h5" not in lines[0]:
        fail("%s: ulimit -f %d: want one line naming the file and the reason, exit 1; got exit %d: %r" %
             (c["name"], limit_kb, r.returncode, r.stderr))
    if os.path.exists(c["store"]):
        fail("%s: ulimit -f %d: a store appeared although the run failed" % (c["name"], limit_kb))
    finish(c, "full disk at %d KB" % limit_kb)
print("full disks: %d, %.1f s" % (args.damage // 2, time.monotonic() - t0), flush=True)

# ---- 5. Ctrl-C at any stage: exit 130 within a second, and the same command finishes -----------
t0 = time.monotonic()
worst = 0.0
for k in range(args.damage // 2):
    c = cases[k % len(cases)]
    clean(c["store"])
    e = dict(os.environ)
    e.pop("FORCESCAPE_CRASH_POINT", None)
    p = subprocess.Popen([args.exe, "run", c["desc"], "--quiet", "--threads", "2"], stdout=subprocess.DEVNULL,
                         stderr=subprocess.PIPE, env=e)
    time.sleep(rng.uniform(0, c["seconds"]))
    sent = time.monotonic()
    p.send_signal(signal.SIGINT)
    _, err = p.communicate()
    took = time.monotonic() - sent
    worst = max(worst, took)
    # Killed by the signal itself (-2) only before the handler exists, when nothing is written.
    if p.returncode not in (0, 130, -signal.SIGINT):
        fail("%s: SIGINT: exit %d: %s" % (c["name"], p.returncode, err.decode()))
    if took > 1.0:
        fail("%s: SIGINT: the run took %.2f s to stop" % (c["name"], took))
    finish(c, "SIGINT")
# ... and in a long analysis (10,000 surrogates): the interrupt ends it at once.
img32 = next(c for c in cases if c["name"] == "images chunk 32")
heavy = {"name": "images, long analysis", "store": img32["store"].replace(".h5", "_heavy.h5"),
         "desc": img32["desc"].replace(".toml", "_heavy.toml")}
with open(heavy["desc"], "w") as f:
    f.write(read(img32["desc"]).decode().replace("surrogates = 9", "surrogates = 10000")
            .replace(os.path.basename(img32["store"]), os.path.basename(heavy["store"])))
clean(heavy["store"])
t = time.monotonic()
if run(heavy["desc"]).returncode != 0:
    fail("the long-analysis run failed")
heavy["seconds"] = time.monotonic() - t
heavy["ref"] = read(heavy["store"])
# The analysis is the heavy run's time past the light one's. A signal that comes after the
# store is renamed finds the work done (exit 0, the store complete): not a failure, but it did
# not test the analysis, so it is tried again earlier. The ASan build's timings vary by more
# than the 10% margin a fixed fraction of the first run's time would leave (CI, stop 22).
landed, tries, frac = 0, 0, (0.2, 0.6)
while landed < 3 and tries < 12:
    tries += 1
    clean(heavy["store"])
    p = subprocess.Popen([args.exe, "run", heavy["desc"], "--quiet", "--threads", "2"], stdout=subprocess.DEVNULL,
                         stderr=subprocess.PIPE)
    time.sleep(img32["seconds"] + rng.uniform(*frac) * max(0.0, heavy["seconds"] - img32["seconds"]))
    sent = time.monotonic()
    p.send_signal(signal.SIGINT)
    _, err = p.communicate()
    took = time.monotonic() - sent
    worst = max(worst, took)
    if p.returncode == 0 and read(heavy["store"]) == heavy["ref"] and took <= 1.0:
        frac = (frac[0] / 2, frac[1] / 2)  # too late: the store was already complete
        continue
    if p.returncode != 130 or took > 1.0:
        fail("%s: SIGINT: exit %d after %.2f s: %s" % (heavy["name"], p.returncode, took, err.decode()))
    landed += 1
    finish(heavy, "SIGINT in the analysis")
if landed < 3:
    fail("%s: %d of %d interrupts landed in the analysis (the others after the store was complete)" %
         (heavy["name"], landed, tries))
print("interrupts: %d (%d of %d in the long analysis), slowest stop %.3f s, %.1f s" %
      (args.damage // 2 + landed, landed, tries, worst, time.monotonic() - t0), flush=True)

if failures:
    print("%d failures" % len(failures))
    sys.exit(1)
print("all resumed stores byte-identical to the uninterrupted runs")
