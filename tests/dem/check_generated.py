"""Runs a small LAMMPS or LIGGGHTS input script (tests/dem/inputs/) to make a fresh dump
pair, then checks `forcescape measures dem` on it: n_contacts and mean_fn against an
independent reading of the raw text (dem_raw.py), coordination, and the virial pressure
against the engine's own pair-virial pressure (fix print of compute pressure ... virial).
usage: check_generated.py lammps|liggghts ENGINE_BINARY INPUTS_DIR FORCESCAPE WORK_DIR
exit 77 = skipped (engine binary missing); with FORCESCAPE_REQUIRE_ORACLES=1 a missing
engine or python3-gudhi is a failure (tests/support/require.py)."""
import csv
import os
import shutil
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import dem_raw  # noqa: E402

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from require import missing_oracle  # noqa: E402

engine, binary, inputs, exe, work = sys.argv[1:6]
if not binary or binary.endswith("NOTFOUND") or not shutil.which(binary):
    missing_oracle("%s binary not found (%r); install the Debian package (lammps, liggghts)" % (engine, binary))
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
script = os.path.join(inputs, "in.lammps_2d" if engine == "lammps" else "in.liggghts_3d")
r = subprocess.run([binary, "-in", script, "-log", "log.txt"], cwd=work, capture_output=True, text=True, timeout=240)
if r.returncode != 0:
    print(r.stdout[-2000:], r.stderr[-2000:])
    sys.exit(1)
if engine == "lammps":
    cmap, id1, id2, fn_cols = "id1=2,id2=3,fn=5,fnx=6,fny=7,fnz=8,ftx=9,fty=10,ftz=11,ft=12", 1, 2, [4]
else:
    cmap, id1, id2, fn_cols = "id1=1,id2=2,fnx=7,fny=8,fnz=9,ftx=10,fty=11,ftz=12,overlap=14", 0, 1, [6, 7, 8]
atoms, contacts = os.path.join(work, "particles.dump"), os.path.join(work, "contacts.dump")
out = os.path.join(work, "measures.csv")
r = subprocess.run([exe, "measures", "dem", "--atoms", atoms, "--contacts", contacts, "--columns", cmap,
                    "--out", out], capture_output=True, text=True)
if r.returncode != 0:
    print(r.stderr)
    sys.exit(1)
rows = list(csv.DictReader(open(out)))
raw = dem_raw.contact_stats(contacts, id1, id2, fn_cols)
natoms = [len(x[2]) for x in dem_raw.frames(atoms)]
press = {}
for line in open(os.path.join(work, "thermo.txt")):
    if line.strip() and not line.startswith("#"):
        s, p = line.split()
        press[int(s)] = float(p)
failures = 0
compared = 0
if len(rows) != len(raw) or len(rows) < 4:
    print("FAIL: %d rows for %d frames" % (len(rows), len(raw)))
    failures += 1
for row, (ts, n, mean_fn), na in zip(rows, raw, natoms):
    ok = int(row["timestep"]) == ts and int(row["n_contacts"]) == n and n > 0
    ok = ok and dem_raw.close(float(row["mean_fn"]), mean_fn, 1e-12)
    ok = ok and dem_raw.close(float(row["coordination"]), 2.0 * n / na, 1e-12)
    if ts in press:
        compared += 1
        ok = ok and dem_raw.close(float(row["pressure"]), press[ts], 1e-4)
    print("%s timestep %d: n_contacts %s/%d mean_fn %s/%r pressure %s/%s %s" % (
        engine, ts, row["n_contacts"], n, row["mean_fn"], mean_fn, row["pressure"], press.get(ts), "ok" if ok else "FAIL"))
    failures += not ok
if engine == "lammps":
    # LAMMPS' own gzip dumps (dump custom/gz, local/gz) must give the same CSV bytes.
    outz = os.path.join(work, "measures_gz.csv")
    r = subprocess.run([exe, "measures", "dem", "--atoms", atoms + ".gz", "--contacts", contacts + ".gz",
                        "--columns", cmap, "--out", outz], capture_output=True, text=True)
    same = r.returncode == 0 and open(out).read() == open(outz).read()
    print("lammps gzip dumps: %s" % ("identical measures" if same else "FAIL " + r.stderr))
    failures += not same
# The last frame's diagram (dims 0..2) against GUDHI on the same graph, built here
# from the raw text: Simplex_tree at -weight, vertices at -max incident weight, flag
# expansion to dim 3, Z/2 cohomology with persistence_dim_max; exact multisets.
try:
    import gudhi
except ImportError:
    gudhi = None
if gudhi is None:
    if os.environ.get("FORCESCAPE_REQUIRE_ORACLES", "") not in ("", "0"):
        missing_oracle("python3-gudhi (import gudhi) for the diagram check")
    print("note: python3-gudhi missing, diagram check skipped (FORCESCAPE_REQUIRE_ORACLES=1 makes this a failure)")
else:
    import math
    frames_c = list(dem_raw.frames(contacts))
    last = len(frames_c) - 1
    _, _, rws = frames_c[last]
    edges = {}
    for x in rws:
        a, b = int(x[id1]), int(x[id2])
        key = (min(a, b), max(a, b))
        if key in edges:
            continue
        edges[key] = abs(x[fn_cols[0]]) if len(fn_cols) == 1 else math.sqrt(sum(x[c] ** 2 for c in fn_cols))
    st = gudhi.SimplexTree()
    vmax = {}
    for (a, b), w in edges.items():
        vmax[a] = max(vmax.get(a, 0.0), w)
        vmax[b] = max(vmax.get(b, 0.0), w)
    for v, w in vmax.items():
        st.insert([v], -w)
    for (a, b), w in edges.items():
        st.insert([a, b], -w)
    st.expansion(3)
    gd = []
    for dim, (b, d) in st.persistence(homology_coeff_field=2, min_persistence=0, persistence_dim_max=True):
        if dim > 2:
            continue
        birth, death = -b, (0.0 if math.isinf(d) else -d)
        if birth != death:
            gd.append((dim, birth, death))
    r = subprocess.run([exe, "diagram", "dem", "--atoms", atoms, "--contacts", contacts, "--columns", cmap,
                        "--frame", str(last), "--dims", "0,1,2"], capture_output=True, text=True)
    eng = [(int(x["dim"]), float(x["birth"]), float(x["death"])) for x in csv.DictReader(r.stdout.splitlines())]
    same = r.returncode == 0 and sorted(eng) == sorted(gd)
    print("%s frame %d diagram vs GUDHI: %d points per dim %s: %s" % (
        engine, last, len(eng), [sum(1 for p in eng if p[0] == k) for k in range(3)], "identical" if same else "FAIL"))
    failures += not same
if compared < 4:
    print("FAIL: only %d frames with a thermo pressure" % compared)
    failures += 1
sys.exit(1 if failures else 0)
