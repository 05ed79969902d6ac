#!/usr/bin/python3
"""A physicist's script through all of forcescape's Python package (issue 18, Deliver 2),
on numpy arrays: photoelastic frames, a 3D stress volume, DEM contact networks, distances
between diagrams, the time-series tools, and a whole run with its HDF5 store.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/tour.py [--data ../shared/data] [--out DIR]

(after the README's set-up, `import forcescape` works without PYTHONPATH). It checks what
it computes against gudhi where gudhi computes the same thing, prints what a physicist
would look at, and ends with forcescape's speed against gudhi.CubicalComplex on a 2048^2
frame (the real one, tiled) in this same run. ctest runs it (python_tour). Exit status 0 when every check holds.
"""
import argparse
import os
import pathlib
import tempfile
import time

import numpy as np

import forcescape as fs

ap = argparse.ArgumentParser()
here = pathlib.Path(__file__).resolve().parent
ap.add_argument("--data", default=os.environ.get("FORCESCAPE_SHARED_DATA", here.parents[2] / "shared" / "data"))
ap.add_argument("--out", default=None, help="where the run's store goes (default: a temporary folder)")
ap.add_argument("--size", type=int, default=2048, help="side of the speed test's frame")
args = ap.parse_args()
data = pathlib.Path(args.data)
out = pathlib.Path(args.out or tempfile.mkdtemp(prefix="forcescape-tour-"))
out.mkdir(parents=True, exist_ok=True)
try:
    import gudhi
except ImportError:
    gudhi = None
    print("gudhi is not installed (Debian python3-gudhi): its checks are skipped")
rng = np.random.default_rng(18)


def check(ok, what):
    if not ok:
        raise SystemExit(f"tour: FAILED: {what}")
    print(f"  ok: {what}")


def gudhi_multiset(cells):
    cc = gudhi.CubicalComplex(top_dimensional_cells=cells)
    cc.compute_persistence()
    return sorted((k, (b, d)) for k, (b, d) in cc.persistence())


print(f"forcescape {fs.__version__}")

# ---- 1. a real photoelastic frame: read, preprocess, persistence ----------------------------
print("1. photoelastic frame")
frames_dir = data / "photoelastic" / "pegs2_step09"
raw = fs.read_image(frames_dir / "Step09-0001.jpg", channel="green")          # uint8, 2D
img, info = fs.preprocess(raw, threshold="p50", rescale="frame", close_radius=2, info=True)
print(f"  {raw.shape[1]}x{raw.shape[0]} {raw.dtype}, threshold p50 = {info['threshold']} grey levels")
d = fs.cubical_persistence(img)                                           # superlevel, dims 0, 1
print(f"  {d.count(0)} bright clusters, {d.count(1)} loops; TP0 = {d.total_persistence(0):.0f}, "
      f"TP1 = {d.total_persistence(1):.0f}; beta(128) = {d.betti(128)}")
pts = d.in_dim(1)                                                         # (n, 2): birth, death
check(pts.shape == (d.count(1), 2) and (pts[:, 0] >= pts[:, 1]).all(), "in_dim(1) is (n, 2), birth >= death")
if gudhi:
    check(sorted(d.persistence()) == gudhi_multiset(-img.astype(np.float64)),
          "the frame's diagram is gudhi.CubicalComplex(-frame)'s, as an exact multiset")
    cc = gudhi.CubicalComplex(top_dimensional_cells=-img.astype(np.float64))
    cc.compute_persistence()
    check(np.array_equal(np.sort(d.persistence_intervals_in_dimension(1), axis=0),
                         np.sort(cc.persistence_intervals_in_dimension(1), axis=0)),
          "persistence_intervals_in_dimension(1) is gudhi's")
y, x = np.unravel_index(d.birth_cell[d.dim == 1][0], img.shape)
print(f"  the longest-lived loop is born at pixel (x={x}, y={y})")
g2 = fs.preprocess(raw, threshold=90, downscale=2, gradient=True)         # G^2 as filtration, float32
dg2 = fs.cubical_persistence(g2, floor=float(np.percentile(g2, 50)))
print(f"  G^2 field {g2.shape[1]}x{g2.shape[0]} {g2.dtype}: TP0 = {dg2.total_persistence(0):.4g}")

# ---- 2. dtypes and layouts: every kind of array, no copy where the layout allows -------------
print("2. arrays of every kind")
a = rng.integers(0, 4096, (300, 200)).astype(np.uint16)
ref = fs.cubical_persistence(a)
for name, arr in [("float32", a.astype(np.float32)), ("float64", a.astype(np.float64)),
                  ("F order", np.asfortranarray(a)), ("flipped", a[::-1, ::-1]), ("transposed", a.T)]:
    dd = fs.cubical_persistence(arr)
    check(sorted(dd.persistence()) == sorted(ref.persistence()), f"{name}: same diagram"
          + ("" if dd.copied else ", read in place"))
