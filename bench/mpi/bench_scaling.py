#!/usr/bin/python3
"""Scaling of `mpirun -n N forcescape run` (issue 19, docs/scaling.md).

usage: bench_scaling.py --exe BUILD-MPI/cli/forcescape --work DIR [--shared ../shared/data]
                        [--frames 2000] [--size 1024] [--ranks 1,2,4] [--threads 1]
                        [--only images|dem|unequal] [--unequal-frames 160] [--unequal-size 192]

Two runs, each from a fresh store at every rank count, the serial run (no mpirun, same
binary) first as the anchor:
  images: `forcescape demo` frames (FRAMES PNG frames of SIZE^2 pixels, the synthetic
          photoelastic slider: fringes, noise), dims 0,1, tp/count/lifespan, W2 dims 0,1
          to the previous frame, correlations and events;
  dem:    the real LAMMPS B_shear frames (532 disks) repeated to FRAMES frames, flag
          persistence dims 0,1, classical + dynamic measures, W2 dims 0,1.
  unequal: frames of very unequal cost, for the load balance (issue 19 item 5): the first
          half smooth (a ramp and weak noise: few diagram points), the second half uniform
          noise (a point per few pixels), dims 0,1, W2 dim 0. Contiguous equal blocks would
          leave the rank with the smooth half idle most of the time; the row for one rank at
          --threads 1 prints both halves' CPU time, from which that idle share follows.
Per row: wall time, speed-up over the serial run, the ranks' compute phases (quickest ..
slowest, wall) and the quickest rank's idle share, the parallel-HDF5 phase, the rest
(rank 0's analysis and report, start-up), and whether the store equals the serial one
(tests/pipeline/compare_stores.py: dataset by dataset, value by value). The load average
is printed on each row: on a shared machine the ratios, not the seconds, are the result.
"""
import argparse
import os
import re
import shutil
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "..", "tests", "pipeline"))
import compare_stores  # noqa: E402
import dem_frames  # noqa: E402

ap = argparse.ArgumentParser()
ap.add_argument("--exe", required=True)
ap.add_argument("--work", required=True)
ap.add_argument("--shared", default=os.path.join(HERE, "..", "..", "..", "shared", "data"))
ap.add_argument("--frames", type=int, default=2000)
ap.add_argument("--size", type=int, default=1024)
ap.add_argument("--ranks", default="1,2,4")
ap.add_argument("--threads", type=int, default=1)
ap.add_argument("--chunk", type=int, default=32)
ap.add_argument("--only", default="")
ap.add_argument("--unequal-frames", type=int, default=160)
ap.add_argument("--unequal-size", type=int, default=192)
args = ap.parse_args()
args.exe = os.path.abspath(args.exe)
os.makedirs(args.work, exist_ok=True)


def load():
    return open("/proc/loadavg").read().split()[0]


def images_case():
    d = os.path.join(args.work, "images")
    if not os.path.exists(os.path.join(d, "demo.toml")):
        shutil.rmtree(d, ignore_errors=True)
        subprocess.run([args.exe, "demo", "--out", d, "--frames", str(args.frames), "--size", str(args.size),
                        "--quiet", "--threads", "2"], check=True, capture_output=True)
    text = open(os.path.join(d, "demo.toml")).read()
    text = re.sub(r"^(change_maps|change_block|tracks|cycles) *=.*\n", "", text, flags=re.M)
    text = text.replace("chunk = 32", "chunk = %d" % args.chunk).replace("heatmap = [0, 90]", "heatmap = [0, 20]")
    text = text.replace('report = "report.html"\n', "")
    with open(os.path.join(d, "case.toml"), "w") as f:
        f.write(text.replace('store = "demo.h5"', 'store = "case.h5"'))
    return d, ["frames", "slider.csv"]


def dem_case():
    src = os.path.join(args.shared, "dem", "B_shear")
    d = os.path.join(args.work, "dem")
    os.makedirs(d, exist_ok=True)
    for name in ("B_shear_particles.dump", "B_shear_contacts.dump"):
        out_path = os.path.join(d, name)
        if os.path.exists(out_path):
            continue
        dem_frames.write_repeated(os.path.join(src, name), out_path, count=args.frames)
    with open(os.path.join(d, "case.toml"), "w") as f:
        f.write("""[run]
name = "B_shear repeated"
store = "case.h5"
chunk = %d

""" % args.chunk + dem_frames.B_SHEAR_DEM + """weight = "normal"
dt = 0.0002

[compute]
dims = [0, 1]
measures = ["tp", "count", "mean_lifespan"]
classical = true
dynamic = true
w2 = [0, 1]
""")
    return d, ["B_shear_particles.dump", "B_shear_contacts.dump"]


