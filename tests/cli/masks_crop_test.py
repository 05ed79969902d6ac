"""Apparatus frames (issue 16.4), driven as a physicist would: masks given on the command
line of `diagram image`, `preprocess` and `series images` (--mask FILE, --mask-circle
X,Y,R, --mask-polygon X1,Y1,...) and hand-cropped frames of slightly different sizes
(series images --common-crop).
  * diagram image with a mask = GUDHI's CubicalComplex (top_dimensional_cells, values
    negated) with the masked pixels at +inf (never entering), truncated at the floor as
    docs/architecture.md says: exact multisets, at floors 0, 5 and -2, 8- and 16-bit;
    the pixels kept are computed here from the definitions (pixel centres, boundary in);
  * a JPEG mask (grey at its edges) is cut at half its range, said once on stderr;
  * masked pixels outside the complex, not dark: a band that cuts the frame in two
    leaves two essential clusters (the dark-pixel diagram has one);
  * --cycles with a mask: every pixel of every cluster is a kept pixel;
  * preprocess --mask-circle/--mask-polygon: masked pixels 0, kept pixels untouched;
  * series images with masks: each row is `diagram image` of what `preprocess` writes
    with the same mask; same bytes at --threads 1 and 2;
  * --common-crop: without it the refusal names the frame, both sizes and the
    difference; with it every row equals the frame cropped here (top-left), 1 = 2 threads;
  * bad numbers, a degenerate polygon, a shape outside the frame: one line, non-zero exit.
usage: masks_crop_test.py FORCESCAPE WORK_DIR
(exit 77 = python3-gudhi, numpy or cv2 missing; a failure with FORCESCAPE_REQUIRE_ORACLES=1)"""
import csv
import math
import os
import shutil
import subprocess
import sys
from collections import Counter

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from require import missing_oracle  # noqa: E402

try:
    import cv2
    import gudhi
    import numpy as np
except ImportError as e:  # pragma: no cover
    missing_oracle("python3-gudhi, python3-numpy, python3-opencv (%s)" % e)

exe, work = sys.argv[1:3]
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
failures = []


def check(cond, what):
    print(("ok:   " if cond else "FAIL: ") + what)
    if not cond:
        failures.append(what)


def path(*names):
    return os.path.join(work, *names)


def run(args):
    return subprocess.run([exe] + [str(a) for a in args], capture_output=True, text=True)


def ok(r, what):
    check(r.returncode == 0, "%s: exit 0 (got %d: %s)" % (what, r.returncode, r.stderr.strip()[:300]))
    return r.returncode == 0


def refused(r, what, code, must):
    lines = [ln for ln in r.stderr.strip().splitlines() if "warning:" not in ln]
    check(r.returncode == code and len(lines) == 1 and must in r.stderr,
          "%s: exit %d, one line with %r (got %d: %r)" % (what, code, must, r.returncode, r.stderr[:300]))


def diagram_rows(p):
    with open(p, newline="") as f:
        return list(csv.DictReader(f))


def multiset(rows):
    return Counter((int(r["dim"]), float(r["birth"]), float(r["death"]), int(r["essential"])) for r in rows)


def gudhi_multiset(img, kept, floor):
    """GUDHI on -values, masked pixels at +inf; births/deaths back to superlevel values and
    truncated at the floor: a class born below it vanishes, one dying below it (or never)
    is essential with death = floor; zero lifespans dropped."""
    vals = -img.astype(np.float64)
    vals[~kept] = np.inf
    cc = gudhi.CubicalComplex(top_dimensional_cells=vals)
    cc.compute_persistence(homology_coeff_field=2, min_persistence=0)
    out = Counter()
    for dim in (0, 1):
        for b, d in cc.persistence_intervals_in_dimension(dim):
            if math.isinf(b):
                continue  # born at a masked cell: not in our complex
            birth = -b
            death = -math.inf if math.isinf(d) else -d
            if not birth >= floor or not birth > death:
                continue
            if death >= floor:
                out[(dim, birth, death, 0)] += 1
            elif birth > floor:
                out[(dim, birth, floor, 1)] += 1
    return out


def circle_kept(w, h, cx, cy, r):
    yy, xx = np.mgrid[0:h, 0:w]
    return (xx - cx) ** 2 + (yy - cy) ** 2 <= r * r