check(fs.cubical_persistence(a[:, ::2]).copied, "a strided view is copied once (copy=False refuses it)")
sub = fs.cubical_persistence(a, superlevel=False)                         # GUDHI's sublevel convention
if gudhi:
    check(sorted(sub.persistence()) == gudhi_multiset(a.astype(np.float64)), "sublevel = gudhi on the array itself")
vol = rng.random((40, 40, 40))                                            # a 3D stress field
dv = fs.cubical_persistence(vol, dims=(0, 1, 2), connectivity=26)
print(f"  40^3 volume: betti numbers {dv.betti_numbers()}, {len(dv)} points")
if gudhi:
    check(sorted(dv.persistence()) == gudhi_multiset(-vol), "3D volume = gudhi's")

# ---- 3. DEM contact networks: readers, flag persistence, measures ----------------------------
print("3. DEM")
B = data / "dem" / "B_shear"
dem_frames = list(fs.read_dem(B / "B_shear_particles.dump", B / "B_shear_contacts.dump",
                              columns="id1=2,id2=3,fn=5,ft=12", wall_types="3,4", progress=False))
f0 = dem_frames[0]
u, v, w, contact = f0.graph(exclude_walls=True)
df = fs.flag_persistence(u, v, w, dims=(0, 1))                            # from arrays
dd = fs.dem_persistence(f0, exclude_walls=True)                           # from the frame
check(np.array_equal(df.birth, dd.birth), "flag_persistence(u, v, w) = dem_persistence(frame)")
m = f0.measures(mu=0.5)
print(f"  timestep {f0.timestep}: {m['n_contacts']} contacts, Z = {m['coordination']:.3f}, "
      f"pressure {m['pressure']:.4g}, TP1 = {df.total_persistence(1):.4g}")
dyn = f0.dynamic_measures(dem_frames[1])
print(f"  to the next frame: {100 * dyn['broken_ratio']:.1f}% of contacts broken, "
      f"differential network percolates (x) at {dyn['percolation_lr']:.4g}")
slabs = f0.slab_measures(4, axis="y", tp=True)
print(f"  4 slabs along y: coordination {np.round(slabs['coordination'], 2).tolist()}, "
      f"TP0/N {np.round(slabs['tp0'], 3).tolist()}")
rows = list(fs.dem_measures(dem_frames, mu=0.5, slabs=2))
check(len(rows) == len(dem_frames), f"dem_measures: one row per frame ({len(rows)})")
P = data / "photoelastic" / "pegs2_step09" / "pegs2_solution_luedkej"
pegs = list(fs.read_pegs2(P / "particle_positions.txt", P / "Adjacency_list.txt", progress=False))
print(f"  PeGS2 solution: {len(pegs)} frames, {len(pegs[0].id)} disks, {len(pegs[0].id1)} contacts in frame 1")
csv_dir = out / "csv"
csv_dir.mkdir(exist_ok=True)
with open(csv_dir / "p.csv", "w") as fp, open(csv_dir / "c.csv", "w") as fc:
    fp.write("pid,x,y,z,r\n")
    fc.write("a,b,force\n")
    for i, xx, r in zip(f0.id.tolist(), f0.x.tolist(), f0.radius.tolist()):
        fp.write(f"{i},{xx[0]!r},{xx[1]!r},{xx[2]!r},{r!r}\n")
    for i, j, fn in zip(f0.id1.tolist(), f0.id2.tolist(), f0.fn_signed.tolist()):
        fc.write(f"{i},{j},{fn!r}\n")
fcsv = next(fs.read_dem_csv(csv_dir / "p.csv", csv_dir / "c.csv", "id1=a,id2=b,fn=force",
                            particle_columns={"id": "pid", "radius": "r"}, progress=False))
check(np.array_equal(fcsv.fn, f0.fn), "the same frame as an in-house CSV table reads back identically")

# ---- 4. distances between diagrams, series and heat map --------------------------------------
print("4. distances")
seq = [fs.preprocess(fr, downscale=2) for fr in fs.read_frames(frames_dir, channel="green", progress=False)]
dgs = [fs.cubical_persistence(s) for s in seq]
w2 = fs.wasserstein(dgs[0], dgs[1], q=2, dim=1)
wb = fs.bottleneck(dgs[0], dgs[1], dim=1)
print(f"  W2(frame 1, frame 2) in dim 1 = {w2:.4g}, bottleneck = {wb:.4g}")
if gudhi:
    from gudhi.wasserstein import wasserstein_distance
    g0, g1 = (x.persistence_intervals_in_dimension(1) for x in dgs[:2])  # gudhi's convention
    ref_w2 = wasserstein_distance(g0, g1, order=2, internal_p=np.inf)
    check(abs(w2 - ref_w2) <= 1e-9 * max(1.0, ref_w2), "W2 = gudhi.wasserstein (POT) within 1e-9")
    check(wb == gudhi.bottleneck_distance(g0, g1, 0), "bottleneck = gudhi's (exact, e=0)")
