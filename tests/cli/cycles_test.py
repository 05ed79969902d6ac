#!/usr/bin/env python3
"""forcescape diagram image|graph --cycles FILE [--cycles-top K] [--cycles-dims LIST]
(docs/representatives.md), driven as a user would:
  * every dim-1 cycle written has boundary zero mod 2 (each vertex of the cubical complex /
    each particle has even degree), contains a cell that enters exactly at the birth level
    and none that enters later; every dim-0 cluster contains its birth cell and only cells
    contacts at or above the death level;
  * the classes are the K most persistent of each asked dimension, their `point` is their
    row in --out;
  * --out is the same bytes with and without --cycles; the cycles file is the same bytes twice;
  * bad requests (K < 1, a dimension not computed or without cycles, --cycles-top alone,
    --cycles = --out) are one line, exit 2, and leave no cycles file.
Usage: cycles_test.py FORCESCAPE FRAME.png WORKDIR
"""
import csv
import os
import random
import subprocess
import sys
from collections import Counter, defaultdict

exe, frame, work = sys.argv[1], sys.argv[2], sys.argv[3]
os.makedirs(work, exist_ok=True)
failures = []


def check(cond, what):
    if not cond:
        failures.append(what)
        print("FAIL:", what)


def run(*args):
    return subprocess.run([exe, *args], capture_output=True, text=True)


def rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def by_point(cyc):
    out = defaultdict(list)
    for r in cyc:
        out[int(r["point"])].append(r)
    return out


def check_selection(diagram, groups, k, dims, label):
    for dim in dims:
        pts = [(i, float(r["birth"]) - float(r["death"])) for i, r in enumerate(diagram) if int(r["dim"]) == dim]
        want = sorted(pts, key=lambda t: (-t[1], t[0]))[:k]
        got = sorted(i for i in groups if int(diagram[i]["dim"]) == dim)
        check(got == sorted(i for i, _ in want), f"{label}: dim {dim}: not the {k} most persistent points")
    for i, g in groups.items():
        for r in g:
            check((r["dim"], r["birth"], r["death"], r["essential"]) ==
                  (diagram[i]["dim"], diagram[i]["birth"], diagram[i]["death"], diagram[i]["essential"]),
                  f"{label}: point {i}: its columns are not its --out row")


# ---- image: the bundled frame, both connectivities
for conn in ("8", "4"):
    d_plain, d_with, c1, c2 = (os.path.join(work, f"{n}_{conn}.csv") for n in ("plain", "with", "c1", "c2"))
    r0 = run("diagram", "image", frame, "--connectivity", conn, "--out", d_plain)
    r1 = run("diagram", "image", frame, "--connectivity", conn, "--out", d_with, "--cycles", c1, "--cycles-top", "4")
    r2 = run("diagram", "image", frame, "--connectivity", conn, "--out", d_with, "--cycles", c2, "--cycles-top", "4")
    check(r0.returncode == 0 and r1.returncode == 0 and r2.returncode == 0, f"image {conn}: exit codes {r0.returncode} {r1.returncode} {r2.returncode}: {r1.stderr}")
    check(open(d_plain, "rb").read() == open(d_with, "rb").read(), f"image {conn}: --out differs with --cycles")
    check(open(c1, "rb").read() == open(c2, "rb").read(), f"image {conn}: cycles not the same bytes twice")
    diagram, cyc = rows(d_with), rows(c1)
    groups = by_point(cyc)
    check_selection(diagram, groups, 4, (0, 1), f"image {conn}")
    n_dim1 = 0
    for i, g in groups.items():
        p = diagram[i]
        cells = Counter(r["cell"] for r in g)
        if p["dim"] == "0":
            check(set(cells) == {"pixel"}, f"image {conn}: point {i}: dim-0 rows are not pixels")
            px = {(int(r["x"]), int(r["y"])) for r in g}
            check((int(p["birth_x"]), int(p["birth_y"])) in px, f"image {conn}: point {i}: birth pixel not in its cluster")
            if p["essential"] == "0":
                check((int(p["death_x"]), int(p["death_y"])) not in px, f"image {conn}: point {i}: death pixel in its cluster")
        else:
            n_dim1 += 1
            check(set(cells) == {"edge"}, f"image {conn}: point {i}: dim-1 rows are not edges")
            deg = Counter()
            for r in g:
                x, y = int(r["x"]), int(r["y"])
                deg[(x, y)] += 1
                deg[(x + 1, y) if r["axis"] == "x" else (x, y + 1)] += 1
            check(all(v % 2 == 0 for v in deg.values()), f"image {conn}: point {i}: boundary not zero mod 2")
            bx, by = int(p["birth_x"]), int(p["birth_y"])
            # the birth pixel closes the loop: the cycle passes by it (one of its corners,
            # or the pixel itself for pixels as vertices)
            near = {(bx + a, by + b) for a in (0, 1) for b in (0, 1)} if conn == "8" else {(bx, by)}
            check(any(v in near for v in deg), f"image {conn}: point {i}: the cycle does not pass by its birth pixel")
    check(n_dim1 == min(4, sum(1 for r in diagram if r["dim"] == "1")), f"image {conn}: {n_dim1} loops written")

