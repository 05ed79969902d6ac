"""The package itself: version, docstrings, GIL release (two threads ~ half the time), no
copy of a large array."""
import pathlib
import re
import threading
import time
import tracemalloc

import numpy as np
import pytest

import forcescape as fs

ROOT = pathlib.Path(__file__).resolve().parents[2]


def test_version_is_the_cpp_version():
    m = re.search(r"project\(forcescape VERSION ([0-9.]+)", (ROOT / "CMakeLists.txt").read_text())
    assert fs.__version__ == m.group(1)


def test_public_functions_have_docstrings():
    for name in fs.__all__:
        obj = getattr(fs, name)
        if callable(obj):
            assert obj.__doc__ and len(obj.__doc__) > 40, name


def smooth_frame(n, seed=0):
    """A photoelastic-like frame with few features (so the diagram itself is small)."""
    rng = np.random.default_rng(seed)
    y, x = np.mgrid[0:n, 0:n] / n
    f = np.zeros((n, n))
    for _ in range(20):
        cx, cy, s = rng.random(3)
        f += np.exp(-((x - cx) ** 2 + (y - cy) ** 2) / (0.002 + 0.01 * s))
    return (255 * f / f.max()).astype(np.uint8)


def test_no_copy_of_a_large_array():
    for a in (smooth_frame(4096), np.asfortranarray(smooth_frame(2048)).astype(np.float32, order="F")):
        tracemalloc.start()
        d = fs.cubical_persistence(a, threads=1)
        _, peak = tracemalloc.get_traced_memory()
        tracemalloc.stop()
        assert not d.copied
        # numpy's allocations are traced: a copy of the input would be a.nbytes (16 MB)
        assert peak < a.nbytes / 20, (peak, a.nbytes)
    # a strided view is copied once, by numpy, visibly
    a = smooth_frame(2048)[::2, :]
    tracemalloc.start()
    d = fs.cubical_persistence(a, threads=1)
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    assert d.copied and peak >= a.size


def test_gil_is_released():
    """While one thread computes, the main thread keeps running Python code."""
    a = np.random.default_rng(1).integers(0, 256, (2048, 2048), dtype=np.uint8)
    done = threading.Event()
    out = {}

    def work():
        out["d"] = fs.cubical_persistence(a, threads=1)
        done.set()
    t = threading.Thread(target=work)
    ticks = 0
    t.start()
    time.sleep(0.01)
    while not done.is_set():
        ticks += 1
        time.sleep(0.001)
    t.join()
    # A held GIL would leave at most a handful of switch intervals (5 ms each) of ticks
    # against ~100 ms+ of compute; released, the loop ticks about every millisecond.
    assert ticks >= 0.3 * out["d"].compute_seconds * 1000 / 1.5, (ticks, out["d"].compute_seconds)


def test_two_threads_compute_at_once():
    """Two Python threads on two frames: the engine's computations overlap in time (with a
    held GIL they could not), and on an idle machine they take about half the time."""
    import os
    frames = [np.random.default_rng(k).integers(0, 256, (1536, 1536), dtype=np.uint8) for k in (1, 2)]
    fs.cubical_persistence(frames[0], threads=1)  # warm this thread's scratch

    def sequential():
        t0 = time.perf_counter()
        for f in frames:
            fs.cubical_persistence(f, threads=1)
        return time.perf_counter() - t0

    def parallel():
        out = [None, None]

        def work(k):
            out[k] = fs.cubical_persistence(frames[k], threads=1)
        ts = [threading.Thread(target=work, args=(k,)) for k in (0, 1)]
        t0 = time.perf_counter()
        for t in ts:
            t.start()
        for t in ts:
            t.join()
        return time.perf_counter() - t0, [d.compute_interval for d in out]
    seq, par, overlaps = [], [], []
    for _ in range(3):
        seq.append(sequential())
        wall, ((a0, a1), (b0, b1)) = parallel()
        par.append(wall)
        overlaps.append((min(a1, b1) - max(a0, b0)) / min(a1 - a0, b1 - b0))
    # Deterministic: the computations ran at the same time (> half of the shorter one).
    assert max(overlaps) > 0.5, overlaps
    ratio = min(seq) / min(par)
    load = os.getloadavg()[0]
    print(f"two threads: sequential {min(seq):.3f} s, parallel {min(par):.3f} s, "
          f"speed-up {ratio:.2f} (load average {load:.1f}, {os.cpu_count()} cores)")
    if (os.cpu_count() or 1) >= 2 and load < 0.5:
        assert ratio > 1.5, (seq, par)


def test_ctrl_c_stops_a_long_computation_within_a_second():
    """SIGINT during a multi-second 3D computation: KeyboardInterrupt within a second and the
    next call works, also in a forked child. (That the computation really stops, with its
    threads, is test_cancel.py's.)"""
    import signal
    import subprocess
    import sys
    code = (
        "import os, signal, threading, time, numpy as np, forcescape as fs\n"
        "a = np.random.default_rng(0).integers(0, 255, (160, 160, 160), dtype=np.uint8)\n"
        "t = fs.cubical_persistence(a[:40, :40, :40], dims=(0, 1, 2))\n"  # warm up
        "threading.Timer(0.5, lambda: os.kill(os.getpid(), signal.SIGINT)).start()\n"
        "t0 = time.monotonic()\n"
        "try:\n"
        "    fs.cubical_persistence(a, dims=(0, 1, 2), threads=1)\n"
        "    print('finished', time.monotonic() - t0)\n"
        "except KeyboardInterrupt:\n"
        "    print('interrupted after', time.monotonic() - t0)\n"
        "d = fs.cubical_persistence(a[:30, :30, :30], dims=(0, 1, 2))\n"
        "print('next call', len(d))\n"
        "import multiprocessing as mp\n"
        "with mp.get_context('fork').Pool(1) as p:\n"
        "    print('forked child', p.apply(len, (fs.cubical_persistence(a[:20, :20, :20]),)),\n"
        "          p.apply(fs.cubical_persistence, (a[:20, :20, :20],)).count(0))\n")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    lines = r.stdout.splitlines()
    if lines[0].startswith("finished"):
        pytest.skip(f"the computation ended before the signal: {lines[0]}")
    assert lines[0].startswith("interrupted after"), r.stdout
    assert float(lines[0].split()[-1]) < 0.5 + 1.0, r.stdout
    assert lines[1].startswith("next call") and lines[2].startswith("forked child"), r.stdout
