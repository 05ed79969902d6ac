"""Options of diagram dem, series dem and measures checked by their effect (issue 14, item 6:
every option passed by a test) on the real dumps of ../shared/data/dem (B_shear: LAMMPS 2D
shear between walls of types 3 and 4; A_mu0p1: LIGGGHTS 3D with an overlap column). The
expected values come from the dump text, read here (no forcescape code), or from the
independent reference CSVs (*_measures_ref.csv, README there):
  diagram/series dem --cutoff --wall-types --wall-ids --exclude-walls --skip-unmatched:
    edges kept counted from the text; dim-0 total persistence and count by a union-find
    (superlevel, elder rule, floor 0) over the kept contacts
  measures --wall-types --wall-ids (n_wall_contacts, z_grains = the reference's),
    --rattler-contacts (n_rattlers_lt2/lt4 of the reference), --dimension (volume
    fraction, pressure), --gravity (-sum m g.x), --kn --hertz (elastic energy from the
    overlaps), --slabs --slab-axis --slab-tp (per-slab counts, mean |fn|, coordination,
    tp0 / particles), --skip-unmatched, measures csv --frame-column --particle-columns
usage: options_dem_test.py FORCESCAPE DEM_DATA_DIR WORK_DIR   (exit 77 = skipped; a
failure with FORCESCAPE_REQUIRE_DATA=1, tests/support/require.py)"""
import csv
import math
import os
import re
import shutil
import subprocess
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from require import missing_data  # noqa: E402

exe, data, work = sys.argv[1:4]
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
failures = []


def check(cond, what):
    print(("ok:   " if cond else "FAIL: ") + what)
    if not cond:
        failures.append(what)


def path(name):
    return os.path.join(work, name)


def run(args):
    return subprocess.run([exe] + args, capture_output=True, text=True)


def ok(r, what):
    what = what if len(what) <= 120 else what[:117] + "..."
    check(r.returncode == 0, "%s: exit 0 (got %d: %s)" % (what, r.returncode,
                                                          r.stderr.strip()[:300].replace("\n", " | ")))
    return r.returncode == 0


def close(a, b, tol=1e-9):
    return abs(a - b) <= tol * max(abs(a), abs(b), 1e-300)


B = os.path.join(data, "B_shear", "B_shear")
A = os.path.join(data, "A_mu0p1", "A_mu0p1")
if not os.path.exists(B + "_contacts.dump") or not os.path.exists(A + "_contacts.dump"):
    missing_data("real DEM dumps not found at %s" % data)


# ---- the dump text, read here --------------------------------------------------------------
def frames(p):
    """[(timestep, box [(lo, hi)] x3, column names, rows of floats)] of a dump file."""
    lines = open(p).read().split("\n")
    out, i = [], 0
    while i < len(lines):
        if lines[i].strip() != "ITEM: TIMESTEP":
            i += 1
            continue
        ts, n = int(lines[i + 1]), int(lines[i + 3])
        box = [tuple(float(v) for v in lines[i + 5 + k].split()[:2]) for k in range(3)]
        cols = lines[i + 8].split()[2:]
        rows = [[float(v) for v in ln.split()] for ln in lines[i + 9:i + 9 + n]]
        out.append((ts, box, cols, rows))
        i += 9 + n
    return out


BP, BC = frames(B + "_particles.dump"), frames(B + "_contacts.dump")
AP, AC = frames(A + "_particles.dump"), frames(A + "_contacts.dump")
MAP_B = "id1=2,id2=3,fn=5,ft=12"
MAP_A = "id1=1,id2=2,fnx=7,fny=8,fnz=9,ftx=10,fty=11,ftz=12,overlap=14"


def atoms_of(frame):
    _, _, cols, rows = frame
    c = {n: k for k, n in enumerate(cols)}
    return {int(r[c["id"]]): {n: r[k] for n, k in c.items()} for r in rows}


def b_contacts(k):
    """(id1, id2, |fn|) of frame k of B (columns 2, 3, 5)."""
    return [(int(r[1]), int(r[2]), abs(r[4])) for r in BC[k][3]]