series = fs.distance_series(dgs, dim=1)
heat = fs.distance_matrix(dgs, dim=1)
check(heat.shape == (len(dgs), len(dgs)) and np.allclose(heat, heat.T), "distance_matrix: symmetric heat map")
check(np.array_equal(series, np.diagonal(heat, 1)), "distance_series = the heat map's first off-diagonal")
streamed = list(fs.series_images(frames_dir, channel="green", downscale=2, w2=True, progress=False))
check([r.tp1 for r in streamed] == [dg.total_persistence(1) for dg in dgs],
      "series_images streams the same frames' TP1 (what `forcescape series images` writes)")
check(streamed[1].w2_1 == fs.wasserstein(dgs[0], dgs[1], q=2, dim=1), "series_images' W2 column")

# ---- 5. time series: lag correlation, moving correlation, slips, epochs, prediction ----------
print("5. time series")
n = 4000
drive = np.cumsum(rng.standard_normal(n))
measure = np.roll(drive, 25) + 0.5 * rng.standard_normal(n)               # the measure lags by 25
xc = fs.xcorr(np.diff(drive), np.diff(measure), max_lag=60)
print(f"  xcorr peak at lag {xc.peak_lag} (r = {xc.peak_r:.2f}); white-noise band {xc.white_noise_band:.3f}")
check(xc.peak_lag == -25, "the planted delay is found (R's ccf convention: cor(x[t+k], y[t]) peaks at k = -25)")
mc = fs.moving_correlation(np.diff(drive), np.diff(measure), window=400, step=200)
print(f"  moving correlation: {len(mc.r)} windows")
velocity = np.full(n, 0.01)                                               # a slider: stick...
starts = np.sort(rng.choice(np.arange(100, n - 100, 150), 12, replace=False))
for s0 in starts:
    velocity[s0:s0 + 8] += 3.0                                            # ...and slip
    measure[s0 - 15:s0] += 4.0                                            # a precursor in the measure
# raw=True: the two velocity thresholds alone. The default also asks each slip to unload
# the drive (docs/correlate.md), and this made-up velocity has no drive behind it: slips
# 150 samples apart would be merged as one stress drop.
ev = fs.slip_events(velocity, min_samples=3, raw=True)
check(np.array_equal(ev.start, starts), f"the {len(starts)} planted slips are found")
ep = fs.epoch_average(measure, events=ev, before=20, after=20)
pp = fs.predictive_power(measure, events=ev, horizon=20)
print(f"  epoch average over {len(ev.start) - len(ep.excluded)} slips, peak {ep.mean.max():.2f} "
      f"before the slip; predictive power AUC = {pp.auc:.3f} [{pp.ci_low:.3f}, {pp.ci_high:.3f}]")

# ---- 6. a whole run and its HDF5 store --------------------------------------------------------
print("6. run and store")
desc = out / "run.toml"
desc.write_text(f"""[run]
name = "python tour"
store = "{out / 'tour.h5'}"
[frames]
source = "{frames_dir}/"
rate = 1.0
channel = "green"
[preprocess]
downscale = 2
[compute]
dims = [0, 1]
w2 = [1]
""")
# restart=True: the tour computes afresh each time (a store left by another build of
# forcescape in --out would otherwise be refused, rightly, as not this build's).
with fs.run(desc, progress=False, restart=True) as store:
    print(f"  {store.n} frames in {store.path}: tp1 = {np.round(store.series['tp1'], 1).tolist()}")
    check(np.array_equal(store.diagram(0).birth, dgs[0].birth), "the store's frame 0 is cubical_persistence's")
again = fs.open_store(out / "tour.h5")
check(again.n == len(dgs), "open_store reads it back")
again.close()

# ---- 7. speed: forcescape against gudhi.CubicalComplex, same array, same run ------------------
print("7. speed")
reps = -(-args.size // min(img.shape))                                      # the real frame, tiled
big = np.ascontiguousarray(np.tile(img, (reps, reps))[:args.size, :args.size])
t = time.process_time()
fb = fs.cubical_persistence(big, threads=1)
t_fs = time.process_time() - t
if gudhi:
    t = time.process_time()
    cc = gudhi.CubicalComplex(top_dimensional_cells=-big.astype(np.float64))
    cc.compute_persistence()
    t_g = time.process_time() - t
    same = sorted(fb.persistence()) == sorted(cc.persistence())
    print(f"  {args.size}^2 uint8: forcescape {t_fs:.3f} s CPU, gudhi {t_g:.3f} s CPU: "
          f"{t_g / t_fs:.0f}x (same diagram: {same}; load {os.getloadavg()[0]:.1f})")
    check(same, "the big frame's diagram is gudhi's")
else:
    print(f"  {args.size}^2 uint8: forcescape {t_fs:.3f} s CPU")
print("tour: every check passed")
