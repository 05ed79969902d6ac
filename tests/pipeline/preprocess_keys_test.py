"""The apparatus options of `series images` as run-description keys (issue 16, item 4):
[preprocess] roi, mask, downscale, mask_circle, mask_polygon and common_crop reach the store,
and the stored per-frame series equal
what `series images` gives with the same options on the same frames (two front ends, one
answer). A JPEG mask (not two-valued) is cut at half range with one warning, in both.
A mask that is an output, or missing, is refused before anything is written.
usage: preprocess_keys_test.py FORCESCAPE WORK_DIR"""
import csv
import os
import shutil
import struct
import subprocess
import sys
import zlib

exe, work = sys.argv[1:3]
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
fails = []


def check(ok, msg):
    if not ok:
        fails.append(msg)
        print("FAIL: " + msg)


sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from tiny_png import png  # noqa: E402  (an 8-bit grey PNG, no dependencies)


r = subprocess.run([exe, "demo", "--out", work + "/d", "--frames", "60", "--size", "96", "--quiet"],
                   capture_output=True, text=True)
check(r.returncode == 0, "demo: " + r.stderr)
png(work + "/mask.png", 96, 96, lambda x, y: 255 if (x - 50) ** 2 + (y - 44) ** 2 < 36 ** 2 else 0)
# A "JPEG-like" mask: the same disc with a ring of faint values around it.
png(work + "/soft.png", 96, 96,
    lambda x, y: 255 if (x - 50) ** 2 + (y - 44) ** 2 < 36 ** 2 else (9 if (x - 50) ** 2 + (y - 44) ** 2 < 40 ** 2 else 0))

opts = {"roi": "6,8,80,76", "downscale": 2}
for mask in ("mask.png", "soft.png"):
    toml = ('[run]\nstore = "s_%s.h5"\nchunk = 8\n[frames]\nsource = "d/frames/"\nrate = 30.0\n'
            '[preprocess]\nthreshold = 40\nrescale = "none"\nclose_radius = 1\nroi = "%s"\nmask = "%s"\n'
            'downscale = %d\n[compute]\ndims = [0, 1]\nmeasures = ["tp", "count"]\n'
            % (mask, opts["roi"], mask, opts["downscale"]))
    desc = "%s/run_%s.toml" % (work, mask)
    with open(desc, "w") as f:
        f.write(toml)
    r = subprocess.run([exe, "run", desc, "--quiet"], capture_output=True, text=True)
    check(r.returncode == 0, "run with %s: %s" % (mask, r.stderr))
    warned = "not two-valued" in r.stderr
    check(warned == (mask == "soft.png"), "run: mask warning for %s: %r" % (mask, r.stderr))
    out = "%s/series_%s.csv" % (work, mask)
    r = subprocess.run([exe, "series", "images", work + "/d/frames", "--threshold", "40", "--rescale", "none",
                        "--close-radius", "1", "--roi", opts["roi"], "--mask", work + "/" + mask,
                        "--downscale", str(opts["downscale"]), "--out", out], capture_output=True, text=True)
    check(r.returncode == 0, "series images: " + r.stderr)
    check(("not two-valued" in r.stderr) == (mask == "soft.png"), "series images: mask warning for " + mask)
    rows = list(csv.DictReader(open(out)))
    dump = subprocess.run(["/usr/bin/python3", "-c", """
import h5py, sys
with h5py.File(sys.argv[1], "r") as f:
    print(f["frames"].attrs["width"], f["frames"].attrs["height"])
    for k in ("tp0", "tp1", "n0", "n1"):
        print(" ".join(repr(float(v)) for v in f["series/" + k][:]))
""", "%s/s_%s.h5" % (work, mask)], capture_output=True, text=True)
    if dump.returncode != 0:
        check(False, "h5py: " + dump.stderr)
        continue
    lines = dump.stdout.split("\n")
    check(lines[0] == "40 38", "stored frame size %r, want 40 38 (ROI 80x76 / 2)" % lines[0])
    for i, k in enumerate(("tp0", "tp1", "n0", "n1")):
        stored = [float(v) for v in lines[1 + i].split()]
        cli = [float(row[k]) for row in rows]
        check(stored == cli, "%s with %s: the store differs from series images" % (k, mask))


