"""Runs one example of examples/ end to end on data made here: the example's LAMMPS script
in a fresh work folder, then `forcescape run` on the example's run description there;
checks the store (h5py) against the simulation's own output and the physics bound of
the example, and renders the report in headless Chromium (the rendered DOM shows the
store's correlation peaks; a screenshot shows drawing, not a blank page).
usage: check_example.py NAME ENGINE_BINARY EXAMPLE_DIR FORCESCAPE WORK_DIR
NAME: compression-3d | intruder-2d | shear-2d | slider-2d (slider-2d's data come from
`forcescape demo`, synthetic frames with known answers: no LAMMPS). Exit 77 = skipped (lmp, chromium, h5py or PIL missing);
with FORCESCAPE_REQUIRE_ORACLES=1 a missing one is a failure (tests/support/require.py)."""
import os
import re
import shutil
import subprocess
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from require import missing_oracle  # noqa: E402

# Per example: the simulation script, the run description, the signal file printed by
# the simulation (its time column and value column) and the correlations whose lag-0
# value is bounded from below (x, y, bound; the bounds are justified in the example's
# README.md from the measured values).
EXAMPLES = {
    "compression-3d": {
        "script": "in.compression", "toml": "compression.toml", "store": "compression.h5",
        "report": "compression.html", "signal_file": "pressure.txt",
        "signals": {"p_virial": "pressure"},
        "bounds": [("tp1", "p_virial", 0.9), ("tp0", "p_virial", 0.9)],
        "peak_lag": 1,
        "significant": True,   # surrogate p < 0.05 for the bounded pairs
    },
    "intruder-2d": {
        "script": "in.intruder", "toml": "intruder.toml", "store": "intruder.h5",
        "report": "intruder.html", "signal_file": "intruder.txt",
        "signals": {"force": "force", "velocity": "velocity"},
        "bounds": [("force", "tp0", 0.3)],
        "peak_lag": 2,
        "slips": {"drive": 0.2, "min_slips": 2, "ramp_bound": 0.9},
    },
    "shear-2d": {
        "script": "in.shear", "toml": "shear.toml", "store": "shear.h5",
        "report": "shear.html", "signal_file": "shear.txt",
        "signals": {"force": "force", "velocity": "velocity"},
        "bounds": [("force", "tp0", 0.6)],
        "peak_lag": 2,
        "slips": {"drive": 0.1, "min_slips": 2, "ramp_bound": 0.8},
    },
    "slider-2d": {
        # the "simulation": the synthetic slider of datasets_synthetic, whose frames'
        # stress follows the spring force and whose network rearranges 8 frames before
        # every slip (forcescape demo --help)
        "generate": ["demo", "--out", ".", "--frames", "600", "--size", "128", "--quiet", "--threads", "2"],
        "toml": "slider.toml", "store": "slider.h5", "report": "slider.html", "signal_file": "slider.csv",
        "signals": {"force": "force", "velocity": "velocity"},
        "bounds": [("force", "mean_g2", 0.8), ("force", "tp0", 0.5)],
        "peak_lag": 2,
        "significant": True,
        # the planted rearrangement comes before the slip: w2_0 peaks 6-8 frames ahead of it
        "slips": {"drive": None, "min_slips": 8, "ramp_bound": 0.5, "w2_at_slip": False},
        "precursor": {"series": "w2_0", "auc": 0.8, "lead": (5, 12)},
    },
}

name, binary, example_dir, exe, work = sys.argv[1:6]
ex = EXAMPLES[name]
if "generate" not in ex and (not binary or binary.endswith("NOTFOUND") or not shutil.which(binary)):
    missing_oracle("LAMMPS binary not found (%r); install the Debian package lammps" % binary)
try:
    import h5py
    import numpy as np
except ImportError as e:
    missing_oracle("python3-h5py / python3-numpy (%s)" % e)

failures = 0


def check(ok, what):
    global failures
    print("%s: %s" % ("ok" if ok else "FAIL", what))
    failures += not ok


shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
for f in ([ex["script"]] if "script" in ex else []) + [ex["toml"]]:
    shutil.copy(os.path.join(example_dir, f), work)

# 1. The simulation (or the synthetic data).
t0 = os.times()
cmd = [exe] + ex["generate"] if "generate" in ex else [binary, "-in", ex["script"], "-log", "log.txt"]
r = subprocess.run(cmd, cwd=work, capture_output=True, text=True, timeout=400)
t1 = os.times()
if r.returncode != 0:
    print(r.stdout[-3000:], r.stderr[-3000:])
    sys.exit(1)
print("simulation: %.2f s CPU (user+sys)" % (t1.children_user - t0.children_user + t1.children_system -
                                             t0.children_system))

# 2. The run.
r = subprocess.run([exe, "run", ex["toml"], "--quiet"], cwd=work, capture_output=True, text=True, timeout=400)
t2 = os.times()
if r.returncode != 0:
    print(r.stdout[-3000:], r.stderr[-3000:])
    sys.exit(1)