def polygon_kept(w, h, xy):
    """Even-odd with the boundary in, by the definition (exact for integer vertices)."""
    pts = list(zip(xy[0::2], xy[1::2]))
    kept = np.zeros((h, w), bool)
    for y in range(h):
        for x in range(w):
            inside, on = False, False
            for (ax, ay), (bx, by) in zip([pts[-1]] + pts[:-1], pts):
                cross = (bx - ax) * (y - ay) - (x - ax) * (by - ay)
                if cross == 0 and min(ax, bx) <= x <= max(ax, bx) and min(ay, by) <= y <= max(ay, by):
                    on = True
                    break
                if (ay > y) != (by > y) and ((cross > 0) if by > ay else (cross < 0)):
                    inside = not inside
            kept[y, x] = on or inside
    return kept


rng = np.random.default_rng(16)


def blobs(w, h, seed, depth=8):
    r = np.random.default_rng(seed)
    yy, xx = np.mgrid[0:h, 0:w]
    f = np.zeros((h, w))
    for _ in range(9):
        cx, cy, s, a = r.uniform(0, w), r.uniform(0, h), r.uniform(2, 6), r.uniform(0.3, 1)
        f += a * np.exp(-((xx - cx) ** 2 + (yy - cy) ** 2) / (s * s))
    f += r.normal(0.05, 0.03, (h, w))
    top = 255 if depth == 8 else 65535
    return np.clip(np.rint(f / f.max() * top * 0.9), 0, top).astype(np.uint8 if depth == 8 else np.uint16)


# ---- diagram image against GUDHI ---------------------------------------------------------
W, H = 47, 38
img8 = blobs(W, H, 1)
img16 = blobs(W, H, 2, 16)
cv2.imwrite(path("img8.png"), img8)
cv2.imwrite(path("img16.png"), img16)
poly = [3, 2, 40, 5, 44, 30, 20, 36, 25, 18, 2, 33]
shapes = {
    "circle": (["--mask-circle", "23,19,15"], circle_kept(W, H, 23, 19, 15)),
    "circle-off-frame": (["--mask-circle", "44.5,3,12.25"], circle_kept(W, H, 44.5, 3, 12.25)),
    "polygon": (["--mask-polygon", ",".join(map(str, poly))], polygon_kept(W, H, poly)),
}
both = circle_kept(W, H, 23, 19, 15) & polygon_kept(W, H, poly)
shapes["circle+polygon"] = (shapes["circle"][0] + shapes["polygon"][0], both)
ring = circle_kept(W, H, 23, 19, 17) & ~circle_kept(W, H, 23, 19, 6)  # an intruder masked out
cv2.imwrite(path("ring.png"), ring.astype(np.uint8) * 255)
shapes["file"] = (["--mask", path("ring.png")], ring)
for name, (args, kept) in shapes.items():
    for img, f in ((img8, "img8.png"), (img16, "img16.png")):
        for floor in (0, 5, -2):
            out = path("d_%s_%s_%g.csv" % (name, f, floor))
            r = run(["diagram", "image", path(f), "--floor", floor, "--out", out] + args)
            if not ok(r, "diagram image %s %s --floor %g" % (f, name, floor)):
                continue
            got, want = multiset(diagram_rows(out)), gudhi_multiset(img, kept, floor)
            check(got == want, "diagram image %s %s floor %g: the GUDHI multiset with masked pixels at +inf "
                  "(%d points; %d differ)" % (f, name, floor, sum(want.values()), sum(((got - want) + (want - got)).values())))
            locs = [r for r in diagram_rows(out)]
            bad = [r for r in locs if not kept[int(r["birth_y"]), int(r["birth_x"])]
                   or (r["death_x"] and not kept[int(r["death_y"]), int(r["death_x"])])]
            check(not bad, "diagram image %s %s floor %g: every point is born and dies at a kept pixel" % (f, name, floor))

# The same 8-bit image as 16-bit: the lifted 8-bit path and the float path agree, at
# 8- and 4-connectivity (GUDHI 3.7 has no vertex complex).
cv2.imwrite(path("img8as16.png"), img8.astype(np.uint16))
for conn in ("8", "4"):
    a, b = path("c8_%s.csv" % conn), path("c16_%s.csv" % conn)
    ra = run(["diagram", "image", path("img8.png"), "--connectivity", conn, "--mask-polygon", ",".join(map(str, poly)), "--out", a])
    rb = run(["diagram", "image", path("img8as16.png"), "--connectivity", conn, "--mask-polygon", ",".join(map(str, poly)), "--out", b])
    if ok(ra, "8-bit masked, connectivity %s" % conn) and ok(rb, "16-bit masked, connectivity %s" % conn):
        check(open(a).read() == open(b).read(), "connectivity %s: 8-bit (lifted) and 16-bit (float) masked diagrams are the same bytes" % conn)

