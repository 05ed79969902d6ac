#!/usr/bin/python3
"""Oracle for tests/distances: reads diagram pairs, prints one distance per pair.

Input (argv[1]): blocks "q nA nB" followed by nA + nB lines "birth death" (forcescape's
superlevel convention, birth >= death). Output (argv[2]): one value per block, %.17g.
W_q: gudhi.wasserstein.wasserstein_distance (POT's exact ot.emd2 on the dense cost matrix
with diagonal augmentation), internal_p = inf. q = inf: gudhi.bottleneck_distance(e=0),
exact. Points are passed as (death, birth) so that they lie above the diagonal, as GUDHI
expects. Exit code 77 when a module is missing (the C++ test then skips visibly).
"""
import sys

try:
    import numpy as np
    import ot  # noqa: F401  (gudhi.wasserstein needs it)
    import gudhi
    from gudhi.wasserstein import wasserstein_distance
except ImportError as e:  # pragma: no cover
    print(f"oracle: missing python module: {e}", file=sys.stderr)
    sys.exit(77)


def main():
    toks = open(sys.argv[1]).read().split()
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
        else:
            v = s * wasserstein_distance(a / s, b / s, order=q, internal_p=np.inf)
        out.append("%.17g" % v)
    with open(sys.argv[2], "w") as f:
        f.write("\n".join(out) + "\n")


main()
