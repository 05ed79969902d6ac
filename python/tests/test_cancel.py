"""Ctrl-C stops a long computation: a child Python starts one, receives SIGINT, and must
raise KeyboardInterrupt within 1 s with the computation really stopped -- the process
then uses no CPU (its threads are gone), no computation was abandoned to run on in the
background (forcescape._core.cancel_stats()), and a second computation starts at once.

The engines poll common::poll_cancel() (common/cancel.hpp); an engine without polls
fails its case here (the binding then abandons the computation after 0.5 s: back at the
prompt, but the CPU still busy)."""
import os
import signal
import subprocess
import sys
import textwrap
import time

import pytest

CHILD = r"""
import threading, time
import numpy as np
import forcescape as fs
from forcescape import _core
rng = np.random.default_rng(0)
{setup}
def small():
    return {small}
before = small()
print("ready", flush=True)
t0 = time.monotonic()
try:
    {call}
    print("finished %.3f" % (time.monotonic() - t0), flush=True)
except KeyboardInterrupt:
    print("caught", flush=True)
    c0 = time.process_time()
    time.sleep(0.5)
    idle = time.process_time() - c0
    st = _core.cancel_stats()
    print("stats", idle, threading.active_count(), st["cancelled"], st["abandoned"],
          st["running_abandoned"], flush=True)
    t1 = time.monotonic()
    fs.cubical_persistence(np.eye(64))
    print("second %.3f" % (time.monotonic() - t1), flush=True)
    # the engine's per-thread scratch, left by the unwinding, gives the same result again
    after = small()
    same = (after == before) if isinstance(after, float) else (
        sorted(after.persistence()) == sorted(before.persistence()) if hasattr(after, "persistence")
        else all(np.array_equal(getattr(after, k), getattr(before, k), equal_nan=True)
                 for k in ("r", "lag")) if hasattr(after, "r") else np.array_equal(after, before))
    print("same", same, flush=True)
"""

# name: (setup, the long call, a small call of the same engine compared before and after)
CASES = {
    # flag complex up to tetrahedra of a dense random graph: ~20 s of work
    "flag": ("u, v = np.triu_indices(300, 1); k = rng.random(u.size) < 0.3\n"
             "u, v = u[k], v[k]; w = rng.random(u.size)",
             "fs.flag_persistence(u, v, w, dims=(0, 1, 2))",
             "fs.flag_persistence(u[:3000], v[:3000], w[:3000], dims=(0, 1, 2))"),
    # lag correlation with 1000 phase surrogates of 10^5 samples: ~100 s
    "xcorr_surrogates": ("x = rng.standard_normal(100000); y = rng.standard_normal(100000)",
                         "fs.xcorr(x, y, max_lag=100, surrogates=1000)",
                         "fs.xcorr(x[:5000], y[:5000], max_lag=50, surrogates=20)"),
    # a 160^3 volume, dims 0-2, voxels as top cells (cubical_3d_top): ~7 s
    "cubical": ("a = rng.integers(0, 255, (160, 160, 160), dtype=np.uint8)",
                "fs.cubical_persistence(a, dims=(0, 1, 2))",
                "fs.cubical_persistence(a[:30, :30, :30], dims=(0, 1, 2))"),
    # the same, voxels as vertices (6-connected): ~30 s
    "cubical_vertices": ("a = rng.integers(0, 255, (160, 160, 160), dtype=np.uint8)",
                         "fs.cubical_persistence(a, dims=(0, 1, 2), connectivity=6)",
                         "fs.cubical_persistence(a[:30, :30, :30], dims=(0, 1, 2), connectivity=6)"),
    # W2 of two 20,000-point diagrams: ~10 s
    "wasserstein": ("p = np.sort(rng.random((20000, 2)), axis=1)[:, ::-1].copy()\n"
                    "q = np.sort(rng.random((20000, 2)), axis=1)[:, ::-1].copy()",
                    "fs.wasserstein(p, q, q=2)",
                    "fs.wasserstein(p[:2000], q[:2000], q=2)"),
    # the W2 heat map of six 200^2 noise frames (15 pairs of ~4500 points): ~11 s
    "distance_matrix": ("ds = [fs.cubical_persistence(rng.random((200, 200))) for _ in range(6)]",
                        "fs.distance_matrix(ds, dim=0, q=2)",
                        "fs.distance_matrix(ds[:3], dim=0, q=2)"),
}


@pytest.mark.parametrize("case", [
    "flag",
    "xcorr_surrogates",
    "cubical",
    "cubical_vertices",
    "wasserstein",
    "distance_matrix",
])
def test_ctrl_c_really_stops_the_computation(case):
    setup, call, small = CASES[case]
    code = CHILD.format(setup=setup, call=call, small=small)
    env = dict(os.environ)
    p = subprocess.Popen([sys.executable, "-c", textwrap.dedent(code)], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True, env=env)
    try:
        assert p.stdout.readline().strip() == "ready", p.stderr.read()
        time.sleep(0.5)  # well inside the computation
        t_kill = time.monotonic()
        p.send_signal(signal.SIGINT)
        line = p.stdout.readline().strip()
        waited = time.monotonic() - t_kill
        assert not line.startswith("finished"), f"the workload is too short to test ({line}): make it longer"
        assert line == "caught", (line, p.stderr.read()[-2000:])
        assert waited < 1.0, f"KeyboardInterrupt came {waited:.2f} s after SIGINT"
        stats = p.stdout.readline().split()
        assert stats[0] == "stats", stats
        idle, threads, cancelled, abandoned, running = float(stats[1]), int(stats[2]), *map(int, stats[3:])
        assert abandoned == 0 and running == 0, f"the computation was abandoned, still running: {stats}"
        assert cancelled == 1, stats
        assert idle < 0.1, f"the process used {idle:.2f} s of CPU in the 0.5 s after the interrupt"
        assert threads == 1
        second = p.stdout.readline().split()
        assert second[0] == "second" and float(second[1]) < 1.0, second
        assert p.stdout.readline().split() == ["same", "True"], "a result changed after the cancellation"
        assert p.wait(timeout=30) == 0, p.stderr.read()[-2000:]
    finally:
        if p.poll() is None:
            p.kill()
            p.wait()
