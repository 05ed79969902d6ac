"""No output may be an input (issue 12, item 3), for every plain command: an --out (or a
positional output) that is one of the command's own input files -- by name, through a
symlink or a hard link -- is one line naming it, a non-zero exit, and the input untouched.
usage: output_is_input_test.py FORCESCAPE WORK_DIR SHARED_DATA"""
import os
import shutil
import subprocess
import sys

exe, work, shared = os.path.abspath(sys.argv[1]), sys.argv[2], sys.argv[3]
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
fails = []


def run(args):
    return subprocess.run([exe] + args, capture_output=True, text=True, cwd=work)


def expect_refused(name, args, victim):
    before = open(victim, "rb").read()
    r = run(args)
    lines = [x for x in r.stderr.splitlines() if x.strip()]
    if r.returncode == 0 or len(lines) != 1 or "is an input of this command" not in lines[0]:
        fails.append("%s: exit %d, stderr %r" % (name, r.returncode, r.stderr))
    if open(victim, "rb").read() != before:
        fails.append("%s: the input was changed" % name)
    leftovers = [f for f in os.listdir(os.path.dirname(victim)) if f.startswith(".")]
    if leftovers:
        fails.append("%s: temporaries left: %s" % (name, leftovers))


r = run(["demo", "--out", "d", "--frames", "60", "--size", "48", "--quiet"])
if r.returncode != 0:
    sys.exit("demo: " + r.stderr)
frame = os.path.join(work, "d", "frames", "frame_0003.png")
expect_refused("preprocess in in", ["preprocess", frame, frame], frame)
os.symlink(frame, os.path.join(work, "link.png"))
expect_refused("preprocess in link-to-in", ["preprocess", frame, "link.png"], frame)
os.link(frame, os.path.join(work, "hard.png"))
expect_refused("preprocess in hardlink-to-in", ["preprocess", "hard.png", frame], frame)
expect_refused("series images --out a frame", ["series", "images", "d/frames", "--out", frame], frame)
expect_refused("diagram image --out itself", ["diagram", "image", frame, "--out", frame], frame)
with open(os.path.join(work, "g.csv"), "w") as f:
    f.write("u,v,weight\n0,1,3\n1,2,2\n0,2,1\n")
expect_refused("diagram graph --out itself", ["diagram", "graph", "g.csv", "--out", "g.csv"], os.path.join(work, "g.csv"))
sig = os.path.join(work, "d", "slider.csv")
expect_refused("xcorr --out its input", ["xcorr", sig, sig, "--x-column", "force", "--y-column", "velocity",
                                         "--max-lag", "3", "--out", sig], sig)
expect_refused("events --out its input", ["events", sig, "--column", "velocity", "--time-column", "time",
                                          "--out", sig], sig)
dem = os.path.join(shared, "dem", "B_shear")
if os.path.isdir(dem):
    atoms = os.path.join(work, "atoms.dump")
    shutil.copy(os.path.join(dem, "B_shear_particles.dump"), atoms)
    expect_refused("measures dem --out the atom dump",
                   ["measures", "dem", "--atoms", atoms, "--contacts", os.path.join(dem, "B_shear_contacts.dump"),
                    "--columns", "id1=2,id2=3,fn=5,fnx=6,fny=7,fnz=8,ftx=9,fty=10,ftz=11,ft=12", "--out", atoms], atoms)
elif os.environ.get("FORCESCAPE_REQUIRE_DATA") == "1":
    fails.append("shared data not found: " + dem)
else:
    print("SKIPPED (no shared data): measures dem --out the atom dump")
for f in fails:
    print("FAIL: " + f)
if fails:
    sys.exit(1)
print("every output that is an input refused, the input untouched")
