#!/usr/bin/python3
"""MPI runs (issue 19, docs/scaling.md): `mpirun -n N forcescape run` gives the serial
run's store, dataset by dataset and value by value (only the `ranks` provenance attribute
differs), for N = 1, 2, 3 (oversubscribed) on an image run and a DEM run; a job killed at
any moment (any rank, SIGKILL) resumes, by the same command, to that store; a rank that
meets a bad frame stops the job with one line naming the frame and keeps every frame
computed so far; a resume with another number of ranks (up to 8) gives the same store, a
serial resume of an MPI run is refused with one line; with frames.skip_bad, the skipped
frames (one of them an edge frame a block looks back to) give the serial store too.

usage: mpi_test.py --exe BUILD/cli/forcescape --work DIR --shared ../shared/data [--kills K]
"""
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
import compare_stores  # noqa: E402
import dem_frames  # noqa: E402

ap = argparse.ArgumentParser()
ap.add_argument("--exe", required=True)
ap.add_argument("--work", required=True)
ap.add_argument("--shared", required=True)
ap.add_argument("--kills", type=int, default=6)
ap.add_argument("--seed", type=int, default=19)
args = ap.parse_args()
args.exe = os.path.abspath(args.exe)
rng = random.Random(args.seed)
failures = []
MPIRUN = shutil.which("mpirun")


def fail(msg):
    print("FAIL: " + msg)
    failures.append(msg)


def mpirun(n, desc, extra_env=None, **kw):
    env = dict(os.environ, **(extra_env or {}))
    cmd = [MPIRUN, "--oversubscribe", "--allow-run-as-root", "-q", "-n", str(n)]
    for k in (extra_env or {}):
        cmd += ["-x", k]
    return cmd + [args.exe, "run", os.path.basename(desc), "--quiet"], env


def run(n, desc, extra_env=None, timeout=600):
    cwd = os.path.dirname(desc)
    if n == 0:  # the serial run, same binary
        return subprocess.run([args.exe, "run", os.path.basename(desc), "--quiet"], cwd=cwd,
                              capture_output=True, text=True, timeout=timeout)
    cmd, env = mpirun(n, desc, extra_env)
    return subprocess.run(cmd, cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout)


def ours(stderr):  # forcescape's own lines (mpirun adds its banner around a failed rank)
    return [l for l in stderr.splitlines() if l.startswith("forcescape")]


def same(ref, store, what):
    diffs = compare_stores.compare(ref, store, {"ranks"})
    for d in diffs[:5]:
        fail("%s: %s" % (what, d))
    return not diffs


def layout(case, n):
    """A fresh folder for an N-rank run of the case: the same description file name and
    relative inputs, so the stores may be compared whole."""
    d = os.path.join(case["dir"], "run_%s" % n)
    shutil.rmtree(d, ignore_errors=True)
    os.makedirs(d)
    for name in case["inputs"]:
        os.symlink(os.path.join(case["dir"], name), os.path.join(d, name))
    shutil.copy(os.path.join(case["dir"], "case.toml"), os.path.join(d, "case.toml"))
    return os.path.join(d, "case.toml")


