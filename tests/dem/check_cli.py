"""forcescape measures/diagram/series dem on the real dumps, checked against an
independent computation from the raw text (dem_raw.py) and the reference CSVs; and the
CLI on bad input: non-zero exit and one line on stderr naming the file and timestep.
usage: check_cli.py FORCESCAPE DEM_DATA_DIR WORK_DIR   (exit 77 = skipped; a failure with
FORCESCAPE_REQUIRE_DATA=1, tests/support/require.py)"""
import csv
import os
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import dem_raw  # noqa: E402

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from require import missing_data  # noqa: E402

exe, data, work = sys.argv[1:4]
os.makedirs(work, exist_ok=True)
failures = []


def check(cond, what):
    if not cond:
        failures.append(what)
        print("FAIL:", what)


def run(args):
    return subprocess.run([exe] + args, capture_output=True, text=True)


def bad(args, must_contain, what):
    r = run(args)
    err = r.stderr.strip()
    check(r.returncode != 0, what + ": non-zero exit")
    check(len(err.splitlines()) == 1, what + ": one line on stderr, got %r" % err)
    for s in must_contain:
        check(s in err, what + ": %r in %r" % (s, err))


if not os.path.exists(os.path.join(data, "README.md")):
    missing_data("real DEM dumps not found at %s" % data)

A = os.path.join(data, "A_mu0p1", "A_mu0p1")
B = os.path.join(data, "B_shear", "B_shear")
MAP_A = "id1=1,id2=2,fnx=7,fny=8,fnz=9,ftx=10,fty=11,ftz=12,overlap=14"
MAP_B = "id1=2,id2=3,fn=5,fnx=6,fny=7,fnz=8,ftx=9,fty=10,ftz=11,ft=12"
for name, base, cmap, fn_cols, mu in [("A", A, MAP_A, [6, 7, 8], "0.1"), ("B", B, MAP_B, [4], "0.5")]:
    out = os.path.join(work, name + "_measures.csv")
    r = run(["measures", "dem", "--atoms", base + "_particles.dump", "--contacts",
             base + "_contacts.dump", "--columns", cmap, "--mu", mu, "--out", out])
    check(r.returncode == 0, name + ": measures dem exit 0: " + r.stderr)
    rows = list(csv.DictReader(open(out)))
    head = open(out).readline().strip().split(",")
    check(head[:7] == ["timestep", "n_particles", "n_contacts", "mean_fn", "mean_ft",
                       "mean_ft_over_fn", "coordination"], name + ": contract columns first")
    raw = dem_raw.contact_stats(base + "_contacts.dump", 0 if name == "A" else 1,
                                1 if name == "A" else 2, fn_cols)
    check(len(rows) == len(raw), name + ": one row per frame")
    natoms = [len(rws) for _, _, rws in dem_raw.frames(base + "_particles.dump")]
    for row, (ts, n, mean_fn), na in zip(rows, raw, natoms):
        check(int(row["timestep"]) == ts, name + " timestep")
        check(int(row["n_contacts"]) == n, "%s %d n_contacts %s vs %d" % (name, ts, row["n_contacts"], n))
        check(dem_raw.close(float(row["mean_fn"]), mean_fn, 1e-12), "%s %d mean_fn %s vs %r" % (name, ts, row["mean_fn"], mean_fn))
        check(dem_raw.close(float(row["coordination"]), 2.0 * n / na, 1e-12), "%s %d coordination" % (name, ts))
    ref = list(csv.DictReader(open(base + "_measures_ref.csv")))
    for row, rr in zip(rows, ref):
        for k in ["mean_ft", "mean_ft_over_fn", "sliding_fraction"]:
            check(dem_raw.close(float(row[k]), float(rr[k]), 1e-8), "%s %s %s: %s vs %s" % (name, rr["timestep"], k, row[k], rr[k]))

# diagram dem: frame 2 of B; essential points at the floor, contract header.
out = os.path.join(work, "B_diagram.csv")
r = run(["diagram", "dem", "--atoms", B + "_particles.dump", "--contacts", B + "_contacts.dump",
         "--frame", "2", "--columns", MAP_B, "--out", out])
