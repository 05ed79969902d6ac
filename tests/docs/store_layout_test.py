"""docs/store.md names every group, dataset and attribute a store has (store_layout.py).

Runs that between them write every part of the store: `forcescape demo`; an image run over
the demo's frames with every per-frame and analysis key that adds objects (global
rescale, bands, image measures, W2, change maps, tracks, cycles, heat map, moving-window
and block-surrogate correlations, a failing pair, slip statistics, size groups, the
bootstrap AUC, a signal file with a units row); a run without slips (the groups' and the
AUC's errors); and, on the shared B_shear dumps, a DEM run (classical measures with mu,
dynamic measures, change maps by contact and particle, tracks, cycles, heat map) and one
with contacts detected from geometry. Each store is walked with h5py and every name
checked against the doc's layout table. Fails (does not skip) on a missing oracle or
missing data under FORCESCAPE_REQUIRE_ORACLES=1 / FORCESCAPE_REQUIRE_DATA=1.

    store_layout_test.py FORCESCAPE WORKDIR SHARED_DATA DOC
"""
import os
import shutil
import subprocess
import sys

here = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(here, "..", "support"))
sys.path.insert(0, here)
from require import missing_data, missing_oracle  # noqa: E402

exe, work, shared, doc = (os.path.abspath(a) for a in sys.argv[1:5])
try:
    import h5py  # noqa: F401
except ImportError as e:
    missing_oracle("python3-h5py (%s)" % e)
import store_layout  # noqa: E402


def run(args, cwd):
    r = subprocess.run(args, capture_output=True, text=True, cwd=cwd, timeout=300)
    if r.returncode != 0:
        print("FAIL %s: exit %d\n%s%s" % (" ".join(args), r.returncode, r.stdout, r.stderr))
        sys.exit(1)


def write(path, text):
    with open(path, "w") as f:
        f.write(text)
    return path


shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
run([exe, "demo", "--out", "demo", "--frames", "120", "--size", "64", "--quiet"], work)
stores = [os.path.join(work, "demo", "demo.h5")]

# The demo's signals with a units row (a test machine's export) and a constant column.
with open(os.path.join(work, "demo", "slider.csv")) as f:
    lines = f.read().split("\n")
head = lines[0].split(",")
out = [lines[0] + ",flat", ",".join("s" if h == "time" else "N" if h == "force" else "" for h in head) + ","]
out += [l + ",1" for l in lines[1:] if l]
write(os.path.join(work, "signals.csv"), "\n".join(out) + "\n")

IMAGE = """[run]
name = "layout %(name)s"
store = "%(name)s.h5"

[frames]
source = "demo/frames/"
rate = 30.0

[preprocess]
threshold = 40
rescale = "global"
close_radius = 1

[signals.force]
file = "signals.csv"
time = "time"
column = "force"

[signals.velocity]
file = "signals.csv"
time = "time"
column = "velocity"

[signals.flat]
file = "signals.csv"
time = "time"
column = "flat"

[compute]
dims = [0, 1]
measures = ["tp", "count", "mean_lifespan"]
bands = [0, 100, 256]
image_measures = true
w2 = [0, 1]
change_maps = true
tracks = true
cycles = 2
heatmap = [0, 12]

[correlate]
pairs = ["force:tp0", "flat:tp1"]
max_lag = 5
surrogates = 20
surrogate = "block"
block = 4
window = 20

[events]
velocity = "velocity"
%(events)s
before = 8
after = 4
series = ["force", "tp0"]
predict = ["tp0"]
bootstrap = 20
block = 5
seed = 3
stats = true
size_groups = 2
"""
for name, events in (("image", ""), ("noslip", "coarse = 1000")):
    write(os.path.join(work, name + ".toml"), IMAGE % {"name": name, "events": events})
    run([exe, "run", name + ".toml"], work)
    stores.append(os.path.join(work, name + ".h5"))

with open(doc, encoding="utf-8") as f:
    doc_text = f.read()


def check(stores):
    miss = store_layout.missing(doc_text, stores)
    for m in miss:
        print("FAIL docs/store.md does not name %s" % m)
    print("%s: %d objects and attributes of %d stores not in %s" % ("FAIL" if miss else "ok", len(miss), len(stores), doc))
    return not miss


bshear = os.path.join(shared, "dem", "B_shear")
if not os.path.exists(os.path.join(bshear, "B_shear_contacts.dump")):
    if not check(stores):  # the image stores' names are checked all the same
        sys.exit(1)
    missing_data("%s (the B_shear dumps: the DEM part of the store)" % bshear)
for f in ("B_shear_particles.dump", "B_shear_contacts.dump", "B_shear_wall.txt"):
    shutil.copy(os.path.join(bshear, f), work)
DEM = """[run]
name = "layout %(name)s"
store = "%(name)s.h5"

[dem]
atoms = "B_shear_particles.dump"
%(contacts)s
wall_types = [3, 4]
exclude_walls = true
mu = 0.5
dt = 0.0002

[select]
first = 1

[signals.spring_force]
file = "B_shear_wall.txt"
time = "time"
column = "F_spring"

[compute]
dims = [0, 1]
classical = true
%(more)s
"""
CONTACTS = ('contacts = "B_shear_contacts.dump"\n'
            'columns = "id1=2,id2=3,fn=5,fnx=6,fny=7,fnz=8,ftx=9,fty=10,ftz=11,ft=12"')
for name, contacts, more in (("dem", CONTACTS, "dynamic = true\nw2 = [0, 1]\nchange_maps = true\ntracks = true\n"
                                               "cycles = 2\nheatmap = [0, 4]\n"),
                             ("detected", "detect_contacts = true", "")):
    write(os.path.join(work, name + ".toml"), DEM % {"name": name, "contacts": contacts, "more": more})
    run([exe, "run", name + ".toml"], work)
    stores.append(os.path.join(work, name + ".h5"))

sys.exit(0 if check(stores) else 1)
