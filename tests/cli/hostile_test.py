"""Hostile inputs and options that did nothing (issue 14, items 2, 4, 5), from outside:
each is refused with exit 1 (input) or 2 (usage) and ONE line on stderr naming the
file/option and what is valid, or accepted on purpose. Memory cases run under
`ulimit -v` (2 GB) with a small --memory-budget, so no case can use more.
usage: hostile_test.py FORCESCAPE WORK_DIR"""
import gzip
import os
import shutil
import struct
import subprocess
import sys
import zlib

exe, work = sys.argv[1:3]
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
failures = []


def check(cond, what):
    print(("ok:   " if cond else "FAIL: ") + what)
    if not cond:
        failures.append(what)


def path(name):
    return os.path.join(work, name)


def run(args, limit_kb=2_000_000):
    cmd = "ulimit -v %d; exec \"$@\"" % limit_kb
    return subprocess.run(["bash", "-c", cmd, "bash", exe] + args, capture_output=True, text=True)


def warnings_out(stderr):
    return [ln for ln in stderr.strip().splitlines() if "warning:" not in ln]


def refused(r, what, must_contain, rc=1):
    err = warnings_out(r.stderr)
    check(r.returncode == rc, "%s: exit %d (got %d: %r)" % (what, rc, r.returncode, r.stderr[:300]))
    check(len(err) == 1, "%s: one line on stderr (got %d)" % (what, len(err)))
    for s in must_contain:
        check(s in r.stderr, "%s: %r in %r" % (what, s, r.stderr[:400]))


def write(name, text, mode="w"):
    with open(path(name), mode) as f:
        f.write(text)
    return path(name)