check(r.returncode == 0, "diagram dem exit 0: " + r.stderr)
pts = list(csv.DictReader(open(out)))
check(open(out).readline().startswith("dim,birth,death,essential,birth_u,birth_v,death_u,death_v"), "diagram header")
check(all(float(p["birth"]) >= float(p["death"]) for p in pts), "birth >= death")
n0 = sum(1 for p in pts if p["dim"] == "0")
ess0 = sum(1 for p in pts if p["dim"] == "0" and p["essential"] == "1")
check(ess0 >= 1 and n0 > ess0, "dim 0 has essential and finite points")
# The strongest contact of the frame is the birth of the first essential class.
_, _, rows = list(dem_raw.frames(B + "_contacts.dump"))[2]
check(max(float(p["birth"]) for p in pts) == max(abs(r_[4]) for r_ in rows), "max birth = max |fn|")

# series dem: rows = frames; tp0/n0 agree with diagram dem at the same frame.
out = os.path.join(work, "B_series.csv")
r = run(["series", "dem", "--atoms", B + "_particles.dump", "--contacts", B + "_contacts.dump",
         "--columns", MAP_B, "--w2", "--out", out])
check(r.returncode == 0, "series dem exit 0: " + r.stderr)
ser = list(csv.DictReader(open(out)))
check(open(out).readline().strip() == "timestep,tp0,tp1,n0,n1,w2_0,w2_1", "series header")
check(len(ser) == 8, "series: 8 frames")
check(ser[0]["w2_0"] == "" and ser[1]["w2_0"] != "", "w2 empty on the first row only")
check(int(ser[2]["n0"]) == n0, "series n0 = diagram n0 at frame 2")
tp0 = sum(float(p["birth"]) - float(p["death"]) for p in pts if p["dim"] == "0")
check(dem_raw.close(float(ser[2]["tp0"]), tp0, 1e-9), "series tp0 = diagram tp0")

# gzip-compressed copies give the same bytes; a named column as the weight.
import gzip
gzA, gzC = os.path.join(work, "B_p.dump.gz"), os.path.join(work, "B_c.dump.gz")
for src, dst in [(B + "_particles.dump", gzA), (B + "_contacts.dump", gzC)]:
    with open(src, "rb") as f, gzip.open(dst, "wb") as g:
        g.write(f.read())
plain = run(["measures", "dem", "--atoms", B + "_particles.dump", "--contacts", B + "_contacts.dump", "--columns", MAP_B])
gz = run(["measures", "dem", "--atoms", gzA, "--contacts", gzC, "--columns", MAP_B])
check(plain.returncode == 0 and plain.stdout == gz.stdout and len(plain.stdout) > 100, "gzip input gives identical output")
r = run(["diagram", "dem", "--atoms", B + "_particles.dump", "--contacts", B + "_contacts.dump", "--frame", "0",
         "--columns", MAP_B, "--weight", "c_cpl[9]", "--dims", "0"])
_, _, rows0 = next(dem_raw.frames(B + "_contacts.dump"))
births = [float(l.split(",")[1]) for l in r.stdout.strip().split("\n")[1:]]
check(r.returncode == 0 and max(births) == max(abs(x[11]) for x in rows0), "--weight c_cpl[9]: max birth = max |ft|")
r = run(["diagram", "dem", "--atoms", B + "_particles.dump", "--contacts", B + "_contacts.dump", "--frame", "8",
         "--columns", MAP_B])
check(r.returncode != 0 and "frame 8" in r.stderr and len(r.stderr.strip().splitlines()) == 1, "frame beyond the end")

