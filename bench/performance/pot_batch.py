#!/usr/bin/python3
"""POT exact W_2 for bench_performance_tables: many diagram pairs in one process (one
start-up, one import). The method is gudhi.wasserstein's (and bench/distances/pot_exact.py's):
the dense (n+1) x (m+1) L-inf cost matrix with the diagonal as one extra row/column of mass
m / n, ot.emd2 with an unlimited iteration budget; points rescaled to O(1) for POT (W_q is
1-homogeneous; POT's network simplex uses absolute thresholds).

Input file: "npairs", then per pair "na nb" and na + nb lines "birth death".
Output: one line per pair, "cpu_ms value converged" (CPU time of building the matrix and
ot.emd2; the median of 3 runs when one took under 1 s)."""
import sys
import time
import warnings

import numpy as np
import ot
from gudhi.wasserstein.wasserstein import _build_dist_matrix


def w2(a_pts, b_pts):
    v = np.vstack([a_pts, b_pts]) if len(a_pts) + len(b_pts) else np.zeros((0, 2))
    s = max(np.abs(v).max(), 1e-300) if len(v) else 1.0
    M = _build_dist_matrix(a_pts / s, b_pts / s, order=2.0, internal_p=np.inf)
    wa = np.ones(len(a_pts) + 1); wa[-1] = len(b_pts)
    wb = np.ones(len(b_pts) + 1); wb[-1] = len(a_pts)
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        cost = ot.emd2(wa, wb, M, numItermax=2**31 - 1)
        converged = not any("numItermax" in str(x.message) for x in w)
    return s * max(cost, 0.0) ** 0.5, converged


toks = open(sys.argv[1]).read().split()
pos = 0
npairs = int(toks[pos]); pos += 1
for _ in range(npairs):
    na = int(toks[pos]); nb = int(toks[pos + 1]); pos += 2
    v = np.array([float(t) for t in toks[pos:pos + 2 * (na + nb)]]).reshape(na + nb, 2)[:, ::-1]
    pos += 2 * (na + nb)
    a_pts, b_pts = v[:na].copy(), v[na:].copy()
    times = []
    while True:
        t0 = time.process_time()
        value, conv = w2(a_pts, b_pts)
        times.append(time.process_time() - t0)
        if times[0] >= 1.0 or len(times) == 3:
            break
    print("%.6f %.17g %d" % (1e3 * sorted(times)[len(times) // 2], value, int(conv)), flush=True)
