"""Plain outputs and interrupts of the command line (issue 12, items 5 and 6; docs/cli.md,
"Outputs and interrupts"), driven from outside as a user would:

 - a full disk: `--out /dev/full` of measures dem, series dem, diagram dem, xcorr;
   `distance > /dev/full` (stdout); `ulimit -f` (EFBIG, not SIGXFSZ); a read-only folder
   (a read-only bind mount as root, a 0555 folder otherwise): each is exit 1, one line on
   stderr naming the file and the reason, and the previous file left as it was, with no
   temporary beside it;
 - interrupts: measures dem, series dem (dumps fed through a FIFO, so the signal lands
   mid-run for certain) and series images: the first SIGINT/SIGTERM ends the run with exit
   130, one line saying how many frames were written, and the CSV holds exactly that many
   complete rows; a second signal ends the process at once.

Inputs are synthetic (a jittered disk packing written as a LAMMPS dump, the bundled
frame), so nothing here needs ../shared/data.
usage: outputs_test.py FORCESCAPE FRAME.png WORK_DIR"""
import os
import random
import shutil
import signal
import subprocess
import sys
import threading
import time

exe, frame_png, work = sys.argv[1:4]
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
failures = []


def check(cond, what):
    print(("ok:   " if cond else "FAIL: ") + what)
    if not cond:
        failures.append(what)


def run(args, **kw):
    return subprocess.run([exe] + args, capture_output=True, text=True, **kw)


def path(name):
    return os.path.join(work, name)


def listing(folder):
    return sorted(os.listdir(folder))


def messages(stderr):
    """stderr without warnings (--detect-contacts warns that its forces are estimates)."""
    return "\n".join(ln for ln in stderr.strip().splitlines() if "warning:" not in ln)


def one_line_error(r, what, must_contain, rc=1):
    err = messages(r.stderr)
    check(r.returncode == rc, "%s: exit %d (got %d)" % (what, rc, r.returncode))
    check(len(err.splitlines()) == 1, "%s: one line on stderr (got %r)" % (what, err))
    for s in must_contain:
        check(s in err, "%s: %r in %r" % (what, s, err))


# ---- synthetic inputs ------------------------------------------------------------------

