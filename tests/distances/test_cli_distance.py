#!/usr/bin/python3
"""`forcescape distance` (docs/cli.md, "The command contract") against POT (via gudhi.wasserstein) and GUDHI's
exact bottleneck: random diagram CSVs with essential rows and other dims, q = 1, 2, 3, inf,
approximate mode bounds, and bad input (one line on stderr, non-zero exit).
Usage: test_cli_distance.py /path/to/forcescape. Exit 77 (skip) without gudhi/POT, a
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
    import ot  # noqa: F401
    import gudhi
    from gudhi.wasserstein import wasserstein_distance
except ImportError as e:
    missing_oracle(f"python3-gudhi / python3-pot / python3-numpy ({e})")

exe = sys.argv[1]
rng = random.Random(42)
failures = 0


def write(path, pts):
    with open(path, "w") as f:
        f.write("dim,birth,death,essential\n")
        for d, b, de, e in pts:
            f.write(f"{d},{b!r},{de!r},{e}\n")


def diagram(n):
    pts = [(0, 255.0, 0.0, 1)]
    for _ in range(n):
        b = rng.uniform(0, 255)
        pts.append((rng.choice([0, 1]), b, rng.uniform(0, b), 0))
    return pts


def oracle(pa, pb, dim, q):
    a = np.array([[de, b] for d, b, de, e in pa if d == dim]).reshape(-1, 2)
    b = np.array([[de, bb] for d, bb, de, e in pb if d == dim]).reshape(-1, 2)
    if np.isinf(q):
        return gudhi.bottleneck_distance(a, b, e=0)
    s = max(np.abs(a).max(initial=0), np.abs(b).max(initial=0)) or 1.0
    return s * wasserstein_distance(a / s, b / s, order=q, internal_p=np.inf)


def run(args):
    return subprocess.run([exe, "distance"] + args, capture_output=True, text=True)


with tempfile.TemporaryDirectory() as tmp:
    A, B = os.path.join(tmp, "a.csv"), os.path.join(tmp, "b.csv")
    for rep in range(5):
        pa, pb = diagram(rng.randint(0, 150)), diagram(rng.randint(0, 150))
        write(A, pa)
        write(B, pb)
        for q in ["1", "2", "3", "inf"]:
            for dim in (0, 1):
                r = run([A, B, "--dim", str(dim), "--q", q])
                ref = oracle(pa, pb, dim, float(q))
                lines = r.stdout.split("\n")
                ok = r.returncode == 0 and len(lines) == 2 and lines[1] == ""
                v = float(lines[0]) if ok else float("nan")
                if not ok or abs(v - ref) > 1e-9 * max(abs(ref), 1e-300):
                    failures += 1
                    print(f"FAIL rep {rep} q={q} dim={dim}: {r.stdout!r} {r.stderr!r} ref {ref!r}")
        r = run([A, B, "--dim", "0", "--rel-error", "0.01", "--bounds"])
        v, lo, hi = (float(x) for x in r.stdout.strip().split(","))
        ref = oracle(pa, pb, 0, 2.0)
        if not (lo <= ref * (1 + 1e-12) and ref <= hi * (1 + 1e-12) and hi <= 1.01 * lo * (1 + 1e-12)):
            failures += 1
            print(f"FAIL bounds: {lo} {v} {hi} vs {ref}")
    # every q (issue 14): one point (200,93) against an empty diagram is 53.5 and (2,1) is
    # 0.5 at any degree (printed inf and 0 at q = 300 and 1100 before the scaled form);
    # the matched pair (10,0)-(10.5,0.25) is 0.5 (0.5^1100 = 0 unscaled); --q inf is the
    # bottleneck distance (GUDHI's, exact)
    E = os.path.join(tmp, "empty.csv")
    write(E, [])
    for pts, want in (([(0, 200.0, 93.0, 0)], "53.5"), ([(0, 2.0, 1.0, 0)], "0.5")):
        write(A, pts)
        for q in ("1", "2", "3.5", "50", "300", "1100", "inf"):
            for x, y in ((A, E), (E, A)):
                r = run([x, y, "--dim", "0", "--q", q])
                if r.returncode != 0 or r.stdout != want + "\n":
                    failures += 1
                    print(f"FAIL q={q} {pts} vs empty: {r.stdout!r} {r.stderr!r}, want {want}")
    write(A, [(0, 10.0, 0.0, 0)])
    write(B, [(0, 10.5, 0.25, 0)])
    for q in ("300", "1100", "inf"):
        r = run([A, B, "--dim", "0", "--q", q])
        if r.returncode != 0 or r.stdout != "0.5\n":
            failures += 1
            print(f"FAIL q={q} matched pair: {r.stdout!r} {r.stderr!r}, want 0.5")
    pa, pb = diagram(60), diagram(70)
    write(A, pa)
    write(B, pb)
    r = run([A, B, "--dim", "0", "--q", "inf"])
    ref = oracle(pa, pb, 0, float("inf"))
    if r.returncode != 0 or abs(float(r.stdout) - ref) > 1e-12 * max(ref, 1e-300):
        failures += 1
        print(f"FAIL --q inf is not the bottleneck distance: {r.stdout!r} vs GUDHI {ref!r}")
    # --essentials-separately: finite and essential points matched only among themselves
    # (2,0) finite vs (2,0) essential: 0 together, 1 and 1 to the diagonal apart (W2 = sqrt 2)
    write(A, [(0, 2.0, 0.0, 0)])
    write(B, [(0, 2.0, 0.0, 1)])
    together = run([A, B, "--dim", "0"])
    apart = run([A, B, "--dim", "0", "--essentials-separately"])
    if together.stdout != "0\n" or apart.returncode != 0 or abs(float(apart.stdout) - 2 ** 0.5) > 1e-15:
        failures += 1
        print(f"FAIL --essentials-separately: together {together.stdout!r}, apart {apart.stdout!r} {apart.stderr!r}")

    # bad input: one line on stderr naming the file, non-zero exit
    with open(B, "w") as f:
        f.write("dim,birth,death,essential\n0,1,2,0\n")
    r = run([A, B, "--dim", "0"])
    if r.returncode == 0 or r.stderr.count("\n") != 1 or "b.csv" not in r.stderr:
        failures += 1
        print(f"FAIL bad input: rc={r.returncode} stderr={r.stderr!r}")
    for bad in (["--dim", "0", "--q", "0.5"], ["--q", "2"], ["--dim", "0", "--rel-error", "-1"]):
        r = run([A, A] + bad)
        if r.returncode == 0 or r.stderr.count("\n") != 1:
            failures += 1
            print(f"FAIL usage {bad}: rc={r.returncode} stderr={r.stderr!r}")

print("cli distance:", "FAILED" if failures else "ok", f"({failures} failures)")
sys.exit(1 if failures else 0)
