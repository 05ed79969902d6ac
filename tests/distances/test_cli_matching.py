#!/usr/bin/python3
"""`forcescape distance A B --dim D --matching M.csv` (issue 17) against independent oracles:
the matching is a valid partial matching (every dim-D row of A and of B in exactly one
row of M, indices = row among the dim-D rows in file order, -1 = the diagonal), each cost
is d_inf^q or (lifespan/2)^q of those rows, the costs sum to distance^q (1e-12 relative),
and that sum is the optimum: POT's ot.emd plan on the augmented (n+1)x(m+1) problem
(1e-9 relative: POT's network simplex tolerances) and scipy's linear_sum_assignment on the
augmented (n+m)x(n+m) square matrix (1e-11 relative). Plus duplicates, zero-lifespan rows,
other dims, essential rows, --essentials-separately, "-" for stdout, a dim with no
points (header-only matching) and the refusals (--rel-error > 0, --q inf).
Usage: test_cli_matching.py /path/to/forcescape. Exit 77 (skip) without POT/scipy, a
failure instead with FORCESCAPE_REQUIRE_ORACLES=1 (tests/support/require.py)."""
import os
import random
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from require import missing_oracle  # noqa: E402

try:
    import numpy as np
    import ot
    from scipy.optimize import linear_sum_assignment
except ImportError as e:
    missing_oracle(f"python3-pot / python3-scipy / python3-numpy ({e})")

exe = sys.argv[1]
rng = random.Random(1717)
failures = 0


def fail(msg):
    global failures
    failures += 1
    print("FAIL:", msg)


def write(path, pts):
    with open(path, "w") as f:
        f.write("dim,birth,death,essential\n")
        for d, b, de, e in pts:
            f.write(f"{d},{b!r},{de!r},{e}\n")


def diagram(n, integer=False):
    pts = [(0, 255.0, 0.0, 1)]
    for _ in range(n):
        if integer:
            b = float(rng.randint(1, 12))
            de = float(rng.randint(0, int(b)))  # sometimes b == de: zero lifespan
        else:
            b = rng.uniform(0, 255)
            de = rng.uniform(0, b)
        pts.append((rng.choice([0, 0, 1]), b, de, 0))
    rng.shuffle(pts)
    return pts


def dinf(p, r):
    return max(abs(p[0] - r[0]), abs(p[1] - r[1]))


def pot_cost(A, B, q):
    """The augmented problem as gudhi.wasserstein builds it, solved by ot.emd; the cost of
    its plan. Points scaled to O(1) first (POT's absolute thresholds)."""
    n, m = len(A), len(B)
    if n + m == 0:
        return 0.0
    s = max([abs(x) for p in A + B for x in p] + [1e-300])
    a = np.array(A, dtype=float).reshape(-1, 2) / s
    b = np.array(B, dtype=float).reshape(-1, 2) / s
    M = np.zeros((n + 1, m + 1))
    for i in range(n):
        for j in range(m):
            M[i, j] = max(abs(a[i, 0] - b[j, 0]), abs(a[i, 1] - b[j, 1])) ** q
        M[i, m] = (0.5 * (a[i, 0] - a[i, 1])) ** q
    for j in range(m):
        M[n, j] = (0.5 * (b[j, 0] - b[j, 1])) ** q
    wa = np.ones(n + 1)
    wa[n] = m
    wb = np.ones(m + 1)
    wb[m] = n
    plan = ot.emd(wa, wb, M, numItermax=10**7)
    return float((plan * M).sum()) * s ** q


def lsa_cost(A, B, q):
    """Exact assignment on the (n+m)x(n+m) matrix: [C, diag(c_a)]; [diag(c_b), 0]."""
    n, m = len(A), len(B)
    if n + m == 0:
        return 0.0
    big = 1e300
    M = np.zeros((n + m, m + n))
    for i in range(n):
        for j in range(m):
            M[i, j] = dinf(A[i], B[j]) ** q
        M[i, m:] = big
        M[i, m + i] = (0.5 * (A[i][0] - A[i][1])) ** q
    for j in range(m):
        M[n + j, :m] = big
        M[n + j, j] = (0.5 * (B[j][0] - B[j][1])) ** q
    r, c = linear_sum_assignment(M)
    return float(M[r, c].sum())


def run(args):
    return subprocess.run([exe, "distance"] + args, capture_output=True, text=True)


def read_matching(path):
    with open(path) as f:
        lines = f.read().splitlines()
    return lines[0], [(int(a), int(b), float(c)) for a, b, c in (ln.split(",") for ln in lines[1:])]