def png_grey(name, w, h, pixel):
    """An 8-bit greyscale PNG, row by row through zlib (no numpy here)."""
    comp = zlib.compressobj(9)
    data = b""
    for y in range(h):
        data += comp.compress(b"\0" + bytes(pixel(x, y) for x in range(w)) if w <= 4096 else
                              b"\0" + (bytes([0, 255]) * (w // 2) if y % 2 == 0 else bytes([255, 0]) * (w // 2)))
    data += comp.flush()

    def chunk(t, d):
        return struct.pack(">I", len(d)) + t + d + struct.pack(">I", zlib.crc32(t + d) & 0xffffffff)
    with open(path(name), "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 0, 0, 0, 0)) +
                chunk(b"IDAT", data) + chunk(b"IEND", b""))
    return path(name)


# ---- a tiny DEM pair ---------------------------------------------------------------------
ATOMS = write("a.dump", "".join(
    "ITEM: TIMESTEP\n%d\nITEM: NUMBER OF ATOMS\n3\nITEM: BOX BOUNDS ff ff pp\n0 4\n0 4\n-0.5 0.5\n"
    "ITEM: ATOMS id type x y z radius\n1 1 1 1 0 0.55\n2 1 2 1 0 0.55\n3 1 3 1 0 0.55\n" % (t * 10)
    for t in range(2)))
CONTACTS = write("c.dump", "".join(
    "ITEM: TIMESTEP\n%d\nITEM: NUMBER OF ENTRIES\n2\nITEM: BOX BOUNDS ff ff pp\n0 4\n0 4\n-0.5 0.5\n"
    "ITEM: ENTRIES c1 c2 c3\n1 2 5\n2 3 4\n" % (t * 10) for t in range(2)))
DEM = ["diagram", "dem", "--atoms", ATOMS, "--contacts", CONTACTS, "--columns", "id1=1,id2=2,fn=3", "--frame", "1"]
r = run(DEM)
check(r.returncode == 0 and r.stdout.startswith("dim,birth,death"), "diagram dem on the tiny pair: exit 0 (%s)" % r.stderr)

# Options that did nothing: the force model without --detect-contacts.
for opt, val in [("--kn", "1e5"), ("--gamma-n", "0.3"), ("--density", "2500"), ("--force-model", "hertz")]:
    refused(run(DEM + [opt, val]), "diagram dem %s without --detect-contacts" % opt,
            [opt + " sets the force model of --detect-contacts", "add --detect-contacts"], rc=2)
    refused(run(["series", "dem", "--atoms", ATOMS, "--contacts", CONTACTS, "--columns", "id1=1,id2=2,fn=3",
                 "--out", path("s.csv"), opt, val]), "series dem %s without --detect-contacts" % opt, [opt], rc=2)
refused(run(["measures", "dem", "--atoms", ATOMS, "--contacts", CONTACTS, "--columns", "id1=1,id2=2,fn=3",
             "--gamma-n", "0.3"]), "measures dem --gamma-n without --detect-contacts", ["--gamma-n"], rc=2)

# measures --detect-contacts used to drop --kn: the elastic energy is there now.
r = run(["measures", "dem", "--atoms", ATOMS, "--detect-contacts", "--kn", "1000"])
rows = [ln.split(",") for ln in r.stdout.strip().splitlines()]
check(r.returncode == 0 and len(rows) == 3, "measures dem --detect-contacts --kn: exit 0, 2 rows (%s)" % r.stderr[:200])
if r.returncode == 0:
    col = [i for i, n in enumerate(rows[0]) if "elastic" in n]
    check(col and float(rows[1][col[0]]) > 0, "measures dem --detect-contacts --kn 1000: elastic energy > 0 (%s)"
          % (rows[1][col[0]] if col else "no column"))

# Repeated timesteps in both files (used to be accepted: two frames 10).
rep_a = write("rep_a.dump", open(ATOMS).read().replace("TIMESTEP\n0\n", "TIMESTEP\n10\n"))
rep_c = write("rep_c.dump", open(CONTACTS).read().replace("TIMESTEP\n0\n", "TIMESTEP\n10\n"))
refused(run(["measures", "dem", "--atoms", rep_a, "--contacts", rep_c, "--columns", "id1=1,id2=2,fn=3"]),
        "measures dem: repeated timesteps", ["rep_", "timestep 10 again", "strictly increasing"])

# ---- bounds: --memory-budget and FORCESCAPE_MEMORY_BUDGET -------------------------------
refused(run(["diagram", "graph", path("x"), "--memory-budget", "lots"]), "--memory-budget lots",
        ["--memory-budget", "'lots'", "K, M, G or T"], rc=2)

# A 2048^2 checkerboard PNG (a few KB; 4M pixels, about 320 MB of complex) under 64 MB.
board = png_grey("board.png", 2048, 2048, lambda x, y: 255 * ((x + y) % 2))
r = run(["diagram", "image", board, "--memory-budget", "64M", "--out", path("board.csv")])
refused(r, "diagram image of a 2048^2 checkerboard over a 64 MB budget",
        [board + ": the cubical complex of 2048 x 2048 pixels with dim 1 needs about", "(estimate)",
         "above the memory budget of 64 MB", "--memory-budget SIZE", "FORCESCAPE_MEMORY_BUDGET"])
check(not os.path.exists(path("board.csv")), "diagram image refused: no CSV written")
env_r = subprocess.run(["bash", "-c", "ulimit -v 2000000; exec \"$@\"", "bash", exe, "diagram", "image", board,
                        "--dims", "0", "--summary", "--out", path("b0.csv")], capture_output=True, text=True,
                       env=dict(os.environ, FORCESCAPE_MEMORY_BUDGET="32M"))
refused(env_r, "diagram image under FORCESCAPE_MEMORY_BUDGET=32M", ["above the memory budget of 32 MB"])

# series images checks each frame's complex before building it: the frame named, not
# skipped by --skip-bad (a budget is not a bad frame), no row written; dims 0 fits.
frames = path("board_frames")
os.makedirs(frames)
for k in range(2):
    shutil.copy(board, os.path.join(frames, "f%d.png" % k))
r = run(["series", "images", frames, "--threshold", "none", "--skip-bad", "--previews", "0",
         "--memory-budget", "64M", "--out", path("board_series.csv")])
refused(r, "series images of 2048^2 checkerboards over a 64 MB budget",
        [os.path.join(frames, "f0.png") + ": frame 0: the cubical complex of 2048 x 2048 pixels with dim 1 needs about",
         "(estimate)", "above the memory budget of 64 MB", "--memory-budget SIZE"])
check(not os.path.exists(path("board_series.csv")) or
      open(path("board_series.csv")).read().count("\n") <= 1, "series images refused: no row written")
r = run(["series", "images", frames, "--threshold", "none", "--dims", "0", "--previews", "0",
         "--memory-budget", "256M", "--out", path("board_series0.csv")])
check(r.returncode == 0 and open(path("board_series0.csv")).read().count("\n") == 3,
      "series images --dims 0 of the checkerboards fits 256 MB (%s)" % r.stderr[:200])

# A complete graph K_150 with dims 0,1: ~550,000 triangles bound, refused at 16 MB.
with open(path("k150.csv"), "w") as f:
    f.write("u,v,weight\n")
    for u in range(150):
        for v in range(u + 1, 150):
            f.write("%d,%d,%d\n" % (u, v, 1 + (u * 151 + v) % 97))
refused(run(["diagram", "graph", path("k150.csv"), "--memory-budget", "16M"]), "diagram graph K_150 over 16 MB",
        ["k150.csv: the flag complex of 150 vertices, 11175 edges, up to", "triangles needs about",
         "above the memory budget of 16 MB"])
r = run(["diagram", "graph", path("k150.csv"), "--dims", "0", "--memory-budget", "16M"])
check(r.returncode == 0, "diagram graph K_150 --dims 0 fits 16 MB (%s)" % r.stderr[:200])

# A .gz dump of spaces with no newline (2 MB compressed would be 2 GB on one line; here 64 MB).
with gzip.open(path("spaces.dump.gz"), "wb", compresslevel=9) as f:
    for _ in range(64):
        f.write(b" " * (1 << 20))
r = run(["diagram", "dem", "--atoms", path("spaces.dump.gz"), "--contacts", CONTACTS, "--columns",
         "id1=1,id2=2,fn=3", "--frame", "1", "--memory-budget", "256M"], limit_kb=1_000_000)
refused(r, "diagram dem of a .gz of spaces", ["spaces.dump.gz:1: line longer than 1.0 MB", "--memory-budget"])

# A 8 MB CSV header to xcorr under a 1 GB budget (line bound 4 MB).
hdr = write("wide.csv", ",".join("c%d" % i for i in range(1_000_000)) + "\n" + ",".join("1" for _ in range(10)) + "\n")
refused(run(["xcorr", hdr, hdr, "--max-lag", "1", "--memory-budget", "1G"]), "xcorr of an 8 MB header",
        ["wide.csv:1: line longer than 4.0 MB", "memory budget of 1.0 GB"])

# ---- messages ----------------------------------------------------------------------------
frame = png_grey("small.png", 16, 16, lambda x, y: (x * 16 + y) % 256)
refused(run(["diagram", "image", frame, "--channel", "grn"]), "diagram image --channel grn",
        ["--channel must be luminance, red, green or blue"], rc=2)
refused(run(["preprocess", frame, path("o.png"), "--channel", "grn"]), "preprocess --channel grn",
        ["'grn': unknown channel name"], rc=2)
# preprocess to a .jpg wrote a lossy JPEG silently (issue 14): refused, nothing written.
refused(run(["preprocess", frame, path("out.jpg"), "--threshold", "90"]), "preprocess ... out.jpg",
        [path("out.jpg") + ": cannot write '.jpg' images: the output must be lossless, .png, .tif or .tiff"])
check(not os.path.exists(path("out.jpg")), "preprocess ... out.jpg: no file written")

# events on a decreasing time column: negative durations before, refused now.
v = write("v.csv", "t,v\n" + "".join("%g,%g\n" % (5 - 0.1 * i, (i % 10) * 0.3) for i in range(40)))
refused(run(["events", v, "--column", "v", "--time-column", "t"]), "events on a decreasing time column",
        [v + ":3: time column 't': 4.9 after 5 (line 2): times must be strictly increasing"])
x1 = write("x1.csv", "t,x\n0,1\n1,2\n1,3\n2,1\n3,5\n")
refused(run(["xcorr", x1, x1, "--max-lag", "1", "--x-time", "t", "--y-time", "t", "--rate", "1", "--x-column", "x",
             "--y-column", "x"]), "xcorr --x-time not increasing", [x1 + ":4: time column 't'"])

print("%d failure(s)" % len(failures))
sys.exit(1 if failures else 0)