def dump_frame(t, n_side=20, seed=0):
    """One frame of a 2D LAMMPS `dump custom` (id type x y z radius): disks on a jittered
    square grid, radius a little over half the spacing so neighbours overlap."""
    rnd = random.Random(seed * 7919 + t)
    rows = []
    for k in range(n_side * n_side):
        x = (k % n_side) + 0.5 + rnd.uniform(-0.05, 0.05)
        y = (k // n_side) + 0.5 + rnd.uniform(-0.05, 0.05)
        rows.append("%d 1 %.6f %.6f 0 %.6f" % (k + 1, x, y, 0.52 + rnd.uniform(0, 0.02)))
    return ("ITEM: TIMESTEP\n%d\nITEM: NUMBER OF ATOMS\n%d\nITEM: BOX BOUNDS ff ff pp\n"
            "0 %d\n0 %d\n-0.5 0.5\nITEM: ATOMS id type x y z radius\n%s\n"
            % (t * 1000, n_side * n_side, n_side, n_side, "\n".join(rows)))


ATOMS = path("atoms.dump")
with open(ATOMS, "w") as f:
    for t in range(40):
        f.write(dump_frame(t))
MEASURES = ["measures", "dem", "--atoms", ATOMS, "--detect-contacts", "--kn", "1000"]
SERIES = ["series", "dem", "--atoms", ATOMS, "--detect-contacts", "--kn", "1000"]
DIAGRAM = ["diagram", "dem", "--atoms", ATOMS, "--detect-contacts", "--kn", "1000", "--frame", "3"]

r = run(MEASURES + ["--out", path("m.csv")])
check(r.returncode == 0 and os.path.getsize(path("m.csv")) > 10 * 1024,
      "measures dem on the synthetic dump: exit 0, more than 10 KB (%s)" % r.stderr.strip())
with open(path("a.csv"), "w") as f:
    f.write("dim,birth,death,essential\n0,1,0.5,0\n0,2,0.25,0\n")
with open(path("b.csv"), "w") as f:
    f.write("dim,birth,death,essential\n0,1,0.4,0\n")
with open(path("x.csv"), "w") as f:
    f.write("x\n" + "".join("%d\n" % (i % 7) for i in range(200)))

# ---- a full disk -----------------------------------------------------------------------

FULL = "No space left on device"
for what, args in [("measures dem", MEASURES), ("series dem", SERIES), ("diagram dem", DIAGRAM),
                   ("xcorr", ["xcorr", path("x.csv"), path("x.csv"), "--max-lag", "5"])]:
    r = run(args + ["--out", "/dev/full"])
    one_line_error(r, what + " --out /dev/full", ["/dev/full", FULL])

# The image commands (forcescape-cv, through the light binary) and the PNG writer.
small = path("small_frames")
os.makedirs(small)
for i in range(3):
    os.link(frame_png, os.path.join(small, "f%d.png" % i))
full_png = path("full.png")  # the image's format follows the name: /dev/full through a link
os.symlink("/dev/full", full_png)
for what, args, named in [("diagram image", ["diagram", "image", frame_png, "--out", "/dev/full"], "/dev/full"),
                          ("series images", ["series", "images", small, "--previews", "0", "--out", "/dev/full"],
                           "/dev/full"),
                          ("preprocess", ["preprocess", frame_png, full_png], full_png)]:
    one_line_error(run(args), what + " to /dev/full", [named, FULL])
check(os.path.islink(full_png), "preprocess to a link to /dev/full: the link stays")
target = path("clean.png")
with open(target, "w") as f:
    f.write("previous\n")
r = subprocess.run(["bash", "-c", "ulimit -f 1; '%s' preprocess '%s' '%s' --threshold none" % (exe, frame_png, target)],
                   capture_output=True, text=True)
one_line_error(r, "preprocess under ulimit -f 1", [target, "File too large"])
check(open(target).read() == "previous\n", "preprocess under ulimit -f 1: the previous file is intact")
r = run(["preprocess", frame_png, target, "--threshold", "none"])
check(r.returncode == 0 and open(target, "rb").read(8) == b"\x89PNG\r\n\x1a\n", "preprocess: a PNG replaces it")

for what, args in [("distance", ["distance", path("a.csv"), path("b.csv"), "--dim", "0"]),
                   ("measures dem (stdout)", MEASURES), ("series dem --out -", SERIES + ["--out", "-"]),
                   ("xcorr (stdout)", ["xcorr", path("x.csv"), path("x.csv"), "--max-lag", "5"]),
                   ("--help", ["--help"])]:
    with open("/dev/full", "w") as full:
        r = subprocess.run([exe] + args, stdout=full, stderr=subprocess.PIPE, text=True)
    one_line_error(r, what + " > /dev/full", [FULL])
with open("/dev/full", "w") as full:
    r = subprocess.run([exe, "distance", path("a.csv"), path("b.csv"), "--dim", "0"], stdout=full,
                       stderr=subprocess.PIPE, text=True)
check(messages(r.stderr) == "forcescape: cannot write to standard output: " + FULL,
      "distance > /dev/full: the message (got %r)" % r.stderr.strip())

# `ulimit -f 10`: writes past 10 KB fail with EFBIG (SIGXFSZ is ignored), the previous
# file stays, no temporary is left.
folder = path("ulimit")
os.makedirs(folder)
for what, args in [("measures dem", MEASURES), ("series dem", SERIES + ["--w2"])]:
    target = os.path.join(folder, "out.csv")
    with open(target, "w") as f:
        f.write("previous\n")
    cmd = " ".join("'%s'" % a for a in [exe] + args + ["--out", target])
    if what == "series dem":  # its CSV is smaller: a lower limit
        cmd = "ulimit -f 1; " + cmd
    else:
        cmd = "ulimit -f 10; " + cmd
    r = subprocess.run(["bash", "-c", cmd], capture_output=True, text=True)
    one_line_error(r, what + " under ulimit -f", [target, "File too large"])
    check(open(target).read() == "previous\n", what + " under ulimit -f: the previous file is intact")
    check(listing(folder) == ["out.csv"], what + " under ulimit -f: no temporary left (%s)" % listing(folder))

# A read-only folder: the previous file stays. Root is not stopped by a 0555 folder, so
# as root the folder is bind-mounted read-only in a private mount namespace.
folder = path("ro")
os.makedirs(folder)
with open(os.path.join(folder, "out.csv"), "w") as f:
    f.write("previous\n")
target = os.path.join(folder, "out.csv")
args = " ".join("'%s'" % a for a in [exe] + MEASURES + ["--out", target])
if os.geteuid() == 0:
    mount = "mount --bind '%s' '%s' && mount -o remount,bind,ro '%s'" % (folder, folder, folder)
    cmd = ["unshare", "-m", "bash", "-c", mount + " && " + args]
    probe = subprocess.run(["unshare", "-m", "bash", "-c", mount], capture_output=True, text=True)
    reason = "Read-only file system"
else:
    os.chmod(folder, 0o555)
    cmd = ["bash", "-c", args]
    probe = subprocess.run(["true"])
    reason = "Permission denied"
if probe.returncode != 0:
    print("SKIP: no read-only folder can be made here (%s)" % (probe.stderr or "").strip())
else:
    r = subprocess.run(cmd, capture_output=True, text=True)
    one_line_error(r, "measures dem into a read-only folder", [target, "cannot open for writing", reason])
    check(open(target).read() == "previous\n", "read-only folder: the previous file is intact")
os.chmod(folder, 0o755)

# An input error after some rows (a truncated last frame) keeps the rows before it, as
# before, and an output error never leaves a half-written target.
trunc = path("trunc.dump")
with open(trunc, "w") as f:
    for t in range(3):
        f.write(dump_frame(t))
    f.write(dump_frame(3)[:300])
r = run(SERIES[:3] + [trunc] + SERIES[4:] + ["--out", path("trunc.csv")])
check(r.returncode == 1, "series dem on a truncated dump: exit 1 (%s)" % r.stderr.strip())
lines = open(path("trunc.csv")).read().splitlines() if os.path.exists(path("trunc.csv")) else []
check(len(lines) == 4, "series dem on a truncated dump: header and the 3 complete frames kept (%d lines)" % len(lines))

# ---- interrupts ------------------------------------------------------------------------


def complete_rows(csv_path):
    """(header fields, rows) of a CSV, every row checked to be whole."""
    data = open(csv_path).read()
    check(data.endswith("\n"), csv_path + ": ends with a newline (no half row)")
    lines = data.splitlines()
    fields = lines[0].count(",")
    bad = [ln for ln in lines[1:] if ln.count(",") != fields]
    check(not bad, csv_path + ": every row has the header's %d fields (%d do not)" % (fields + 1, len(bad)))
    return lines[0], lines[1:]


def interrupted_message(err, expect_file):
    """The count of 'interrupted: N complete frames written to F', or -1."""
    lines = messages(err).splitlines()
    check(len(lines) == 1, "interrupt: one line on stderr (got %r)" % messages(err))
    line = lines[-1] if lines else ""
    check("interrupted" in line and expect_file in line, "interrupt: the line names %s: %r" % (expect_file, line))
    try:
        return int(line.split("interrupted: ")[1].split(" ")[0])
    except (IndexError, ValueError):
        return -1


FED = 150  # 2 MB of frames: past the dump reader's 1 MB buffer (it reads in 1 MB pieces)


def fifo_run(args, out, sig, feed_after=1):
    """Runs args with --atoms on a FIFO: FED frames (written as the command reads them),
    then `sig` while the command waits for more, then `feed_after` more frames and the
    end. Returns (proc, stderr, seconds from the signal to the exit)."""
    fifo = path("atoms.fifo")
    if os.path.exists(fifo):
        os.unlink(fifo)
    os.mkfifo(fifo)
    a = list(args)
    a[a.index("--atoms") + 1] = fifo
    p = subprocess.Popen([exe] + a + ["--out", out], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    w = open(fifo, "w")
    for t in range(FED):
        w.write(dump_frame(t))
    w.flush()
    time.sleep(1.5)  # the command has worked through what it read and waits in read()
    t0 = time.time()
    p.send_signal(sig)
    time.sleep(0.3)

    def feed():
        try:
            for t in range(FED, FED + feed_after):
                w.write(dump_frame(t))
            w.close()
        except (BrokenPipeError, OSError):
            pass
    threading.Thread(target=feed, daemon=True).start()
    out_, err = p.communicate(timeout=60)
    os.unlink(fifo)
    return p, err, time.time() - t0


for what, args, sig in [("measures dem", MEASURES, signal.SIGINT), ("series dem", SERIES + ["--w2"], signal.SIGTERM)]:
    out = path("int_%s.csv" % what.replace(" ", "_"))
    with open(out, "w") as f:
        f.write("previous\n")
    p, err, secs = fifo_run(args, out, sig, feed_after=3)
    check(p.returncode == 130, "%s interrupted: exit 130 (got %d; %r)" % (what, p.returncode, err.strip()))
    n = interrupted_message(err, out)
    head, rows = complete_rows(out)
    check(head.startswith("timestep,"), what + " interrupted: the CSV (not the previous file) at its path")
    check(1 <= len(rows) < FED + 3, "%s interrupted: stopped early with complete frames (%d rows of %d)"
          % (what, len(rows), FED + 3))
    check(n == len(rows), "%s interrupted: the line says %d frames, the CSV has %d rows" % (what, n, len(rows)))
    check(secs < 5, "%s interrupted: exited %.1f s after the signal" % (what, secs))
    check(listing(work).count(".%s" % os.path.basename(out)) == 0 and
          not [f for f in listing(work) if f.startswith("." + os.path.basename(out))],
          what + " interrupted: no temporary left")

# A second signal ends the process at once, even while it waits for input.
fifo = path("atoms2.fifo")
os.mkfifo(fifo)
p = subprocess.Popen([exe, "series", "dem", "--atoms", fifo, "--detect-contacts", "--out", path("int2.csv")],
                     stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
w = open(fifo, "w")
w.write(dump_frame(0))
w.flush()
time.sleep(1.0)
p.send_signal(signal.SIGINT)
time.sleep(0.5)
check(p.poll() is None, "series dem: the first SIGINT does not kill a process waiting for input")
p.send_signal(signal.SIGINT)
try:
    p.wait(timeout=5)
    check(p.returncode == -signal.SIGINT, "series dem: the second SIGINT ends it (returncode %d)" % p.returncode)
except subprocess.TimeoutExpired:
    p.kill()
    check(False, "series dem: the second SIGINT ends it")
w.close()

# series images: a long sequence (the bundled frame, hard-linked 3000 times), interrupted
# after a second; before, it was killed with a 0-byte CSV.
frames = path("frames")
os.makedirs(frames)
for i in range(3000):
    os.link(frame_png, os.path.join(frames, "f%04d.png" % i))
out = path("series_images.csv")
p = subprocess.Popen([exe, "series", "images", frames, "--w2", "--threads", "1", "--previews", "0",
                      "--out", out], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
time.sleep(1.5)
t0 = time.time()
p.send_signal(signal.SIGINT)
_, err = p.communicate(timeout=60)
secs = time.time() - t0
check(p.returncode == 130, "series images interrupted: exit 130 (got %d; %r)" % (p.returncode, err.strip()))
n = interrupted_message(err, out)
head, rows = complete_rows(out)
check(head.startswith("frame,file,"), "series images interrupted: header present (never a 0-byte file)")
check(len(rows) < 3000, "series images interrupted: stopped early (%d of 3000 rows)" % len(rows))
check(n == len(rows), "series images interrupted: the line says %d frames, the CSV has %d rows" % (n, len(rows)))
check([r.split(",")[0] for r in rows] == [str(i) for i in range(len(rows))],
      "series images interrupted: rows 0..%d in order" % (len(rows) - 1))
check(secs < 5, "series images interrupted: exited %.1f s after the signal" % secs)

if failures:
    print("%d failure(s)" % len(failures))
    sys.exit(1)
print("all passed")