def tp0(edges, floor=0.0):
    """Dim 0 of the superlevel flag filtration: a particle enters at its strongest contact,
    components merge at an edge's weight (elder rule), zero lifespans left out; returns
    (total persistence incl. essential classes to the floor, number of points)."""
    parent, birth = {}, {}

    def find(a):
        while parent[a] != a:
            parent[a] = parent[parent[a]]
            a = parent[a]
        return a
    tp, n = 0.0, 0
    for u, v, w in sorted(edges, key=lambda e: -e[2]):
        for x in (u, v):
            if x not in parent:
                parent[x], birth[x] = x, w
        a, b = find(u), find(v)
        if a == b:
            continue
        young, old = (a, b) if birth[a] < birth[b] else (b, a)
        if birth[young] > w:
            tp += birth[young] - w
            n += 1
        parent[young] = old
    for x in parent:
        if find(x) == x and birth[x] > floor:
            tp += birth[x] - floor
            n += 1
    return tp, n


def diagram_tp(csv_path, dim=0):
    pts = [r for r in csv.DictReader(open(csv_path)) if int(r["dim"]) == dim]
    return sum(float(r["birth"]) - float(r["death"]) for r in pts), len(pts)


atoms_b = [atoms_of(f) for f in BP]
types_b = {i: int(a["type"]) for i, a in atoms_b[0].items()}
wall34 = sorted(i for i, t in types_b.items() if t in (3, 4))
wall4 = sorted(i for i, t in types_b.items() if t == 4)
check(len(wall34) == 226 and len(wall4) == 114, "B: 226 wall disks (types 3, 4), 114 of type 4")

