#!/usr/bin/python3
"""forcescape.cubical_persistence against gudhi.CubicalComplex in the same run, on a
2048^2 uint8 photoelastic-like frame (docs/python.md, "Speed").

    PYTHONPATH=build/python /usr/bin/python3 bench/python/bench_cubical.py [--size 2048] [--reps 5]

Prints, for forcescape (threads=1 and the default), the wall and CPU time of the Python
call, the engine's own compute time inside it (the C++ call alone: Diagram.compute_seconds),
the Python/C++ overhead, GUDHI's time (build + persistence of -frame, one run) and the
ratio, checks that both diagrams are the same multiset, and measures two Python threads on
two frames against one after the other. The machine is often shared: CPU seconds
(os.times of this process) are printed next to wall seconds.
"""
import argparse
import os
import threading
import time

import numpy as np

import forcescape as fs


def photoelastic_frame(n, seed=0):
    """Bidisperse disks (one per ~500 pixels) with fringe rings, noise and a box blur: the
    kind of frame bench/topology's generator makes, in numpy."""
    rng = np.random.default_rng(seed)
    img = np.zeros((n, n), np.float64)
    count = n * n // 500
    cx, cy = rng.random(count) * n, rng.random(count) * n
    r = np.where(rng.random(count) < 0.5, 9.0, 12.6)
    force = rng.gamma(2.0, 1.0, count)
    for x0, y0, rr, f in zip(cx, cy, r, force):
        xa, xb = int(max(0, x0 - rr)), int(min(n, x0 + rr + 1))
        ya, yb = int(max(0, y0 - rr)), int(min(n, y0 + rr + 1))
        yy, xx = np.mgrid[ya:yb, xa:xb]
        d2 = (xx - x0) ** 2 + (yy - y0) ** 2
        inside = d2 <= rr * rr
        ring = np.sin(f * 3.0 * (1 - d2 / (rr * rr))) ** 2
        img[ya:yb, xa:xb][inside] = np.maximum(img[ya:yb, xa:xb][inside], f * ring[inside])
    img += rng.normal(0, 0.05, img.shape)
    for axis in (0, 1):  # 5-pixel box blur, separable
        c = np.cumsum(np.pad(img, [(2, 2) if a == axis else (0, 0) for a in (0, 1)], mode="edge"), axis=axis)
        c = np.insert(c, 0, 0, axis=axis)
        img = (np.take(c, range(5, c.shape[axis]), axis=axis) - np.take(c, range(0, c.shape[axis] - 5), axis=axis)) / 5
    img -= img.min()
    return np.clip(255 * img / img.max(), 0, 255).astype(np.uint8)


def cpu():
    t = os.times()
    return t.user + t.system


def timed(fn, reps):
    best = None
    for _ in range(reps):
        w0, c0 = time.perf_counter(), cpu()
        out = fn()
        w, c = time.perf_counter() - w0, cpu() - c0
        if best is None or w < best[0]:
            best = (w, c, out)
    return best


def key(pairs):
    return sorted((int(k), float(b), float(d)) for k, (b, d) in pairs)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--size", type=int, default=2048)
    ap.add_argument("--reps", type=int, default=5)
    ap.add_argument("--skip-gudhi", action="store_true")
    a = ap.parse_args()
    frame = photoelastic_frame(a.size)
    frame2 = photoelastic_frame(a.size, seed=1)
    print(f"forcescape {fs.__version__}, frame {a.size}x{a.size} uint8, load average "
          f"{os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    fs.cubical_persistence(frame, threads=1)  # warm the engine's per-thread scratch
    rows = []
    for threads in (1, None):
        w, c, d = timed(lambda: fs.cubical_persistence(frame, threads=threads), a.reps)
        rows.append((threads, w, c, d))
        print(f"forcescape threads={threads}: wall {w:.3f} s, CPU {c:.3f} s, engine {d.compute_seconds:.3f} s, "
              f"Python/C++ overhead {100 * (w / d.compute_seconds - 1):+.1f}% ({len(d)} points)")
    # two Python threads on two frames (persistent threads, as a ThreadPoolExecutor keeps them)
    from concurrent.futures import ThreadPoolExecutor
    with ThreadPoolExecutor(2) as ex:
        list(ex.map(lambda f: fs.cubical_persistence(f, threads=1), (frame, frame2)))
        ws, cs, _ = timed(lambda: [fs.cubical_persistence(f, threads=1) for f in (frame, frame2)], a.reps)
        wp, cp, _ = timed(lambda: list(ex.map(lambda f: fs.cubical_persistence(f, threads=1), (frame, frame2))), a.reps)
    print(f"two frames, threads=1: one after the other wall {ws:.3f} s (CPU {cs:.3f}); two Python threads "
          f"wall {wp:.3f} s (CPU {cp:.3f}); speed-up {ws / wp:.2f}x")
    if a.skip_gudhi:
        return
    import gudhi
    w0, c0 = time.perf_counter(), cpu()
    cc = gudhi.CubicalComplex(top_dimensional_cells=-frame.astype(np.float64))
    cc.compute_persistence()
    gw, gc = time.perf_counter() - w0, cpu() - c0
    g = cc.persistence()
    same = key(g) == key(rows[0][3].persistence())
    print(f"gudhi.CubicalComplex (build + persistence of -frame): wall {gw:.2f} s, CPU {gc:.2f} s; "
          f"same diagram: {same}")
    for threads, w, c, d in rows:
        print(f"ratio gudhi / forcescape threads={threads}: wall {gw / w:.0f}x, CPU {gc / c:.0f}x")
    if not same:
        raise SystemExit("diagrams differ")


if __name__ == "__main__":
    main()
