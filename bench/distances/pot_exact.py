#!/usr/bin/python3
"""POT exact baseline for bench_distances: exactly what gudhi.wasserstein does (dense
(n+1) x (m+1) L-inf cost matrix with the diagonal as one extra row/column of mass m / n,
ot.emd2), but with an unlimited iteration budget so large problems are solved to
optimality. Input: "q nA nB" then points (birth death). Prints
"cpu_seconds value peak_rss_kb converged". Points are rescaled to O(1) for POT (W_q is
1-homogeneous)."""
import resource
import sys
import time
import warnings

import numpy as np
import ot
from gudhi.wasserstein.wasserstein import _build_dist_matrix

toks = open(sys.argv[1]).read().split()
q = float(toks[0]); na = int(toks[1]); nb = int(toks[2])
v = np.array([float(t) for t in toks[3:3 + 2 * (na + nb)]]).reshape(na + nb, 2)[:, ::-1]
a_pts, b_pts = v[:na].copy(), v[na:].copy()
s = max(np.abs(v).max(), 1e-300)
t0 = time.process_time()
M = _build_dist_matrix(a_pts / s, b_pts / s, order=q, internal_p=np.inf)
wa = np.ones(na + 1); wa[-1] = nb
wb = np.ones(nb + 1); wb[-1] = na
with warnings.catch_warnings(record=True) as w:
    warnings.simplefilter("always")
    cost = ot.emd2(wa, wb, M, numItermax=2**31 - 1)
    converged = not any("numItermax" in str(x.message) for x in w)
t = time.process_time() - t0
print("%.6f %.17g %d %d" % (t, s * cost ** (1.0 / q), resource.getrusage(resource.RUSAGE_SELF).ru_maxrss,
                            int(converged)))