# ---- diagram dem -----------------------------------------------------------------------------
K = 3
DEM_B = ["--atoms", B + "_particles.dump", "--contacts", B + "_contacts.dump", "--columns", MAP_B]
edges_k = b_contacts(K)
fns = sorted(w for _, _, w in edges_k)
F = fns[len(fns) // 2]                     # a value in the file: kept (weight >= cutoff)


def diagram(extra, name):
    out = path(name + ".csv")
    r = run(["diagram", "dem"] + DEM_B + ["--frame", str(K), "--summary", "--out", out] + extra)
    if not ok(r, "diagram dem %s" % " ".join(extra)):
        return None, None
    m = re.search(r"timestep (\d+): (\d+) particles, (\d+) contacts, (\d+) edges", r.stderr)
    return out, (int(m.group(1)), int(m.group(4))) if m else None


cases = [
    ([], edges_k, "no option"),
    (["--cutoff", repr(F)], [e for e in edges_k if e[2] >= F], "--cutoff median |fn|"),
    (["--cutoff", "100"], [e for e in edges_k if e[2] >= 100], "--cutoff 100"),
    (["--wall-types", "3,4", "--exclude-walls"], [e for e in edges_k if e[0] not in wall34 and e[1] not in wall34],
     "--wall-types 3,4 --exclude-walls"),
    (["--wall-types", "4", "--exclude-walls"], [e for e in edges_k if e[0] not in wall4 and e[1] not in wall4],
     "--wall-types 4 --exclude-walls"),
    (["--wall-ids", ",".join(map(str, wall4)), "--exclude-walls"],
     [e for e in edges_k if e[0] not in wall4 and e[1] not in wall4], "--wall-ids (type-4 ids) --exclude-walls"),
    (["--wall-types", "3,4", "--exclude-walls", "--cutoff", repr(F)],
     [e for e in edges_k if e[0] not in wall34 and e[1] not in wall34 and e[2] >= F], "--exclude-walls --cutoff"),
]
outs = {}
for extra, kept, what in cases:
    out, summ = diagram(extra, "d_" + re.sub(r"\W", "", what))
    if out is None:
        continue
    outs[what] = out
    check(summ is not None and summ[1] == len(kept),
          "diagram dem %s: %d edges kept (counted in the text), got %s" % (what, len(kept), summ))
    want = tp0(kept)
    got = diagram_tp(out)
    check(close(got[0], want[0]) and got[1] == want[1],
          "diagram dem %s: dim 0 tp %.10g, %d points as the union-find of the kept contacts (got %.10g, %d)"
          % (what, want[0], want[1], got[0], got[1]))
check(len(edges_k) > sum(1 for e in edges_k if e[2] >= F) > 0, "the median cutoff drops some contacts, keeps some")
if "--wall-ids (type-4 ids) --exclude-walls" in outs and "--wall-types 4 --exclude-walls" in outs:
    check(open(outs["--wall-ids (type-4 ids) --exclude-walls"]).read() == open(outs["--wall-types 4 --exclude-walls"]).read(),
          "diagram dem --wall-ids of the type-4 disks = --wall-types 4 (same CSV)")
ids34 = ",".join(map(str, wall34))
out, _ = diagram(["--wall-ids", ids34, "--exclude-walls"], "d_ids34")
if out and "--wall-types 3,4 --exclude-walls" in outs:
    check(open(out).read() == open(outs["--wall-types 3,4 --exclude-walls"]).read(),
          "diagram dem --wall-ids of the 226 wall disks = --wall-types 3,4")

# --exclude-walls with no wall marked would leave out nothing: refused (issue 14: every option used or refused)
for cmd, extra in ((["diagram", "dem"], ["--frame", "0"]), (["series", "dem"], ["--out", path("s_x.csv")])):
    r = run(cmd + DEM_B + extra + ["--exclude-walls"])
    check(r.returncode == 2 and "--wall-types" in r.stderr and len(r.stderr.strip().splitlines()) == 1,
          "%s --exclude-walls without --wall-types/--wall-ids refused (%r)" % (" ".join(cmd), r.stderr[:200]))

# --skip-unmatched: a contact file without timestep 1395000 (frame 2)
drop = BC[2][0]
text = open(B + "_contacts.dump").read()
blocks = text.split("ITEM: TIMESTEP\n")
kept_blocks = [b for b in blocks if b and not b.startswith("%d\n" % drop)]
check(len(kept_blocks) == len(BC) - 1, "the test's contact file lacks timestep %d" % drop)
C7 = path("B_contacts_7.dump")
with open(C7, "w") as f:
    f.write("".join("ITEM: TIMESTEP\n" + b for b in kept_blocks))
DEM_B7 = ["--atoms", B + "_particles.dump", "--contacts", C7, "--columns", MAP_B]
r = run(["diagram", "dem"] + DEM_B7 + ["--frame", "2"])
check(r.returncode == 1 and str(drop) in r.stderr and len(r.stderr.strip().splitlines()) == 1,
      "diagram dem without --skip-unmatched: one line naming timestep %d (%r)" % (drop, r.stderr[:300]))
out = path("d_skip.csv")
r = run(["diagram", "dem"] + DEM_B7 + ["--frame", "2", "--skip-unmatched", "--summary", "--out", out])
if ok(r, "diagram dem --skip-unmatched --frame 2"):
    check("timestep %d:" % BC[3][0] in r.stderr, "diagram dem --skip-unmatched: frame 2 of the matched ones is timestep %d"
          % BC[3][0])
    check("no option" in outs and open(out).read() == open(outs["no option"]).read(),
          "diagram dem --skip-unmatched --frame 2 = the full pair's --frame 3")

# ---- series dem ------------------------------------------------------------------------------


def series(extra, name, base=DEM_B):
    out = path(name + ".csv")
    r = run(["series", "dem"] + base + ["--out", out] + extra)
    if not ok(r, "series dem %s" % " ".join(extra)):
        return None
    return list(csv.DictReader(open(out)))


def keep_all(e):
    return True


for extra, keep, what in (
        (["--cutoff", repr(F)], lambda e: e[2] >= F, "--cutoff"),
        (["--wall-types", "3,4", "--exclude-walls"], lambda e: e[0] not in wall34 and e[1] not in wall34,
         "--wall-types 3,4 --exclude-walls"),
        (["--wall-ids", ids34, "--exclude-walls", "--cutoff", "20"],
         lambda e: e[0] not in wall34 and e[1] not in wall34 and e[2] >= 20, "--wall-ids --exclude-walls --cutoff 20"),
        ([], keep_all, "no option")):
    rows = series(extra, "s_" + re.sub(r"\W", "", what))
    if rows is None:
        continue
    check([int(x["timestep"]) for x in rows] == [f[0] for f in BC], "series dem %s: one row per frame" % what)
    bad = []
    for k, x in enumerate(rows):
        want = tp0([e for e in b_contacts(k) if keep(e)])
        if not (close(float(x["tp0"]), want[0]) and int(x["n0"]) == want[1]):
            bad.append((x["timestep"], x["tp0"], want[0], x["n0"], want[1]))
    check(not bad, "series dem %s: tp0, n0 of every frame = the union-find of the kept contacts (bad %s)" % (what, bad))
    if what == "no option":
        full_rows = rows
r = run(["series", "dem"] + DEM_B7 + ["--out", path("s_noskip.csv")])
check(r.returncode == 1 and str(drop) in r.stderr, "series dem without --skip-unmatched: refused naming %d" % drop)
rows = series(["--skip-unmatched"], "s_skip", DEM_B7)
if rows is not None:
    check([x for x in full_rows if int(x["timestep"]) != drop] == rows,
          "series dem --skip-unmatched: the 7 matched frames, rows as in the full pair")

# ---- measures --------------------------------------------------------------------------------
ref_b = list(csv.DictReader(open(B + "_measures_ref.csv")))


def measures(base, extra, name, kind="dem"):
    out = path(name + ".csv")
    r = run(["measures", kind] + base + ["--out", out] + extra)
    if not ok(r, "measures %s %s" % (kind, " ".join(extra))):
        return None
    return list(csv.DictReader(open(out)))


MB = ["--atoms", B + "_particles.dump", "--contacts", B + "_contacts.dump", "--columns", MAP_B]
plain = measures(MB, [], "m_plain")
walls_t = measures(MB, ["--wall-types", "3,4"], "m_wt")
walls_i = measures(MB, ["--wall-ids", ids34], "m_wi")
if plain and walls_t and walls_i:
    check(all(x["n_wall_contacts"] == "0" and x["z_grains"] == "" for x in plain),
          "measures without walls: n_wall_contacts 0, z_grains empty")
    check(all(int(x["n_wall_contacts"]) == int(rf["n_wall_contacts"]) and close(float(x["z_grains"]), float(rf["z_grains"]), 1e-7)
              for x, rf in zip(walls_t, ref_b)) and len(walls_t) == len(ref_b),
          "measures --wall-types 3,4: n_wall_contacts and z_grains of the reference, every frame")
    check(walls_i == walls_t, "measures --wall-ids (the 226 wall disks) = --wall-types 3,4")
r4 = measures(MB, ["--rattler-contacts", "4"], "m_r4")
if plain and r4:
    check(all(int(x["n_rattlers"]) == int(rf["n_rattlers_lt2"]) for x, rf in zip(plain, ref_b)),
          "measures (default --rattler-contacts 2): n_rattlers = the reference's n_rattlers_lt2")
    check(all(int(x["n_rattlers"]) == int(rf["n_rattlers_lt4"]) for x, rf in zip(r4, ref_b)),
          "measures --rattler-contacts 4: n_rattlers = the reference's n_rattlers_lt4")
    check(all(close(float(x["c_star"]), float(x["coordination"]) / (1 - int(x["n_rattlers"]) / 532)) for x in r4),
          "measures --rattler-contacts 4: c_star = Z / (1 - rattler fraction)")

# --dimension: B is 2D (every z equal): default 2; 3 counts spheres in the 3D box
d3 = measures(MB, ["--dimension", "3"], "m_d3")
d2 = measures(MB, ["--dimension", "2"], "m_d2")
if plain and d2 and d3:
    check(d2 == plain, "measures --dimension 2 = the default on a flat dump")
    bad = []
    for k, (x2, x3) in enumerate(zip(d2, d3)):
        box = BP[k][1]
        L = [hi - lo for lo, hi in box]
        r = [a["radius"] for a in atoms_b[k].values()]
        phi2 = sum(math.pi * q * q for q in r) / (L[0] * L[1])
        phi3 = sum(4 / 3 * math.pi * q ** 3 for q in r) / (L[0] * L[1] * L[2])
        if not (close(float(x2["volume_fraction"]), phi2) and close(float(x3["volume_fraction"]), phi3)):
            bad.append((k, x2["volume_fraction"], phi2, x3["volume_fraction"], phi3))
        if not close(float(x2["pressure"]) / float(x3["pressure"]), 1.5 * L[2], 1e-9):
            bad.append((k, "pressure", x2["pressure"], x3["pressure"]))
    check(not bad, "measures --dimension 2|3: area / volume fraction from the radii and box, pressure trace/d/V (bad %s)" % bad)
r = run(["measures", "dem"] + MB + ["--dimension", "4"])
check(r.returncode == 2 and "--dimension" in r.stderr, "measures --dimension 4 refused")

# --gravity: pe_grav = -sum m g.x, m = density 4/3 pi r^3 (2D: a sphere's mass)
g1 = measures(MB, ["--gravity", "0,-2.5"], "m_g1")
g2 = measures(MB, ["--gravity", "0.5,-2.5,0", "--density", "3"], "m_g2")
if plain and g1 and g2:
    check(all(float(x["pe_grav"]) == 0 for x in plain), "measures without --gravity: pe_grav 0")
    bad = []
    for k, (x1, x2) in enumerate(zip(g1, g2)):
        at = atoms_b[k].values()
        m = [4 / 3 * math.pi * a["radius"] ** 3 for a in at]
        want1 = sum(mi * 2.5 * a["y"] for mi, a in zip(m, at))
        want2 = sum(3 * mi * (-0.5 * a["x"] + 2.5 * a["y"]) for mi, a in zip(m, at))
        if not (close(float(x1["pe_grav"]), want1) and close(float(x2["pe_grav"]), want2)):
            bad.append((k, x1["pe_grav"], want1, x2["pe_grav"], want2))
    check(not bad, "measures --gravity GX,GY[,GZ]: pe_grav = -sum m g.x (bad %s)" % bad)
r = run(["measures", "dem"] + MB + ["--gravity", "0,x"])
check(r.returncode == 2 and "gravity" in r.stderr, "measures --gravity 0,x refused")

# --kn [--hertz] on A (overlap column 14, radii by id)
MA = ["--atoms", A + "_particles.dump", "--contacts", A + "_contacts.dump", "--columns", MAP_A]
KN = 5e6
lin = measures(MA, ["--kn", repr(KN)], "m_lin")
hz = measures(MA, ["--kn", repr(KN), "--hertz"], "m_hz")
noe = measures(MA, [], "m_noe")
if lin and hz and noe:
    check(all(x["pe_elastic"] == "" for x in noe), "measures without --kn: pe_elastic empty")
    bad = []
    for k, (xl, xh) in enumerate(zip(lin, hz)):
        rad = {i: a["radius"] for i, a in atoms_of(AP[k]).items()}
        el = eh = 0.0
        for row in AC[k][3]:
            d = row[13]
            if d > 0:
                di, dj = 2 * rad[int(row[0])], 2 * rad[int(row[1])]
                el += 0.5 * KN * d * d
                eh += 0.4 * KN * math.sqrt(di * dj / (di + dj)) * d ** 2.5
        if not (close(float(xl["pe_elastic"]), el, 1e-9) and close(float(xh["pe_elastic"]), eh, 1e-9)):
            bad.append((k, xl["pe_elastic"], el, xh["pe_elastic"], eh))
    check(not bad and len(lin) == len(AC), "measures --kn K: sum kn d^2 / 2; --hertz: sum 2/5 kn sqrt(d_i d_j/(d_i+d_j)) d^5/2 (bad %s)" % bad)

# --slabs N --slab-axis y|x --slab-tp on B (y fixed walls, x periodic)


def slab_oracle(k, axis, n):
    (_, box, _, _), at = BP[k], atoms_b[k]
    lo, hi = box[axis]
    L = hi - lo
    periodic = axis == 0

    def slab(x):
        if periodic:
            x = lo + (x - lo) % L
        return min(max(int(math.floor((x - lo) / L * n)), 0), n - 1)
    key = "xyz"[axis]
    parts = [0] * n
    for a in at.values():
        parts[slab(a[key])] += 1
    cont = [[] for _ in range(n)]
    for i, j, w in b_contacts(k):
        xi, xj = at[i][key], at[j][key]
        br = xi - xj
        if periodic:
            br -= L * round(br / L)
        cont[slab(xi - 0.5 * br)].append((i, j, w))
    return parts, cont


for extra, axis, n in ((["--slabs", "4"], 1, 4), (["--slabs", "5", "--slab-axis", "x"], 0, 5),
                       (["--slabs", "3", "--slab-axis", "y", "--slab-tp"], 1, 3)):
    rows = measures(MB, extra, "m_slab_" + re.sub(r"\W", "", "".join(extra)))
    if rows is None:
        continue
    tp = "--slab-tp" in extra
    bad = []
    for k, x in enumerate(rows):
        parts, cont = slab_oracle(k, axis, n)
        for s in range(n):
            p = "slab%d_" % s
            got = (int(x[p + "n_particles"]), int(x[p + "n_contacts"]))
            if got != (parts[s], len(cont[s])):
                bad.append((k, s, got, parts[s], len(cont[s])))
                continue
            if cont[s]:
                mfn = sum(w for _, _, w in cont[s]) / len(cont[s])
                if not close(float(x[p + "mean_fn"]), mfn) or \
                        not close(float(x[p + "coordination"]), 2 * len(cont[s]) / parts[s]):
                    bad.append((k, s, "mean_fn/coordination"))
            if tp:
                if parts[s] == 0:
                    if x[p + "tp0"] != "" or x[p + "tp1"] != "":
                        bad.append((k, s, "tp of an empty slab not empty"))
                    continue
                want = tp0(cont[s])[0] / parts[s]
                if not close(float(x[p + "tp0"]), want) or not float(x[p + "tp1"]) >= 0:
                    bad.append((k, s, "tp0", x[p + "tp0"], want))
            elif p + "tp0" in x:
                bad.append((k, s, "tp0 column without --slab-tp"))
        if sum(int(x["slab%d_n_particles" % s]) for s in range(n)) != 532 or \
                sum(int(x["slab%d_n_contacts" % s]) for s in range(n)) != int(x["n_contacts"]):
            bad.append((k, "sums"))
        if ("slab%d_n_particles" % n) in x:
            bad.append((k, "an extra slab"))
    check(not bad and len(rows) == len(BP),
          "measures %s: per slab particles, contacts (by midpoint), mean |fn|, coordination%s (bad %s)"
          % (" ".join(extra), ", tp0 / particles" if tp else "", bad[:5]))
r = run(["measures", "dem"] + MB + ["--slab-tp"])
check(r.returncode == 2 and "--slabs" in r.stderr, "measures --slab-tp without --slabs refused")
r = run(["measures", "dem"] + MB + ["--slabs", "2", "--slab-axis", "w"])
check(r.returncode == 2 and "--slab-axis" in r.stderr, "measures --slab-axis w refused")

for extra, must in ((["--slab-axis", "x"], "--slabs"), (["--hertz"], "--kn"), (["--rattler-contacts", "0"], "--rattler-contacts"),
                    (["--rattler-contacts", "-3"], "--rattler-contacts")):
    r = run(["measures", "dem"] + MB + extra)
    check(r.returncode == 2 and must in r.stderr and len(r.stderr.strip().splitlines()) == 1,
          "measures %s refused (did nothing), naming %s (%r)" % (" ".join(extra), must, r.stderr[:200]))
r1 = measures(MB, ["--rattler-contacts", "1"], "m_r1")
if r1:
    bad = []
    for k, x in enumerate(r1):
        deg = {i: 0 for i in atoms_b[k]}
        for i, j, _ in b_contacts(k):
            deg[i] += 1
            deg[j] += 1
        if int(x["n_rattlers"]) != sum(1 for d in deg.values() if d < 1):
            bad.append(k)
    check(not bad, "measures --rattler-contacts 1: the particles without contacts (bad %s)" % bad)

# --skip-unmatched
r = run(["measures", "dem", "--atoms", B + "_particles.dump", "--contacts", C7, "--columns", MAP_B])
check(r.returncode == 1 and str(drop) in r.stderr, "measures without --skip-unmatched: refused naming %d" % drop)
rows = measures(["--atoms", B + "_particles.dump", "--contacts", C7, "--columns", MAP_B], ["--skip-unmatched"], "m_skip")
if rows is not None and plain:
    keys = ["timestep", "n_particles", "n_contacts", "mean_fn", "mean_ft", "coordination", "n_rattlers"]
    check([[x[q] for q in keys] for x in rows] == [[x[q] for q in keys] for x in plain if int(x["timestep"]) != drop],
          "measures --skip-unmatched: the 7 matched frames, static measures as in the full pair")

# measures csv --frame-column --particle-columns: the first three frames of B as CSV tables
PC, CC = path("particles.csv"), path("contacts.csv")
with open(PC, "w") as f:
    f.write("step,pid,kind,px,py,pz,rad\n")
    for ts, _, _, _ in BP[:3]:
        for i, a in sorted(atoms_b[[x[0] for x in BP].index(ts)].items()):
            f.write("%d,%d,%d,%r,%r,%r,%r\n" % (ts, i, a["type"], a["x"], a["y"], a["z"], a["radius"]))
with open(CC, "w") as f:
    f.write("step,a,b,force\n")
    for k in range(3):
        for i, j, w in b_contacts(k):
            f.write("%d,%d,%d,%r\n" % (BC[k][0], i, j, w))
MC = ["--particles", PC, "--contacts", CC, "--columns", "id1=a,id2=b,fn=force"]
PCOLS = "id=pid,type=kind,x=px,y=py,z=pz,radius=rad"
rows = measures(MC, ["--frame-column", "step", "--particle-columns", PCOLS, "--wall-types", "3,4"], "m_csv", "csv")
if rows is not None and walls_t:
    keys = ["timestep", "n_particles", "n_contacts", "mean_fn", "coordination", "n_rattlers", "n_wall_contacts", "z_grains"]
    check(len(rows) == 3 and [[x[q] for q in keys] for x in rows] == [[x[q] for q in keys] for x in walls_t[:3]],
          "measures csv --frame-column step --particle-columns ...: the three frames as measures dem gives them")
r = run(["measures", "csv"] + MC + ["--particle-columns", PCOLS])
check(r.returncode != 0 or len(list(csv.DictReader(r.stdout.splitlines()))) != 3,
      "measures csv without --frame-column step: not the three frames (exit %d)" % r.returncode)
r = run(["measures", "csv"] + MC + ["--frame-column", "step"])
check(r.returncode == 1 and "particles.csv" in r.stderr and len(r.stderr.strip().splitlines()) == 1,
      "measures csv without --particle-columns: one line naming the particle file (%r)" % r.stderr[:200])
r = run(["measures", "csv"] + MC + ["--frame-column", "step", "--particle-columns", "id"])
check(r.returncode == 2 and "--particle-columns" in r.stderr, "measures csv --particle-columns id (no =) refused")

print("%d failures" % len(failures))
sys.exit(1 if failures else 0)