print("forcescape run: %.2f s CPU (user+sys)" % (t2.children_user - t1.children_user + t2.children_system -
                                                 t1.children_system))

# 3. The store against the dumps and the printed signals.
printed = {}
with open(os.path.join(work, ex["signal_file"])) as f:  # whitespace (fix print) or CSV
    header = f.readline().replace(",", " ").split()
    for line in f:
        if line.strip():
            v = [float(x) for x in line.replace(",", " ").split()]
            printed[round(v[0], 9)] = dict(zip(header, v))
st = h5py.File(os.path.join(work, ex["store"]), "r")
check(st.attrs["complete"] == 1, "store complete")
if "generate" in ex:
    frames = sorted(f for f in os.listdir(os.path.join(work, "frames")) if f.endswith(".png"))
    n = st["frames/time"].shape[0]
    check(n == len(frames) and n >= 20, "%d frames stored for %d frame files" % (n, len(frames)))
else:
    steps = [int(lines[i + 1]) for lines in [open(os.path.join(work, "particles.dump")).read().split("\n")]
             for i in range(len(lines) - 1) if lines[i].startswith("ITEM: TIMESTEP")]
    ts = list(st["frames/timestep"][:])
    check(len(ts) == len(steps) and len(ts) >= 20, "%d frames stored for %d dumped" % (len(ts), len(steps)))
    check(ts == steps, "stored timesteps are the dumped ones")
times = st["frames/time"][:]
for sig, col in ex["signals"].items():
    s = st["signals/" + sig][:]
    want = [printed.get(round(float(t), 9), {}).get(col, float("nan")) for t in times]
    err = max(abs(a - b) / max(1.0, abs(b)) for a, b in zip(s, want))
    check(err < 1e-9, "signal %s: the printed values at the frame times (max rel. error %.2g)" % (sig, err))


def pearson(x, y):
    ok = np.isfinite(x) & np.isfinite(y)
    return float(np.corrcoef(x[ok], y[ok])[0, 1])


peaks = {}
for x, y, bound in ex["bounds"]:
    g = st["correlation/%s__%s" % (x, y)]
    lag, rr = g["lag"][:], g["r"][:]
    r0 = float(rr[lag == 0][0])
    sx = st["series/" + x][:] if ("series/" + x) in st else st["signals/" + x][:]
    sy = st["series/" + y][:] if ("series/" + y) in st else st["signals/" + y][:]
    mine = pearson(sx, sy)
    check(abs(r0 - mine) < 1e-9, "r(%s, %s) at lag 0 = %.6f, Pearson's r of the stored series %.6f" % (x, y, r0, mine))
    check(r0 > bound, "r(%s, %s) at lag 0 = %.4f > %.2f" % (x, y, r0, bound))
    k = int(g.attrs["peak_lag"])   # the lag of the largest |r| (what the report's table shows)
    check(abs(k) <= ex["peak_lag"] and abs(float(g.attrs["peak_r"]) - float(rr[lag == k][0])) < 1e-12,
          "r(%s, %s) peaks at lag %d (|lag| <= %d)" % (x, y, k, ex["peak_lag"]))
    if "surrogate_p" in g.attrs:
        print("   r(%s, %s): surrogate band +-%.3f, p = %.3f (white-noise band +-%.3f)" % (
            x, y, g.attrs["surrogate_band"], g.attrs["surrogate_p"], g.attrs["white_noise_band"]))
    if ex.get("significant"):
        check("surrogate_p" in g.attrs and g.attrs["surrogate_p"] < 0.05,
              "r(%s, %s) beats its phase-randomised surrogates (p = %s)" % (x, y, g.attrs.get("surrogate_p")))
for key in st["correlation"]:   # every correlation's peak, for the report check below
    g = st["correlation"][key]
    # store format 2 (bb4f53e) writes fixed-length strings, which h5py reads as bytes
    name_of = lambda a: a.decode() if isinstance(a, bytes) else str(a)
    peaks[(name_of(g.attrs["x"]), name_of(g.attrs["y"]))] = (int(g.attrs["peak_lag"]), float(g.attrs["peak_r"]))
if name == "compression-3d":
    p = st["signals/p_virial"][:]
    check(p.max() / p.min() > 1.5, "pressure varies: %.1f .. %.1f" % (p.min(), p.max()))