# PeGS2: n_contacts = distinct disk pairs + wall rows, per frame, from the raw text.
P = os.path.join(os.path.dirname(data), "photoelastic", "pegs2_step09", "pegs2_solution_luedkej")
if os.path.exists(os.path.join(P, "Adjacency_list.txt")):
    want = {}
    for line in open(os.path.join(P, "Adjacency_list.txt")):
        f, a, b = [int(float(x)) for x in line.split(",")[:3]]
        want.setdefault(f, set()).add((min(a, b), max(a, b)) if b != -1 else (a, -1))
    r = run(["measures", "pegs2", "--positions", os.path.join(P, "particle_positions.txt"),
             "--adjacency", os.path.join(P, "Adjacency_list.txt")])
    got = {int(x["timestep"]): int(x["n_contacts"]) for x in csv.DictReader(r.stdout.splitlines())}
    check(r.returncode == 0 and got == {f: len(v) for f, v in want.items()}, "pegs2 n_contacts %r" % got)

# Bad input through the CLI.
def write(name, text):
    p = os.path.join(work, name)
    with open(p, "w") as f:
        f.write(text)
    return p

def atoms(ts, rows, n):
    return ("ITEM: TIMESTEP\n%d\nITEM: NUMBER OF ATOMS\n%d\nITEM: BOX BOUNDS pp pp pp\n0 10\n0 10\n0 10\n"
            "ITEM: ATOMS id type x y z radius\n%s" % (ts, n, rows))

def local(ts, rows, n):
    return ("ITEM: TIMESTEP\n%d\nITEM: NUMBER OF ENTRIES\n%d\nITEM: BOX BOUNDS pp pp pp\n0 10\n0 10\n0 10\n"
            "ITEM: ENTRIES c[1] c[2] c[3]\n%s" % (ts, n, rows))

good_a = write("good_a.dump", atoms(100, "1 1 1 1 1 0.5\n2 1 2 1 1 0.5\n", 2))
cm = "id1=c[1],id2=c[2],fn=c[3]"
for args, must, what in [
    (["--atoms", good_a, "--contacts", write("trunc.dump", local(100, "1 2 3\n", 2))], ["trunc.dump", "timestep 100", "truncated"], "truncated frame"),
    (["--atoms", good_a, "--contacts", write("unk.dump", local(100, "1 9 3\n", 1))], ["unk.dump", "timestep 100", "unknown atom id 9"], "unknown id"),
    (["--atoms", good_a, "--contacts", write("mis.dump", local(200, "1 2 3\n", 1))], ["mis.dump", "timestep 200", "mismatched"], "mismatched timesteps"),
    (["--atoms", write("nan.dump", atoms(100, "1 1 nan 1 1 0.5\n2 1 2 1 1 0.5\n", 2)), "--contacts", write("ok.dump", local(100, "1 2 3\n", 1))], ["nan.dump", "timestep 100", "non-finite position"], "NaN position"),
    (["--atoms", good_a, "--contacts", write("ok2.dump", local(100, "1 2 3\n", 1)), "--columns", "id1=c[1],id2=c[2],fn=c[7]"], ["ok2.dump", "timestep 100", "c[7]"], "missing column"),
]:
    if "--columns" not in args:
        args = args + ["--columns", cm]
    bad(["measures", "dem"] + args, must, what)
bad(["measures", "dem", "--atoms", good_a, "--contacts", good_a, "--columns", "id1=1"], ["id2"], "incomplete column map")

# Issue 14.5: a complex above the memory budget is refused naming its frame (diagram dem
# named the contact file only; series dem built every frame's complex unchecked).
pair_b = ["--atoms", B + "_particles.dump", "--contacts", B + "_contacts.dump", "--columns", MAP_B, "--memory-budget", "100K"]
bad(["diagram", "dem"] + pair_b + ["--frame", "3", "--out", os.path.join(work, "budget.csv")],
    ["B_shear_contacts.dump: timestep 1400000: the flag complex of", "above the memory budget of 100 KB"], "diagram dem over budget")
bad(["series", "dem"] + pair_b + ["--out", os.path.join(work, "budget.csv")],
    ["B_shear_contacts.dump: timestep 290000: the flag complex of", "above the memory budget of 100 KB"], "series dem over budget")

if failures:
    print("%d failure(s)" % len(failures))
    sys.exit(1)
print("ok")