def unequal_case():
    import numpy as np  # Debian's python3-numpy and python3-opencv
    import cv2
    d = os.path.join(args.work, "unequal")
    frames = os.path.join(d, "frames")
    n, size = args.unequal_frames, args.unequal_size
    if not os.path.exists(os.path.join(frames, "f%05d.png" % (n - 1))):
        os.makedirs(frames, exist_ok=True)
        rng = np.random.default_rng(19)
        y, x = np.mgrid[0:size, 0:size]
        for j in range(n):
            if j < n // 2:
                img = (x + y) * 200.0 / (2 * size) + 20 + rng.normal(0, 0.3, (size, size)) + j % 7
            else:
                img = rng.uniform(0, 255, (size, size))
            cv2.imwrite(os.path.join(frames, "f%05d.png" % j), np.clip(img, 0, 255).astype(np.uint8))
    with open(os.path.join(d, "case.toml"), "w") as f:
        f.write("""[run]
name = "unequal frames"
store = "case.h5"
chunk = %d

[frames]
source = "frames/"
channel = "luminance"
rate = 30.0

[preprocess]
rescale = "none"
close_radius = 0

[compute]
dims = [0, 1]
measures = ["tp", "count"]
w2 = [0]
""" % args.chunk)
    return d, ["frames"]


def halves(rd):
    """CPU time of the smooth and the noisy half, from two serial runs over each half."""
    out = []
    for lo, hi in ((0, args.unequal_frames // 2 - 1), (args.unequal_frames // 2, args.unequal_frames - 1)):
        text = open(os.path.join(rd, "case.toml")).read() + "\n[select]\nfirst = %d\nlast = %d\n" % (lo, hi)
        text = text.replace('store = "case.h5"', 'store = "half.h5"')
        with open(os.path.join(rd, "half.toml"), "w") as f:
            f.write(text)
        for ext in ("", ".journal"):
            if os.path.exists(os.path.join(rd, "half.h5" + ext)):
                os.remove(os.path.join(rd, "half.h5" + ext))
        before = os.times()
        subprocess.run([args.exe, "run", "half.toml", "--quiet", "--threads", "1"], cwd=rd, check=True,
                       stdout=subprocess.DEVNULL)
        after = os.times()
        out.append((after.children_user - before.children_user) + (after.children_system - before.children_system))
    return out


def run_at(d, inputs, n):
    rd = os.path.join(d, "r%d" % n)
    shutil.rmtree(rd, ignore_errors=True)
    os.makedirs(rd)
    for name in inputs:
        os.symlink(os.path.join(d, name), os.path.join(rd, name))
    shutil.copy(os.path.join(d, "case.toml"), rd)
    cmd = [args.exe, "run", "case.toml", "--threads", str(args.threads)]
    if n > 0:
        cmd = ["mpirun", "--oversubscribe", "--allow-run-as-root", "-q", "-n", str(n)] + cmd
    t = time.time()
    before = os.times()
    r = subprocess.run(cmd, cwd=rd, capture_output=True, text=True)
    wall = time.time() - t
    after = os.times()
    cpu = (after.children_user - before.children_user) + (after.children_system - before.children_system)
    if r.returncode != 0:
        sys.exit("failed: %s: %s" % (" ".join(cmd), r.stderr[-2000:]))
    m = re.search(r"compute phase ([\d.]+)\.\.([\d.]+) s wall .* parallel store ([\d.]+) s", r.stderr)
    return rd, wall, cpu, m


cases = []
if args.only in ("", "images"):
    cases.append(("images %d x %d^2" % (args.frames, args.size), images_case()))
if args.only in ("", "dem"):
    cases.append(("dem B_shear x %d frames" % args.frames, dem_case()))
if args.only in ("", "unequal"):
    cases.append(("unequal %d x %d^2" % (args.unequal_frames, args.unequal_size), unequal_case()))
print("| run | ranks | wall s | CPU s | speed-up | compute phase per rank (wall s) | quickest rank idle | parallel store s | same store | load |")
print("|---|---|---|---|---|---|---|---|---|---|")
for name, (d, inputs) in cases:
    ref, wall0, cpu0, _ = run_at(d, inputs, 0)
    print("| %s | serial | %.1f | %.1f | 1 | - | - | - | - | %s |" % (name, wall0, cpu0, load()), flush=True)
    if name.startswith("unequal"):
        a, b = halves(ref)
        print("| %s: smooth half %.2f CPU s, noisy half %.2f CPU s: two contiguous equal blocks would leave "
              "one rank idle %.0f%% | | | | | | | | | %s |" % (name, a, b, 100 * (1 - min(a, b) / max(a, b)), load()),
              flush=True)
    for n in [int(x) for x in args.ranks.split(",")]:
        rd, wall, cpu, m = run_at(d, inputs, n)
        same = not compare_stores.compare(os.path.join(ref, "case.h5"), os.path.join(rd, "case.h5"),
                                         {"ranks", "forcescape_version"})  # the build may differ between rows
        if m:
            lo, hi, st = float(m.group(1)), float(m.group(2)), float(m.group(3))
            phase, idle, store = "%.1f .. %.1f" % (lo, hi), "%.0f%%" % (100 * (1 - lo / hi) if hi > 0 else 0), "%.1f" % st
        else:
            phase, idle, store = "-", "-", "-"
        print("| %s | %d | %.1f | %.1f | %.2fx | %s | %s | %s | %s | %s |" % (
            name, n, wall, cpu, wall0 / wall, phase, idle, store, "yes" if same else "NO", load()), flush=True)