# Outside, not dark: a band x = 22..24 cuts the frame in two; two essential clusters.
band = np.ones((H, W), bool)
band[:, 22:25] = False
cv2.imwrite(path("band.png"), band.astype(np.uint8) * 255)
r = run(["diagram", "image", path("img8.png"), "--mask", path("band.png"), "--dims", "0", "--out", path("band.csv")])
if ok(r, "diagram image --mask band.png"):
    ess = [x for x in diagram_rows(path("band.csv")) if x["essential"] == "1"]
    check(len(ess) == 2, "a band cutting the frame in two: 2 essential clusters (got %d)" % len(ess))
    dark = img8.copy()
    dark[~band] = 0
    cv2.imwrite(path("dark.png"), dark)
    r = run(["diagram", "image", path("dark.png"), "--dims", "0", "--out", path("dark.csv")])
    if ok(r, "the dark-pixel frame"):
        check(sum(x["essential"] == "1" for x in diagram_rows(path("dark.csv"))) == 1,
              "the same band as dark pixels: 1 essential cluster")

# A JPEG mask: grey at its edges, cut at half its range, said once.
cv2.imwrite(path("ring.jpg"), ring.astype(np.uint8) * 255, [cv2.IMWRITE_JPEG_QUALITY, 75])
jpg = cv2.imread(path("ring.jpg"), cv2.IMREAD_GRAYSCALE)
r = run(["diagram", "image", path("img8.png"), "--mask", path("ring.jpg"), "--out", path("jpg.csv")])
if ok(r, "diagram image --mask ring.jpg"):
    warn = [ln for ln in r.stderr.splitlines() if "not two-valued" in ln]
    check(len(warn) == 1 and "pixels >= %d are kept" % ((int(jpg.max()) + 1) // 2) in warn[0],
          "a JPEG mask is said once, with its cut at half range (%r)" % r.stderr.strip()[:200])
    check(multiset(diagram_rows(path("jpg.csv"))) == gudhi_multiset(img8, jpg >= (int(jpg.max()) + 1) // 2, 0),
          "the JPEG mask cut at half its range: the GUDHI multiset")

# --cycles with a mask: the clusters are made of kept pixels.
r = run(["diagram", "image", path("img8.png"), "--mask-circle", "23,19,15", "--out", path("cy.csv"),
         "--cycles", path("cycles.csv"), "--cycles-top", "5"])
if ok(r, "diagram image --mask-circle --cycles"):
    with open(path("cycles.csv"), newline="") as f:
        cyc = list(csv.DictReader(f))
    kept = shapes["circle"][1]
    pix = [c for c in cyc if c["cell"] == "pixel"]
    check(len(pix) > 0 and all(kept[int(c["y"]), int(c["x"])] for c in pix),
          "--cycles: %d cluster pixels, every one kept" % len(pix))

# ---- preprocess -----------------------------------------------------------------------------
r = run(["preprocess", path("img8.png"), path("pp.png"), "--threshold", "none", "--rescale", "none",
         "--close-radius", "0", "--mask-circle", "23,19,15", "--mask-polygon", ",".join(map(str, poly))])
if ok(r, "preprocess --mask-circle --mask-polygon"):
    pp = cv2.imread(path("pp.png"), cv2.IMREAD_UNCHANGED)
    check(np.array_equal(pp, np.where(both, img8, 0)), "preprocess: masked pixels 0, the kept ones untouched")

# ---- series images ------------------------------------------------------------------------
frames = path("frames")
os.makedirs(frames)
for k in range(5):
    cv2.imwrite(os.path.join(frames, "f%02d.png" % k), blobs(W, H, 100 + k))
common = ["--threshold", "p60", "--close-radius", "1", "--previews", "0", "--mask-circle", "23,19,15",
          "--mask-polygon", ",".join(map(str, poly))]
outs = []
for t in (1, 2):
    o = path("s%d.csv" % t)
    if ok(run(["series", "images", frames, "--out", o, "--threads", t] + common), "series images masks, %d threads" % t):
        outs.append(open(o).read())
check(len(outs) == 2 and outs[0] == outs[1], "series images with masks: same bytes at 1 and 2 threads")
if outs:
    rows = list(csv.DictReader(outs[0].splitlines()))
    for k, row in enumerate(rows):
        f = os.path.join(frames, "f%02d.png" % k)
        pre = path("pre%d.png" % k)
        ok(run(["preprocess", f, pre] + [a for a in common if a not in ("--previews", "0")]), "preprocess frame %d" % k)
        dcsv = path("pre%d.csv" % k)
        ok(run(["diagram", "image", pre, "--out", dcsv, "--mask-circle", "23,19,15",
                "--mask-polygon", ",".join(map(str, poly))]), "diagram image of frame %d" % k)
        d = diagram_rows(dcsv)
        for dim in (0, 1):
            tp = sum(float(x["birth"]) - float(x["death"]) for x in d if int(x["dim"]) == dim)
            n = sum(int(x["dim"]) == dim for x in d)
            check(float(row["tp%d" % dim]) == tp and int(row["n%d" % dim]) == n,
                  "series row %d dim %d = diagram image of preprocess (tp %s vs %s, n %s vs %d)" % (k, dim, row["tp%d" % dim], tp, row["n%d" % dim], n))

# ---- --common-crop --------------------------------------------------------------------------
hc = path("handcut")
os.makedirs(hc)
sizes = [(52, 40), (52, 40), (50, 40), (53, 39), (52, 41)]
for k, (w, h) in enumerate(sizes):
    cv2.imwrite(os.path.join(hc, "%04d.png" % k), blobs(w, h, 200 + k))
r = run(["series", "images", hc, "--out", path("hc.csv"), "--previews", "0", "--threads", 1])
refused(r, "frames of different sizes without --common-crop", 1,
        "0002.png: frame 2: 50x40, the first frame (frame 0) is 52x40: differ by 2x0 pixels; "
        "--common-crop crops every frame to the smallest width and height (50x40 for these two)")
outs = []
for t in (1, 2):
    o = path("hc%d.csv" % t)
    r = run(["series", "images", hc, "--out", o, "--previews", "0", "--threads", t, "--common-crop"])
    if ok(r, "series images --common-crop, %d threads" % t):
        outs.append(open(o).read())
        check("common crop 50x39 from the top-left corner (5 frames cut" in r.stderr,
              "--common-crop says the size and how many frames it cut (%r)" % r.stderr.strip()[:200])
check(len(outs) == 2 and outs[0] == outs[1], "--common-crop: same bytes at 1 and 2 threads")
if outs:
    rows = list(csv.DictReader(outs[0].splitlines()))
    check(len(rows) == 5 and all((x["width"], x["height"]) == ("50", "39") for x in rows), "--common-crop: every row 50x39")
    for k, row in enumerate(rows):
        m = cv2.imread(os.path.join(hc, "%04d.png" % k), cv2.IMREAD_UNCHANGED)[:39, :50]
        cut = path("cut%d.png" % k)
        cv2.imwrite(cut, m)
        sp = path("cut%d.csv" % k)
        if ok(run(["series", "images", cut, "--out", sp, "--previews", "0"]), "series of the frame cut here %d" % k):
            one = list(csv.DictReader(open(sp)))[0]
            check(all(one[c] == row[c] for c in ("tp0", "tp1", "n0", "n1")),
                  "--common-crop row %d = the frame cut top-left by hand" % k)

# ---- refusals: one line each ----------------------------------------------------------------
img = path("img8.png")
refused(run(["diagram", "image", img, "--mask-circle", "100,10,5"]), "a circle outside the frame", 1,
        "img8.png: the mask circle 100,10,5 keeps no pixel of the 47x38 frame")
refused(run(["diagram", "image", img, "--mask-polygon", "0,0,5,5,9,9"]), "a degenerate polygon", 2,
        "mask polygon: '0,0,5,5,9,9' is degenerate")
refused(run(["diagram", "image", img, "--mask-circle", "1,2,x"]), "a bad number", 2,
        "mask circle: 'x' in '1,2,x' is not a finite number")
refused(run(["preprocess", img, path("x.png"), "--mask-circle", "10,10,-1"]), "a negative radius", 2,
        "mask circle: '10,10,-1' (expected X,Y,R in pixels, R > 0)")
refused(run(["preprocess", img, path("x.png"), "--mask-polygon", "-9,-9,-1,-9,-1,-1"]), "a polygon outside (preprocess)", 2,
        "the mask polygon -9,-9,-1,-9,-1,-1 keeps no pixel of the 47x38 frame")
refused(run(["preprocess", img, path("x.png"), "--mask-polygon", "1,2,3,4,5"]), "an odd count", 2,
        "has 5 numbers (expected pairs X1,Y1,X2,Y2,...)")
refused(run(["series", "images", frames, "--out", path("bad.csv"), "--previews", "0", "--mask-circle", "300,300,10"]),
        "a circle outside every frame (series)", 1, "f00.png: frame 0: the mask circle 300,300,10 keeps no pixel of the 47x38 frame")
refused(run(["series", "images", frames, "--out", path("bad.csv"), "--previews", "0", "--mask-polygon", "1,1,1,1,1,1"]),
        "a polygon of one point (series)", 2, "is degenerate")

print("%d failures" % len(failures))
sys.exit(1 if failures else 0)