def stored_series(store, names=("tp0", "tp1", "n0", "n1")):  # the frame size, then one line per series
    dump = subprocess.run(["/usr/bin/python3", "-c", """
import h5py, sys
with h5py.File(sys.argv[1], "r") as f:
    print(f["frames"].attrs["width"], f["frames"].attrs["height"])
    for k in sys.argv[2:]:
        print(" ".join(repr(float(v)) for v in f["series/" + k][:]))
""", store] + list(names), capture_output=True, text=True)
    if dump.returncode != 0:
        check(False, "h5py: " + dump.stderr)
        return None
    return dump.stdout.split("\n")


# Mask shapes and the common crop (issue 16.4): masked pixels outside the complex and every
# frame cut to the smallest size, in the run as in `series images`. Frames 3 and 7 of the
# cropped case are smaller (hand-cropped shots).
os.makedirs(work + "/odd")
for j in range(10):
    w, h = (90, 94) if j == 3 else (93, 88) if j == 7 else (96, 96)
    png("%s/odd/f%02d.png" % (work, j), w, h, lambda x, y, j=j: (x * 7 + y * 3 + j * 11 + (x * y) % 13) % 256)
shape_cases = [
    ("shapes", "d/frames/", 'mask_circle = "50,44,30"\nmask_polygon = "10,10,90,12,80,90,14,70"\n',
     ["--mask-circle", "50,44,30", "--mask-polygon", "10,10,90,12,80,90,14,70"], "96 96"),
    ("crop", "odd/", 'common_crop = true\nmask_circle = "40,40,35"\n',
     ["--common-crop", "--mask-circle", "40,40,35"], "90 88"),
]
for name, src, keys, flags, size in shape_cases:
    desc = "%s/run_%s.toml" % (work, name)
    with open(desc, "w") as f:
        f.write('[run]\nstore = "s_%s.h5"\nchunk = 4\n[frames]\nsource = "%s"\nrate = 30.0\n'
                '[preprocess]\nthreshold = 40\nrescale = "none"\nclose_radius = 1\n%s'
                '[compute]\ndims = [0, 1]\nmeasures = ["tp", "count"]\n' % (name, src, keys))
    r = subprocess.run([exe, "run", desc, "--quiet"], capture_output=True, text=True)
    check(r.returncode == 0, "run %s: %s" % (name, r.stderr))
    out = "%s/series_%s.csv" % (work, name)
    r = subprocess.run([exe, "series", "images", work + "/" + src, "--threshold", "40", "--rescale", "none",
                        "--close-radius", "1", "--out", out] + flags, capture_output=True, text=True)
    check(r.returncode == 0, "series images %s: %s" % (name, r.stderr))
    lines = stored_series("%s/s_%s.h5" % (work, name))
    if lines is None or r.returncode != 0:
        continue
    rows = list(csv.DictReader(open(out)))
    check(lines[0] == size, "%s: stored frame size %r, want %s" % (name, lines[0], size))
    for i, k in enumerate(("tp0", "tp1", "n0", "n1")):
        stored = [float(v) for v in lines[1 + i].split()]
        check(stored == [float(row[k]) for row in rows], "%s: %s: the store differs from series images" % (name, k))
# Image measures per slab (issue 16.1): compute.image_measures with compute.slabs and
# slab_axis store what `series images --image-measures --slabs --slab-axis` writes, frame by
# frame and bit for bit, under a circle mask.
desc = "%s/run_slabs.toml" % work
with open(desc, "w") as f:
    f.write('[run]\nstore = "s_slabs.h5"\nchunk = 4\n[frames]\nsource = "d/frames/"\nrate = 30.0\n'
            '[preprocess]\nthreshold = 40\nrescale = "none"\nclose_radius = 1\nmask_circle = "50,44,30"\n'
            '[compute]\ndims = [0, 1]\nmeasures = ["tp", "count"]\nimage_measures = true\nslabs = 3\n'
            'slab_axis = "x"\n')
r = subprocess.run([exe, "run", desc, "--quiet"], capture_output=True, text=True)
check(r.returncode == 0, "run slabs: %s" % r.stderr)
out = "%s/series_slabs.csv" % work
r2 = subprocess.run([exe, "series", "images", work + "/d/frames/", "--threshold", "40", "--rescale", "none",
                     "--close-radius", "1", "--mask-circle", "50,44,30", "--image-measures", "--slabs", "3",
                     "--slab-axis", "x", "--out", out], capture_output=True, text=True)