def image_case():
    d = os.path.join(args.work, "img")
    shutil.rmtree(d, ignore_errors=True)
    r = subprocess.run([args.exe, "demo", "--out", d, "--frames", "90", "--size", "48", "--quiet"],
                       capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit("demo failed: " + r.stderr)
    text = open(os.path.join(d, "demo.toml")).read()
    text = text.replace("chunk = 32", "chunk = 8").replace("heatmap = [0, 90]", "heatmap = [0, 30]")
    text = text.replace("surrogates = 99", "surrogates = 19").replace('store = "demo.h5"', 'store = "case.h5"')
    text = text.replace('report = "report.html"', 'report = "case.html"')
    with open(os.path.join(d, "case.toml"), "w") as f:
        f.write(text)
    return {"name": "images", "dir": d, "inputs": ["frames", "slider.csv"]}


def dem_case():
    src = os.path.join(args.shared, "dem", "B_shear")
    if not os.path.isdir(src):
        msg = "shared data not found: %s (the MPI DEM case)" % src
        if os.environ.get("FORCESCAPE_REQUIRE_DATA") == "1":
            fail(msg)
        else:
            print("SKIPPED: " + msg)
        return None
    d = os.path.join(args.work, "dem")
    shutil.rmtree(d, ignore_errors=True)
    os.makedirs(d)
    for name in ("B_shear_particles.dump", "B_shear_contacts.dump"):  # the real frames 5 times over
        dem_frames.write_repeated(os.path.join(src, name), os.path.join(d, name), times=5)
    with open(os.path.join(d, "case.toml"), "w") as f:
        f.write("""[run]
name = "B_shear x5 under MPI"
store = "case.h5"
report = "case.html"
chunk = 4

""" + dem_frames.B_SHEAR_DEM + """weight = "normal"
dt = 0.0002

[compute]
dims = [0, 1]
measures = ["tp", "count", "mean_lifespan"]
classical = true
dynamic = true
w2 = [0, 1]
heatmap = [0, 20]
change_maps = true
tracks = true
cycles = 2
""")
    return {"name": "dem", "dir": d, "inputs": ["B_shear_particles.dump", "B_shear_contacts.dump"]}


def equal_stores(case):
    desc = layout(case, "serial")
    r = run(0, desc)
    if r.returncode != 0:
        fail("%s: serial run failed: %s" % (case["name"], r.stderr.strip()))
        return None
    ref = os.path.join(os.path.dirname(desc), "case.h5")
    for n in (1, 2, 3):
        desc_n = layout(case, n)
        t = time.time()
        r = run(n, desc_n)
        if r.returncode != 0:
            fail("%s: mpirun -n %d failed (exit %d): %s" % (case["name"], n, r.returncode, r.stderr.strip()))
            continue
        store = os.path.join(os.path.dirname(desc_n), "case.h5")
        ok = same(ref, store, "%s, %d ranks" % (case["name"], n))
        left = [f for f in os.listdir(os.path.dirname(desc_n)) if ".journal" in f or f.endswith(".partial")]
        if left:
            fail("%s, %d ranks: left behind: %s" % (case["name"], n, left))
        print("%s: %d ranks: %s in %.1f s" % (case["name"], n, "same store as serial" if ok else "DIFFERS",
                                               time.time() - t))
    return ref


def rank_pids(mpirun_pid):
    try:
        out = subprocess.run(["pgrep", "-P", str(mpirun_pid)], capture_output=True, text=True).stdout
    except FileNotFoundError:
        return []
    return [int(p) for p in out.split()]


def kills(case, ref):
    """SIGKILL one rank (chosen at random) at a random moment of a 2- or 3-rank job, then
    the same command again, until complete: the store must equal the serial run's."""
    for k in range(args.kills):
        n = rng.choice((2, 3))
        desc = layout(case, "kill%d" % k)
        cmd, env = mpirun(n, desc)
        p = subprocess.Popen(cmd, cwd=os.path.dirname(desc), env=env, stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE)
        time.sleep(rng.uniform(0.2, 1.5))
        pids = rank_pids(p.pid)
        killed = False
        if pids and p.poll() is None:
            os.kill(rng.choice(pids), signal.SIGKILL)
            killed = True
        p.communicate(timeout=300)
        r = run(n, desc)
        if r.returncode != 0:  # one more resume at most (a kill during the store phase, say)
            r = run(n, desc)
        if r.returncode != 0:
            fail("%s: kill %d: resume failed (exit %d): %s" % (case["name"], k, r.returncode, r.stderr.strip()))
            continue
        ok = same(ref, os.path.join(os.path.dirname(desc), "case.h5"), "%s: kill %d (%d ranks)" % (case["name"], k, n))
        print("%s: kill %d (%d ranks, %s): %s" % (case["name"], k, n, "a rank killed" if killed else "finished first",
                                                   "resumed to the same store" if ok else "DIFFERS"))


def crash_points(case, ref):
    """FORCESCAPE_CRASH_POINT=N on every rank: each rank SIGKILLs itself at its N-th write
    point (journal records, the parallel store, the rename), then the same command again."""
    for point in (3, 9, 20, 40, 70):
        desc = layout(case, "point%d" % point)
        run(2, desc, {"FORCESCAPE_CRASH_POINT": str(point)})
        r = run(2, desc)
        if r.returncode != 0:
            r = run(2, desc)
        if r.returncode != 0:
            fail("%s: crash point %d: resume failed: %s" % (case["name"], point, r.stderr.strip()))
            continue
        ok = same(ref, os.path.join(os.path.dirname(desc), "case.h5"), "%s: crash point %d" % (case["name"], point))
        print("%s: crash point %d: %s" % (case["name"], point, "resumed to the same store" if ok else "DIFFERS"))


def bad_frame(case, ref):
    """A damaged frame in rank 1's block: one line naming it, non-zero exit; the frames
    computed before are kept (the resume after the repair says so) and the store is right."""
    desc = layout(case, "bad")
    d = os.path.dirname(desc)
    frames = os.path.join(d, "frames")
    os.remove(frames)
    shutil.copytree(os.path.join(case["dir"], "frames"), frames)
    names = sorted(os.listdir(frames))
    victim = os.path.join(frames, names[60])  # 90 frames, chunk 8: 12 blocks of one chunk; 60 is in 56..63
    good = open(victim, "rb").read()
    with open(victim, "wb") as f:
        f.write(good[: len(good) // 3])
    r = run(2, desc)
    lines = ours(r.stderr)
    if r.returncode == 0:
        fail("images: a truncated frame was accepted")
    elif len(lines) != 1 or names[60] not in lines[0]:
        fail("images: bad frame: expected one line naming %s, got %r" % (names[60], lines))
    else:
        print("images: bad frame: %s" % lines[0])
    with open(victim, "wb") as f:
        f.write(good)
    r = subprocess.run(mpirun(2, desc)[0][:-1], cwd=d, capture_output=True, text=True, timeout=600)  # not --quiet
    m = re.search(r"resuming .*: (\d+) of (\d+) frames already stored", r.stderr)
    if r.returncode != 0:
        fail("images: after the repair: %s" % r.stderr.strip())
        return
    # Blocks are taken in order and a rank told to stop finishes its chunk (here its block):
    # blocks 0..6 (frames 0..55) are done, and frames 56..59 before the bad one.
    if not m or int(m.group(1)) < 60:
        fail("images: the frames computed before the bad one were not kept: %r" % r.stderr.strip()[:300])
    else:
        print("images: after the repair: %s of %s frames were kept" % (m.group(1), m.group(2)))
    same(ref, os.path.join(d, "case.h5"), "images: after the bad frame")


def other_rank_count(case, ref):
    """The blocks and their journals do not depend on the number of ranks (up to 8): a
    2-rank job stopped part-way resumes with 3 ranks to the same store; a serial resume of
    it, which would use another journal, is refused with one line."""
    desc = layout(case, "ranks")
    run(2, desc, {"FORCESCAPE_CRASH_POINT": "12"})
    r = run(0, desc)
    lines = ours(r.stderr)
    if r.returncode == 0 or len(lines) != 1 or "unfinished MPI run" not in lines[0]:
        fail("a serial resume of a 2-rank run: expected one refusal line, got exit %d %r" % (r.returncode, lines))
    else:
        print("ranks: %s" % lines[0])
    r = subprocess.run(mpirun(3, desc)[0][:-1], cwd=os.path.dirname(desc), capture_output=True, text=True,
                       timeout=600)  # not --quiet: the resume says how many frames it found
    m = re.search(r"resuming .*: (\d+) of (\d+) frames already stored", r.stderr)
    if r.returncode != 0:
        fail("a 3-rank resume of a 2-rank run failed (exit %d): %s" % (r.returncode, "; ".join(ours(r.stderr))))
        return
    if not m or int(m.group(1)) == 0:
        fail("a 3-rank resume of a 2-rank run kept no frame: %r" % r.stderr.strip()[:300])
    if same(ref, os.path.join(os.path.dirname(desc), "case.h5"), "ranks: 2 then 3"):
        print("ranks: 2 ranks stopped, resumed with 3 (%s of %s frames kept): the same store" %
              (m.group(1) if m else "?", m.group(2) if m else "?"))
    # A block journal left beside the complete store (a stop between its rename and the
    # journals' removal) is removed by the next run, serial or not, which recomputes nothing.
    stale = os.path.join(os.path.dirname(desc), "case.h5.journal.block-0-of-12")
    open(stale, "wb").close()
    r = run(0, desc)
    if r.returncode != 0 or os.path.exists(stale):
        fail("a stale block journal beside a complete store: exit %d, %s: %r" %
             (r.returncode, "still there" if os.path.exists(stale) else "removed", ours(r.stderr)))


def skip_bad(case):
    """frames.skip_bad under MPI: frames 7 (the edge frame block 1 looks back to), 40 and 61
    truncated; the serial store and the stores of 2 and 3 ranks are the same (the skipped
    frames, their reasons, the NaN rows), and so is a 2-rank job killed at a crash point
    and resumed with 3."""
    d = os.path.join(args.work, "skipbad")
    shutil.rmtree(d, ignore_errors=True)
    os.makedirs(d)
    shutil.copytree(os.path.join(case["dir"], "frames"), os.path.join(d, "frames"))
    shutil.copy(os.path.join(case["dir"], "slider.csv"), os.path.join(d, "slider.csv"))
    names = sorted(os.listdir(os.path.join(d, "frames")))
    for k in (7, 40, 61):
        path = os.path.join(d, "frames", names[k])
        data = open(path, "rb").read()
        open(path, "wb").write(data[: len(data) // 3])
    text = open(os.path.join(case["dir"], "case.toml")).read()
    if "[frames]\n" not in text:
        fail("skip_bad: the image case has no [frames] table")
        return
    with open(os.path.join(d, "case.toml"), "w") as f:
        f.write(text.replace("[frames]\n", "[frames]\nskip_bad = true\n", 1))
    sb = {"name": "skip_bad", "dir": d, "inputs": ["frames", "slider.csv"]}
    ref = equal_stores(sb)
    if not ref:
        return
    import h5py
    with h5py.File(ref, "r") as h:
        got = list(h["/skipped/frame"][:]) if "/skipped/frame" in h else None
    if got != [7, 40, 61]:
        fail("skip_bad: the serial store skipped %r, want [7, 40, 61]" % got)
    desc = layout(sb, "ranks")
    run(2, desc, {"FORCESCAPE_CRASH_POINT": "15"})
    r = run(3, desc)
    if r.returncode != 0:
        fail("skip_bad: a 3-rank resume of a killed 2-rank job failed: %s" % "; ".join(ours(r.stderr)))
    elif same(ref, os.path.join(os.path.dirname(desc), "case.h5"), "skip_bad: 2 ranks killed, resumed with 3"):
        print("skip_bad: 2 ranks killed at crash point 15, resumed with 3: the same store")


if MPIRUN is None:
    msg = "mpirun not found (openmpi-bin)"
    if os.environ.get("FORCESCAPE_REQUIRE_ORACLES") == "1":
        fail(msg)
    else:
        print("SKIPPED: " + msg)
    sys.exit(1 if failures else 0)

img = image_case()
ref = equal_stores(img)
if ref:
    kills(img, ref)
    crash_points(img, ref)
    bad_frame(img, ref)
    other_rank_count(img, ref)
    skip_bad(img)
dem = dem_case()
if dem:
    ref = equal_stores(dem)
    if ref:
        crash_points(dem, ref)
print("%d failures" % len(failures))
sys.exit(1 if failures else 0)