def check(pa, pb, dim, q, tmp, sep=False, oracles=True):
    A, B, Mp = (os.path.join(tmp, x) for x in ("a.csv", "b.csv", "m.csv"))
    write(A, pa)
    write(B, pb)
    extra = ["--essentials-separately"] if sep else []
    r = run([A, B, "--dim", str(dim), "--q", repr(q), "--matching", Mp] + extra)
    tag = f"dim {dim} q {q} n {len(pa)}/{len(pb)} sep {sep}"
    if r.returncode != 0:
        fail(f"{tag}: exit {r.returncode}: {r.stderr}")
        return
    w = float(r.stdout)
    r0 = run([A, B, "--dim", str(dim), "--q", repr(q)] + extra)
    if r0.stdout != r.stdout:
        fail(f"{tag}: distance with --matching {r.stdout!r} != without {r0.stdout!r}")
    header, rows = read_matching(Mp)
    if header != "a,b,cost":
        fail(f"{tag}: header {header!r}")
    ra = [(b, de, e) for d, b, de, e in pa if d == dim]
    rb = [(b, de, e) for d, b, de, e in pb if d == dim]
    seen_a, seen_b = [0] * len(ra), [0] * len(rb)
    total = 0.0
    for a, b, c in rows:
        if a >= 0:
            seen_a[a] += 1
        if b >= 0:
            seen_b[b] += 1
        if a >= 0 and b >= 0:
            d = dinf(ra[a], rb[b])
            if sep and ra[a][2] != rb[b][2]:
                fail(f"{tag}: essential matched with finite ({a},{b})")
        elif a >= 0:
            d = 0.5 * (ra[a][0] - ra[a][1])
        elif b >= 0:
            d = 0.5 * (rb[b][0] - rb[b][1])
        else:
            fail(f"{tag}: row -1,-1")
            continue
        want = d ** q if d > 0 else 0.0
        if abs(c - want) > 1e-12 * want:
            fail(f"{tag}: cost of ({a},{b}) {c!r}, expected {want!r}")
        total += c
    if any(s != 1 for s in seen_a) or any(s != 1 for s in seen_b):
        fail(f"{tag}: not every point exactly once")
    wq = w ** q
    if abs(total - wq) > 1e-12 * max(wq, 1e-300):
        fail(f"{tag}: sum of costs {total!r} != distance^q {wq!r}")
    if oracles and not sep:
        PA = [(b, de) for b, de, _ in ra if b != de]
        PB = [(b, de) for b, de, _ in rb if b != de]
        p = pot_cost(PA, PB, q)
        if abs(total - p) > 1e-9 * max(p, 1e-300):
            fail(f"{tag}: sum {total!r} vs POT ot.emd plan {p!r}")
        s = lsa_cost(PA, PB, q)
        if abs(total - s) > 1e-11 * max(s, 1e-300):
            fail(f"{tag}: sum {total!r} vs scipy linear_sum_assignment {s!r}")


with tempfile.TemporaryDirectory() as tmp:
    cases = 0
    for q in (1.0, 2.0, 3.5):
        for rep in range(6):
            pa = diagram(rng.randint(0, 80), integer=rep % 3 == 2)
            pb = diagram(rng.randint(0, 80), integer=rep % 3 == 2)
            for dim in (0, 1):
                check(pa, pb, dim, q, tmp)
                cases += 1
    for rep in range(3):
        pa, pb = diagram(60), diagram(50)
        pa += [(0, 200.0 + rep, 0.0, 1), (0, 180.0, 0.0, 1)]
        check(pa, pb, 0, 2.0, tmp, sep=True)
        cases += 1
    # the same pair, points in another file order: rows follow the file
    pa, pb = diagram(40, integer=True), diagram(40, integer=True)
    check(pa, pb, 0, 2.0, tmp)
    rng.shuffle(pa)
    check(pa, pb, 0, 2.0, tmp)

    A, B, Mp = (os.path.join(tmp, x) for x in ("a.csv", "b.csv", "m.csv"))
    write(A, [(0, 3.0, 1.0, 0), (0, 5.0, 1.0, 0)])
    write(B, [(0, 5.0, 1.5, 0), (1, 2.0, 1.0, 0)])
    # hand-computed: A row 1 (5,1) -> B row 0 (5,1.5) at 0.5^2; A row 0 (3,1) -> diagonal 1^2
    r = run([A, B, "--dim", "0", "--matching", Mp])
    _, rows = read_matching(Mp)
    if r.returncode != 0 or rows != [(0, -1, 1.0), (1, 0, 0.25)] or float(r.stdout) != 1.25 ** 0.5:
        fail(f"hand-computed: {r.returncode} {r.stdout!r} {rows}")
    # stdout: the distance line, then the matching
    r = run([A, B, "--dim", "0", "--matching", "-"])
    if r.returncode != 0 or r.stdout.splitlines() != [repr(1.25 ** 0.5), "a,b,cost", "0,-1,1", "1,0,0.25"]:
        fail(f"--matching -: {r.returncode} {r.stdout!r} {r.stderr!r}")
    # a dim with no points in either file: a header-only matching, distance 0
    r = run([A, B, "--dim", "2", "--matching", Mp])
    if r.returncode != 0 or float(r.stdout) != 0 or open(Mp).read() != "a,b,cost\n":
        fail(f"empty dim: {r.returncode} {r.stdout!r} {open(Mp).read()!r}")
    # refusals: one line on stderr, non-zero exit, no file written
    os.remove(Mp)
    for bad in (["--rel-error", "0.01"], ["--q", "inf"]):
        r = run([A, B, "--dim", "0", "--matching", Mp] + bad)
        if r.returncode == 0 or len(r.stderr.strip().splitlines()) != 1 or os.path.exists(Mp):
            fail(f"{bad}: expected a one-line error, got {r.returncode} {r.stderr!r}")
    print(f"{cases} matchings checked against POT and scipy")
    r = run(["--help"])
    if "--matching" not in r.stdout:
        fail("--matching not in distance --help")

sys.exit(1 if failures else 0)