# ---- graph: random edge lists with ties, a second component
rng = random.Random(17)
edges = set()
lines = ["u,v,weight"]
for a in range(40):
    for b in range(a + 1, 40):
        if rng.random() < 0.12:
            lines.append(f"{3 * a},{3 * b},{rng.randint(1, 4)}")
            edges.add((3 * a, 3 * b))
lines += ["500,501,2", "501,502,2", "500,502,1", "502,503,3", "503,500,1"]
edges |= {(500, 501), (501, 502), (500, 502), (502, 503), (500, 503)}
gpath = os.path.join(work, "g.csv")
open(gpath, "w").write("\n".join(lines) + "\n")
gd, gc = os.path.join(work, "gd.csv"), os.path.join(work, "gc.csv")
r = run("diagram", "graph", gpath, "--out", gd, "--cycles", gc, "--cycles-top", "6", "--cycles-dims", "0,1")
check(r.returncode == 0, f"graph: exit {r.returncode}: {r.stderr}")
diagram, cyc = rows(gd), rows(gc)
groups = by_point(cyc)
check_selection(diagram, groups, 6, (0, 1), "graph")
weight = {}
for ln in lines[1:]:
    u, v, w = ln.split(",")
    weight[(min(int(u), int(v)), max(int(u), int(v)))] = float(w)
for i, g in groups.items():
    p = diagram[i]
    contacts = [(int(r["u"]), int(r["v"])) for r in g if r["cell"] == "contact"]
    parts = sorted(int(r["u"]) for r in g if r["cell"] == "particle")
    check(all(c in edges for c in contacts), f"graph: point {i}: a contact not in the input")
    check(parts == sorted({x for c in contacts for x in c}), f"graph: point {i}: particles are not the contacts' ends")
    bu, bv = int(p["birth_u"]), int(p["birth_v"])
    check((bu, bv) in contacts, f"graph: point {i}: the birth contact is missing")
    ws = [weight[c] for c in contacts]
    check(min(ws) >= float(p["death"]), f"graph: point {i}: a contact below the death level")
    if p["dim"] == "1":
        deg = Counter(x for c in contacts for x in c)
        check(all(v % 2 == 0 for v in deg.values()), f"graph: point {i}: boundary not zero mod 2")
        check(min(ws) == float(p["birth"]), f"graph: point {i}: the loop's weakest contact is not the birth level")
check(any(diagram[i]["dim"] == "1" for i in groups), "graph: no loop written")
r = run("diagram", "graph", gpath, "--dims", "0", "--cycles", os.path.join(work, "g0.csv"))
check(r.returncode == 0 and {x["dim"] for x in rows(os.path.join(work, "g0.csv"))} == {"0"}, "graph --dims 0: cycles of dim 0 only")

# ---- bad requests: one line, exit 2, no cycles file
bad = [
    (["diagram", "graph", gpath, "--cycles", "{c}", "--cycles-top", "0"], "--cycles-top must be at least 1"),
    (["diagram", "graph", gpath, "--dims", "0", "--cycles", "{c}", "--cycles-dims", "1"], "is not computed"),
    (["diagram", "graph", gpath, "--dims", "0,1,2", "--cycles", "{c}", "--cycles-dims", "2"], "no representative cycles for dimension 2"),
    (["diagram", "graph", gpath, "--dims", "2", "--cycles", "{c}"], "none of the computed dimensions"),
    (["diagram", "graph", gpath, "--cycles-top", "3"], "--cycles-top needs --cycles"),
    (["diagram", "graph", gpath, "--cycles-dims", "1"], "--cycles-dims needs --cycles"),
    (["diagram", "graph", gpath, "--out", "{c}", "--cycles", "{c}"], "the same file"),
    (["diagram", "image", frame, "--dims", "0", "--cycles", "{c}", "--cycles-dims", "0,1"], "is not computed"),
    (["diagram", "image", frame, "--cycles", "{c}", "--cycles-top", "-2"], "--cycles-top must be at least 1"),
]
for k, (args, msg) in enumerate(bad):
    c = os.path.join(work, f"bad{k}.csv")
    if os.path.exists(c):
        os.remove(c)
    r = run(*[a.replace("{c}", c) for a in args])
    lines_err = r.stderr.strip().splitlines()
    check(r.returncode == 2, f"bad {k}: exit {r.returncode} (want 2): {r.stderr.strip()}")
    check(len(lines_err) == 1 and msg in r.stderr, f"bad {k}: message {r.stderr.strip()!r} (want one line with {msg!r})")
    check(not os.path.exists(c) or "--out" in args, f"bad {k}: a cycles file was left")

print(f"{0 if failures else 1} passed, {len(failures)} failed")
sys.exit(1 if failures else 0)