if "slips" in ex:
    # Slips by the velocity threshold: at least min_slips, and during each finished one the
    # spring unloads (the intruder or the slab outruns the spring's end) and it moves faster
    # than the drive; TP0 follows the force on the loading ramp before the first slip; W2
    # (dim 0) between frames is larger from the slip's start on than in the stick before
    # it (the network rearranges at the slip).
    sl = dict(ex["slips"])
    if sl["drive"] is None:  # the drive speed: the mean velocity (the default coarse threshold)
        sl["drive"] = float(np.mean(st["signals/velocity"][:]))
    nev = st["events/start"].shape[0] if "events" in st else 0
    check(nev >= sl["min_slips"], "%d slip events on the velocity (>= %d)" % (nev, sl["min_slips"]))
    if nev:
        F = st["signals/force"][:]
        for s0, e0, pv, tr in zip(st["events/start"][:], st["events/end"][:], st["events/peak_velocity"][:],
                                  st["events/truncated"][:]):
            if not tr:
                check(F[e0] < F[s0] and pv > sl["drive"],
                      "slip frames %d-%d: force %.1f -> %.1f, peak velocity %.2f (drive %g)" % (
                          s0, e0, F[s0], F[e0], pv, sl["drive"]))
        n0 = int(st["events/start"][0])
        ramp = pearson(F[:n0], st["series/tp0"][:n0])
        check(n0 >= 20 and ramp > sl["ramp_bound"], "r(force, tp0) over the %d frames before the first slip = %.4f > %g" % (
            n0, ramp, sl["ramp_bound"]))
        a = st["events/aligned/w2_0"]
        off, mean = a["offset"][:], a["mean"][:]
        before, after = float(np.nanmean(mean[off < 0])), float(np.nanmean(mean[off >= 0]))
        if sl.get("w2_at_slip", True):
            check(after > before, "event-aligned w2_0: %.2f in the stick before, %.2f from the slip on" % (before, after))
        else:
            print("   event-aligned w2_0: %.2f before the slip starts, %.2f from them on" % (before, after))
        if "predict" in st["events"]:
            for k in st["events/predict"]:
                g = st["events/predict"][k]
                print("   AUC(%s) for a slip within %d frames: %.3f [%.3f, %.3f], %d positives" % (
                    k, g.attrs["horizon"], g.attrs["auc"], g.attrs["ci_low"], g.attrs["ci_high"], g.attrs["positives"]))
        if "precursor" in ex:
            # The planted precursor: the series rises before the slips (AUC well above 0.5,
            # its interval too) and leads the velocity by about the planted lead.
            pc = ex["precursor"]
            g = st["events/predict/" + pc["series"]]
            check(g.attrs["auc"] > pc["auc"] and g.attrs["ci_low"] > 0.5,
                  "AUC(%s) = %.3f > %g, interval low %.3f > 0.5" % (pc["series"], g.attrs["auc"], pc["auc"],
                                                                    g.attrs["ci_low"]))
            c = st["correlation/velocity__" + pc["series"]]
            k = int(c.attrs["peak_lag"])
            check(pc["lead"][0] <= k <= pc["lead"][1],
                  "r(velocity, %s) peaks at lag %d: %s leads the velocity by %d-%d frames" % (
                      pc["series"], k, pc["series"], pc["lead"][0], pc["lead"][1]))
st.close()

# 4. The report in headless Chromium.
chromium = shutil.which("chromium") or shutil.which("chromium-browser")
if chromium is None:
    if failures:
        sys.exit(1)
    missing_oracle("chromium not installed (apt-get install chromium)")
report = os.path.join(work, ex["report"])
common = [chromium, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
          "--disable-background-networking", "--disable-component-update", "--disable-sync",
          "--user-data-dir=" + os.path.join(work, "profile")]
r = subprocess.run(common + ["--dump-dom", "file://" + report], capture_output=True, text=True, timeout=180)
dom = r.stdout
check(r.returncode == 0 and "</html>" in dom, "chromium renders the report (DOM %d bytes)" % len(dom))
check(dom.count("<svg") >= 5, "%d plots in the rendered DOM" % dom.count("<svg"))
for (x, y), (k, peak) in peaks.items():
    m = re.search(r"<td class=['\"]l['\"]>%s</td><td class=['\"]l['\"]>%s</td><td>(-?\d+)</td><td>[^<]*</td><td>([-0-9.]+)</td>"
                  % (re.escape(x), re.escape(y)), dom)
    shown = (int(m.group(1)), float(m.group(2))) if m else None
    check(shown is not None and shown[0] == k and abs(shown[1] - peak) < 1e-4,
          "the report shows r(%s, %s) peak %s, the store %d, %.4f" % (x, y, shown, k, peak))
shot = os.path.join(work, "report.png")
r = subprocess.run(common + ["--screenshot=" + shot, "--window-size=1400,2000", "file://" + report],
                   capture_output=True, text=True, timeout=180)
try:
    from PIL import Image
except ImportError:
    if failures:
        sys.exit(1)
    missing_oracle("python3-pil (to look at the screenshot; python3-matplotlib depends on it)")
check(r.returncode == 0 and os.path.exists(shot), "chromium writes the screenshot")
img = Image.open(shot).convert("L")
w, h = img.size
px = img.load()
inks = []
for band in range(4):
    ink = sum(px[x, y] < 200 for y in range(band * 500, (band + 1) * 500, 2) for x in range(0, w, 2))
    inks.append(ink / (250.0 * w / 2))
check((w, h) == (1400, 2000) and all(i > 0.01 for i in inks), "screenshot %dx%d: ink per 500-pixel band %s" % (
    w, h, " ".join("%.3f" % i for i in inks)))
sys.exit(1 if failures else 0)