check(r2.returncode == 0, "series images --image-measures --slabs: %s" % r2.stderr)
if r.returncode == 0 and r2.returncode == 0:
    names = ["mean_brightness", "mean_g2"] + ["%s_s%d" % (m, k) for m in ("mean_brightness", "mean_g2") for k in range(3)]
    lines = stored_series("%s/s_slabs.h5" % work, names) or []
    rows = list(csv.DictReader(open(out)))
    check(len(lines) > len(names), "slabs: the store's series were read")
    for name, line in zip(names, lines[1:]):
        stored = [float(v) for v in line.split()]
        cli = [float(row[name]) if row[name] != "" else float("nan") for row in rows]
        check(len(stored) == len(cli) > 0 and all(a == b or (a != a and b != b) for a, b in zip(stored, cli)),
              "slabs: %s: the store differs from series images (%r vs %r)" % (name, stored[:3], cli[:3]))

# Without the crop, the smaller frame stops the run in one line that names it and the key.
desc = work + "/nocrop.toml"
with open(desc, "w") as f:
    f.write('[run]\nstore = "s_nocrop.h5"\n[frames]\nsource = "odd/"\n[compute]\ndims = [0]\n')
r = subprocess.run([exe, "run", desc, "--quiet"], capture_output=True, text=True)
lines = [x for x in r.stderr.splitlines() if x.strip()]
check(r.returncode != 0 and len(lines) == 1 and "f03.png" in lines[0] and "common_crop" in lines[0],
      "a smaller frame without the crop: %r" % r.stderr)

# Mixed bit depths (issue 14): 16-bit frames with one 8-bit frame stop the run before
# anything is written, in one line naming that frame and both depths.
def png16(path, w, h, pixel):
    raw = b"".join(b"\0" + b"".join(struct.pack(">H", pixel(x, y)) for x in range(w)) for y in range(h))
    chunk = lambda t, d: struct.pack(">I", len(d)) + t + d + struct.pack(">I", zlib.crc32(t + d))
    with open(path, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 16, 0, 0, 0, 0)) +
                chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b""))


os.makedirs(work + "/depths")
for j in range(4):
    (png if j == 2 else png16)("%s/depths/f%d.png" % (work, j), 12, 10, lambda x, y, j=j: (x * 37 + y * 11 + j) % 200)
desc = work + "/depths.toml"
with open(desc, "w") as f:
    f.write('[run]\nstore = "s_depths.h5"\n[frames]\nsource = "depths/"\n[compute]\ndims = [0]\n')
r = subprocess.run([exe, "run", desc, "--quiet"], capture_output=True, text=True)
lines = [x for x in r.stderr.splitlines() if x.strip()]
check(r.returncode == 1 and len(lines) == 1 and "f2.png" in lines[0] and "8-bit" in lines[0] and "16-bit" in lines[0],
      "mixed bit depths: want one line naming f2.png and both depths, got exit %d %r" % (r.returncode, r.stderr))
check(not any(os.path.exists(work + "/s_depths.h5" + x) for x in ("", ".journal", ".partial")),
      "mixed bit depths: something was written")

# A missing mask, and a mask that is the store: one line, nothing written.
for mask, want in (("nope.png", "nope.png"), ("s_x.h5", "would overwrite an input")):
    desc = work + "/bad.toml"
    with open(desc, "w") as f:
        f.write('[run]\nstore = "s_x.h5"\n[frames]\nsource = "d/frames/"\n[preprocess]\nmask = "%s"\n' % mask)
    if mask == "s_x.h5":
        png(work + "/s_x.h5", 96, 96, lambda x, y: 255)
    r = subprocess.run([exe, "run", desc, "--quiet"], capture_output=True, text=True)
    lines = [x for x in r.stderr.splitlines() if x.strip()]
    check(r.returncode != 0 and len(lines) == 1 and want in lines[0], "mask %s: %r" % (mask, r.stderr))
    check(not os.path.exists(work + "/s_x.h5.journal"), "mask %s: a journal was left" % mask)

if fails:
    sys.exit("%d failures" % len(fails))
print("[preprocess] roi, mask, mask_circle, mask_polygon, common_crop, downscale: the store equals series images")
