#!/usr/bin/python3
"""Oracle for tests/distances: reads diagram pairs, prints one distance per pair.

Input (argv[1]): blocks "q nA nB" followed by nA + nB lines "birth death" (forcescape's
superlevel convention, birth >= death). Output (argv[2]): one value per block, %.17g.
W_q: gudhi.wasserstein.wasserstein_distance (POT's exact ot.emd2 on the dense cost matrix
with diagonal augmentation), internal_p = inf. q = inf: gudhi.bottleneck_distance(e=0),
exact. Points are passed as (death, birth) so that they lie above the diagonal, as GUDHI
expects. Exit code 77 when a module is missing (the C++ test then skips visibly, or fails
with FORCESCAPE_REQUIRE_ORACLES=1).

q > 3 (3.5, 50, 300, 1100): d^q over- or underflows in any unscaled form (53.5^300 = inf,
0.5^1100 = 0), in POT as in us. There the oracle is POT's ot.emd2 on the same dense
(n+1)x(m+1) matrix as gudhi.wasserstein builds, in units of the exact bottleneck distance
t (gudhi, e=0): costs (d/t)^q, so the optimum lies in [1, n+m] (W_q >= t, and the
bottleneck matching costs at most n+m); costs above 1e6 (n+m+1) are capped there, which
cannot change the optimum (a matching using one costs more than the bottleneck matching).
W_q = t * emd2^(1/q). POT's network simplex stops short of the optimum on some of these
(absolute thresholds: up to 2e-8 relative at q = 50), so with argv[3] = "lsa" the same
scaled problem is solved by scipy's linear_sum_assignment (exact Hungarian) on the
(n+m)x(n+m) augmented matrix instead: the tests check ours against both.
"""
import sys

try:
    import numpy as np
    import ot
    import gudhi
    from gudhi.wasserstein import wasserstein_distance
except ImportError as e:  # pragma: no cover
    print(f"oracle: missing python module: {e}", file=sys.stderr)
    sys.exit(77)


def scaled_emd(a, b, q):
    """W_q by ot.emd2 in units of the exact bottleneck distance (see the module comment).
    a, b: (death, birth) rows, as passed to GUDHI."""
    na, nb = len(a), len(b)
    if na == 0 and nb == 0:
        return 0.0
    t = gudhi.bottleneck_distance(a, b, e=0)
    if t == 0:
        return 0.0
    cap = 1e6 * (na + nb + 1)
    with np.errstate(over="ignore", under="ignore"):
        def power(d):
            return np.minimum(np.power(d / t, q), cap)
        m = np.zeros((na + 1, nb + 1))
        if na and nb:
            d = np.maximum(np.abs(a[:, None, 0] - b[None, :, 0]), np.abs(a[:, None, 1] - b[None, :, 1]))
            m[:na, :nb] = power(d)
        if na:
            m[:na, nb] = power((a[:, 1] - a[:, 0]) / 2)
        if nb:
            m[na, :nb] = power((b[:, 1] - b[:, 0]) / 2)
    wa = np.ones(na + 1)
    wa[na] = nb
    wb = np.ones(nb + 1)
    wb[nb] = na
    cost = ot.emd2(wa, wb, m, numItermax=10**8)
    return t * cost ** (1.0 / q) if cost > 0 else 0.0


def scaled_lsa(a, b, q):
    """The same scaled problem as scaled_emd, by an exact assignment: rows A and one
    diagonal copy per point of B, columns B and one diagonal copy per point of A."""
    from scipy.optimize import linear_sum_assignment
    na, nb = len(a), len(b)
    if na == 0 and nb == 0:
        return 0.0
    t = gudhi.bottleneck_distance(a, b, e=0)
    if t == 0:
        return 0.0
    cap, forbidden = 1e6 * (na + nb + 1), 1e250
    big = np.full((na + nb, nb + na), forbidden)
    with np.errstate(over="ignore", under="ignore"):
        def power(d):
            return np.minimum(np.power(d / t, q), cap)
        if na and nb:
            d = np.maximum(np.abs(a[:, None, 0] - b[None, :, 0]), np.abs(a[:, None, 1] - b[None, :, 1]))
            big[:na, :nb] = power(d)
        for i in range(na):
            big[i, nb + i] = power((a[i, 1] - a[i, 0]) / 2)
        for j in range(nb):
            big[na + j, j] = power((b[j, 1] - b[j, 0]) / 2)
    big[na:, nb:] = 0
    r, c = linear_sum_assignment(big)
    cost = big[r, c].sum()
    return t * cost ** (1.0 / q) if cost > 0 else 0.0


def main():
    toks = open(sys.argv[1]).read().split()
    solver = sys.argv[3] if len(sys.argv) > 3 else "emd"
    pos = 0
    out = []
    while pos < len(toks):
        q = float(toks[pos]); na = int(toks[pos + 1]); nb = int(toks[pos + 2]); pos += 3
        a = np.array([float(t) for t in toks[pos:pos + 2 * na]]).reshape(na, 2); pos += 2 * na
        b = np.array([float(t) for t in toks[pos:pos + 2 * nb]]).reshape(nb, 2); pos += 2 * nb
        a = a[:, ::-1].copy() if na else np.zeros((0, 2))
        b = b[:, ::-1].copy() if nb else np.zeros((0, 2))
        # W_q is 1-homogeneous: W(sA, sB) = s W(A, B). POT's network simplex uses absolute
        # thresholds (costs below ~1e-10 are treated as ties and give wrong optima), so
        # points are rescaled to O(1) for it and the value scaled back.
        s = max([np.abs(a).max() if na else 0.0, np.abs(b).max() if nb else 0.0, 0.0])
        s = s if s > 0 else 1.0
        if np.isinf(q):
            v = gudhi.bottleneck_distance(a, b, e=0)
        elif q > 3:
            v = scaled_lsa(a, b, q) if solver == "lsa" else scaled_emd(a, b, q)
        else:
            v = s * wasserstein_distance(a / s, b / s, order=q, internal_p=np.inf)
        out.append("%.17g" % v)
    with open(sys.argv[2], "w") as f:
        f.write("\n".join(out) + "\n")


main()
