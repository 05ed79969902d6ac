"""Options of preprocess and series images checked by their effect (issue 14, item 6: every
option passed by a test), on `forcescape demo` frames (64x64, 8-bit grey) and one real
PeGS2 frame (../shared/data/photoelastic). The expected pixels are computed here, in plain
Python (no OpenCV), from preprocess --help: threshold, min-max rescale with round half up,
mask, ROI, the squared gradient G^2 (Sobel / 8, borders reflected) scaled to 0..255; the
expected series rows are `diagram image` of what `preprocess` writes with the same options.
  preprocess --roi --mask --rescale-range --downscale --gradient
  series images --roi --mask --rescale-range --downscale --gradient --max-frames
                --preview-dir --timestamps --timings
usage: options_images_test.py FORCESCAPE PHOTOELASTIC_DATA_DIR WORK_DIR
(exit 77 = the real-frame part skipped; a failure with FORCESCAPE_REQUIRE_DATA=1)"""
import csv
import math
import os
import re
import shutil
import struct
import subprocess
import sys
import zlib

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


def path(*names):
    return os.path.join(work, *names)


def run(args):
    return subprocess.run([exe] + args, capture_output=True, text=True)


def ok(r, what):
    check(r.returncode == 0, "%s: exit 0 (got %d: %s)" % (what, r.returncode,
                                                          r.stderr.strip()[:300].replace("\n", " | ")))
    return r.returncode == 0


def refused(r, what, must):
    lines = [ln for ln in r.stderr.strip().splitlines() if "warning:" not in ln]
    check(r.returncode == 2 and len(lines) == 1 and must in r.stderr,
          "%s: refused, exit 2, one line with %r (got %d: %r)" % (what, must, r.returncode, r.stderr[:300]))


# ---- PNG in plain Python (8/16-bit grey, non-interlaced, every filter) ------------------------
def read_png(p):
    b = open(p, "rb").read()
    assert b[:8] == b"\x89PNG\r\n\x1a\n", p
    i, idat = 8, b""
    while i < len(b):
        n, t = struct.unpack(">I4s", b[i:i + 8])
        d = b[i + 8:i + 8 + n]
        if t == b"IHDR":
            w, h, depth, ctype, _, _, interlace = struct.unpack(">IIBBBBB", d)
        elif t == b"IDAT":
            idat += d
        i += 12 + n
    assert ctype == 0 and interlace == 0 and depth in (8, 16), (p, ctype, depth)
    bpp = depth // 8
    raw = zlib.decompress(idat)
    stride = w * bpp
    prev = bytearray(stride)
    img = []
    for y in range(h):
        f = raw[y * (stride + 1)]
        line = bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for x in range(stride):
            a = line[x - bpp] if x >= bpp else 0
            c = prev[x - bpp] if x >= bpp else 0
            up = prev[x]
            if f == 1:
                line[x] = (line[x] + a) & 255
            elif f == 2:
                line[x] = (line[x] + up) & 255
            elif f == 3:
                line[x] = (line[x] + (a + up) // 2) & 255
            elif f == 4:
                pa, pb, pc = abs(up - c), abs(a - c), abs(a + up - 2 * c)
                pr = a if pa <= pb and pa <= pc else (up if pb <= pc else c)
                line[x] = (line[x] + pr) & 255
        prev = line
        img.append(list(line) if bpp == 1 else [line[2 * k] << 8 | line[2 * k + 1] for k in range(w)])
    return img


def write_png(p, img):
    h, w = len(img), len(img[0])
    raw = b"".join(b"\0" + bytes(row) for row in img)

    def chunk(t, d):
        return struct.pack(">I", len(d)) + t + d + struct.pack(">I", zlib.crc32(t + d) & 0xffffffff)
    with open(p, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 0, 0, 0, 0)) +
                chunk(b"IDAT", zlib.compress(raw, 6)) + chunk(b"IEND", b""))
    return p


def crop(img, x, y, w, h):
    return [row[x:x + w] for row in img[y:y + h]]


def rescale(v, lo, hi):
    if hi <= lo:
        return 0
    v = min(max(v, lo), hi)
    return (2 * (v - lo) * 255 + (hi - lo)) // (2 * (hi - lo))


def oracle_pre(img, threshold=None, rng=None, mask=None, mode="frame"):
    """preprocess --close-radius 0 (--threshold T|none, --rescale frame|global|none, --mask)."""
    keep = [[mask is None or mask[y][x] != 0 for x in range(len(img[0]))] for y in range(len(img))]
    cut = [[0 if threshold is not None and v < threshold else v for v in row] for row in img]
    kept = [cut[y][x] for y in range(len(img)) for x in range(len(img[0])) if keep[y][x]]
    if mode == "frame":
        dropped = threshold is not None and any(img[y][x] < threshold for y in range(len(img))
                                                for x in range(len(img[0])) if keep[y][x])
        lo, hi = (0 if dropped else min(kept)), max(kept)
    out = []
    for y, row in enumerate(cut):
        o = []
        for x, v in enumerate(row):
            if not keep[y][x]:
                o.append(0)
            elif mode == "none":
                o.append(v)
            elif mode == "global":
                o.append(rescale(v, rng[0], rng[1]))
            else:
                o.append(rescale(v, lo, hi))
        out.append(o)
    return out


def g2_field(img):
    """Squared gradient of preprocess --gradient: Sobel 3x3 scaled 1/8, border reflect-101."""
    h, w = len(img), len(img[0])

    def p(y, x):
        y = -y if y < 0 else (2 * h - 2 - y if y >= h else y)
        x = -x if x < 0 else (2 * w - 2 - x if x >= w else x)
        return img[y][x]
    out = []
    for y in range(h):
        row = []
        for x in range(w):
            gx = (p(y - 1, x + 1) + 2 * p(y, x + 1) + p(y + 1, x + 1) - p(y - 1, x - 1) - 2 * p(y, x - 1) - p(y + 1, x - 1)) / 8
            gy = (p(y + 1, x - 1) + 2 * p(y + 1, x) + p(y + 1, x + 1) - p(y - 1, x - 1) - 2 * p(y - 1, x) - p(y - 1, x + 1)) / 8
            row.append(gx * gx + gy * gy)  # exact: multiples of 1/64 below 2^24 / 64
        out.append(row)
    return out


def preview8(f):
    flat = [v for row in f for v in row]
    a, b = min(flat), max(flat)
    if b <= a:
        return [[0] * len(f[0]) for _ in f]
    return [[int(math.floor((v - a) * 255.0 / (b - a) + 0.5)) for v in row] for row in f]


def tp0_superlevel(f):
    """Total persistence and count of dim 0 of the superlevel filtration of a field, pixels as
    top cells (8-connected), elder rule, floor 0 (essential: birth - 0), zero lifespans out."""
    h, w = len(f), len(f[0])
    order = sorted(((f[y][x], y * w + x) for y in range(h) for x in range(w)), reverse=True)
    parent, birth = {}, {}

    def find(a):
        while parent[a] != a:
            parent[a] = parent[parent[a]]
            a = parent[a]
        return a
    tp, n = 0.0, 0
    for v, i in order:
        parent[i], birth[i] = i, v
        y, x = divmod(i, w)
        for dy in (-1, 0, 1):
            for dx in (-1, 0, 1):
                j = (y + dy) * w + x + dx
                if (dy or dx) and 0 <= y + dy < h and 0 <= x + dx < w and j in parent:
                    a, b = find(i), find(j)
                    if a == b:
                        continue
                    young, old = (a, b) if birth[a] < birth[b] else (b, a)
                    if birth[young] > v:
                        tp += birth[young] - v
                        n += 1
                    parent[young] = old
    for i in parent:
        if find(i) == i and birth[i] > 0:
            tp += birth[i]
            n += 1
    return tp, n


def summary(diagram_csv):
    tp, n = {0: 0.0, 1: 0.0}, {0: 0, 1: 0}
    for r in csv.DictReader(open(diagram_csv)):
        d = int(r["dim"])
        tp[d] += float(r["birth"]) - float(r["death"])
        n[d] += 1
    return tp, n


def series(frames, extra, name):
    out = path(name + ".csv")
    r = run(["series", "images", frames, "--out", out] + extra)
    if not ok(r, "series images %s" % " ".join(extra)):
        return None, r
    return list(csv.DictReader(open(out))), r


def close(a, b, tol=1e-9):
    return abs(a - b) <= tol * max(1.0, abs(a), abs(b))


def row_matches_diagram(row, diagram_csv):
    tp, n = summary(diagram_csv)
    return (close(float(row["tp0"]), tp[0]) and close(float(row["tp1"] or 0), tp[1]) and
            int(row["n0"]) == n[0] and int(row["n1"]) == n[1])


def expect_rows_like_preprocess(frames_dir, files, opts, rows, what, size):
    """Row i of a series run with OPTS = diagram image of `preprocess frame_i OPTS`."""
    bad = []
    for i, f in enumerate(files):
        pre = path("pre_%s_%d.png" % (re.sub(r"\W", "", what), i))
        dia = pre + ".csv"
        r1 = run(["preprocess", os.path.join(frames_dir, f), pre] + opts)
        r2 = run(["diagram", "image", pre, "--out", dia])
        if r1.returncode or r2.returncode or not row_matches_diagram(rows[i], dia):
            bad.append(i)
        if (int(rows[i]["width"]), int(rows[i]["height"])) != size:
            bad.append(("size", i, rows[i]["width"], rows[i]["height"]))
    check(not bad, "%s: rows = diagram image of preprocess with the same options, %dx%d (bad: %s)"
          % (what, size[0], size[1], bad))


# ---- inputs: demo frames -------------------------------------------------------------------
DEMO = path("demo")
r = run(["demo", "--out", DEMO, "--frames", "60", "--size", "64"])
if not ok(r, "demo --frames 60 --size 64"):
    sys.exit(1)
FR = os.path.join(DEMO, "frames")
files = sorted(os.listdir(FR))
F0 = os.path.join(FR, files[0])
img0 = read_png(F0)
H, W = len(img0), len(img0[0])
check((W, H) == (64, 64), "demo frames are 64x64 (%dx%d)" % (W, H))

# the reader is right: preprocess --threshold none --rescale none --close-radius 0 is the identity
ident = ["--threshold", "none", "--rescale", "none", "--close-radius", "0"]
r = run(["preprocess", F0, path("id.png")] + ident)
check(ok(r, "preprocess identity") and read_png(path("id.png")) == img0, "the test's PNG reader agrees with preprocess")
RAW = ["--threshold", "none", "--close-radius", "0"]

# ---- preprocess --roi ----------------------------------------------------------------------
RX, RY, RW, RH = 11, 6, 40, 30
roi = "%d,%d,%d,%d" % (RX, RY, RW, RH)
cropped = write_png(path("crop0.png"), crop(img0, RX, RY, RW, RH))
for opts in ([], RAW):
    a, b = path("roi_a.png"), path("roi_b.png")
    ra = run(["preprocess", F0, a, "--roi", roi] + opts)
    rb = run(["preprocess", cropped, b] + opts)
    if ok(ra, "preprocess --roi %s %s" % (roi, opts)) and ok(rb, "preprocess crop"):
        got = read_png(a)
        check(len(got) == RH and len(got[0]) == RW, "preprocess --roi: the output is %dx%d" % (RW, RH))
        check(got == read_png(b), "preprocess --roi %s %s = preprocess of the cropped pixels" % (roi, " ".join(opts)))
        if opts == RAW:
            check(got == oracle_pre(crop(img0, RX, RY, RW, RH)),
                  "preprocess --roi --threshold none: min-max over the ROI only (oracle)")
            full = crop(oracle_pre(img0), RX, RY, RW, RH)
            check(got != full, "preprocess --roi: not the crop of the whole frame's rescale")
refused(run(["preprocess", F0, path("x.png"), "--roi", "30,30,40,40"]), "preprocess --roi outside the frame", "ROI")

# ---- preprocess --mask ---------------------------------------------------------------------
mask = [[255 if (x - 30) ** 2 + (y - 34) ** 2 <= 20 ** 2 else 0 for x in range(W)] for y in range(H)]
M = write_png(path("mask.png"), mask)
for opts, thr in ((RAW, None), (["--close-radius", "0"], 90), (["--close-radius", "0", "--threshold", "p50"], None)):
    out = path("mask_out.png")
    if ok(run(["preprocess", F0, out, "--mask", M] + opts), "preprocess --mask %s" % opts):
        got = read_png(out)
        if "p50" not in opts:
            check(got == oracle_pre(img0, threshold=thr, mask=mask),
                  "preprocess --mask %s: masked pixels 0, min-max over the kept ones (oracle)" % " ".join(opts))
        else:
            kept = sorted(img0[y][x] for y in range(H) for x in range(W) if mask[y][x])
            cut = kept[math.ceil(0.5 * len(kept)) - 1]     # inverted CDF over the kept pixels only
            check(got == oracle_pre(img0, threshold=cut, mask=mask),
                  "preprocess --mask --threshold p50: the percentile of the kept pixels (%d)" % cut)
out = path("mask_close.png")
if ok(run(["preprocess", F0, out, "--mask", M]), "preprocess --mask (closing 2)"):
    got = read_png(out)
    check(all(got[y][x] == 0 for y in range(H) for x in range(W) if not mask[y][x]) and
          any(got[y][x] for y in range(H) for x in range(W)), "preprocess --mask: masked pixels stay 0 after the closing")
# a mask of the ROI's size
MR = write_png(path("mask_roi.png"), crop(mask, RX, RY, RW, RH))
out = path("mask_roi_out.png")
if ok(run(["preprocess", F0, out, "--roi", roi, "--mask", MR] + RAW), "preprocess --roi --mask (ROI size)"):
    check(read_png(out) == oracle_pre(crop(img0, RX, RY, RW, RH), mask=crop(mask, RX, RY, RW, RH)),
          "preprocess --roi --mask of the ROI's size (oracle)")
refused(run(["preprocess", F0, path("x.png"), "--mask", write_png(path("mask_bad.png"), crop(mask, 0, 0, 10, 10))]),
        "preprocess --mask of another size", "mask")

# ---- preprocess --rescale-range ------------------------------------------------------------
for lo, hi, thr in ((40, 160, None), (0, 255, None), (100, 130, 90)):
    out = path("rr.png")
    opts = ["--rescale", "global", "--rescale-range", "%d,%d" % (lo, hi), "--close-radius", "0"] + \
        (["--threshold", "none"] if thr is None else ["--threshold", str(thr)])
    if ok(run(["preprocess", F0, out] + opts), "preprocess %s" % " ".join(opts)):
        check(read_png(out) == oracle_pre(img0, threshold=thr, rng=(lo, hi), mode="global"),
              "preprocess --rescale-range %d,%d: clamp to the range, map to 0..255 (oracle)" % (lo, hi))
refused(run(["preprocess", F0, path("x.png"), "--rescale", "global", "--rescale-range", "9,3"]),
        "preprocess --rescale-range 9,3", "--rescale-range")
# without --rescale global the range would do nothing: refused (issue 14: every option used or refused)
for mode in ([], ["--rescale", "frame"], ["--rescale", "none"]):
    refused(run(["preprocess", F0, path("x.png"), "--rescale-range", "40,160"] + mode),
            "preprocess --rescale-range 40,160 %s" % " ".join(mode), "--rescale global")

# ---- preprocess --downscale ----------------------------------------------------------------
base = path("ds1.png")
ok(run(["preprocess", F0, base]), "preprocess (defaults)")
full = read_png(base)
# Each output pixel is the mean of its K x K block; when K does not divide the size the
# last blocks are partial, averaged over the pixels they have (ceil(size / K) pixels;
# issue 14.7: INTER_AREA resampled over size/floor(size/K) pixels, up to 83 levels off).
for k, opts in ((2, []), (4, []), (3, ["--roi", "0,0,63,63"]), (3, []), (5, [])):
    img = full
    if opts:
        ok(run(["preprocess", F0, path("ds_base.png")] + opts), "preprocess %s" % opts)
        img = read_png(path("ds_base.png"))
    out = path("ds%d.png" % k)
    if ok(run(["preprocess", F0, out, "--downscale", str(k)] + opts), "preprocess --downscale %d %s" % (k, opts)):
        got = read_png(out)
        w0, h0 = len(img[0]), len(img)
        ow, oh = -(-w0 // k), -(-h0 // k)
        check(len(got) == oh and len(got[0]) == ow,
              "preprocess --downscale %d %s: %dx%d" % (k, " ".join(opts), ow, oh))
        def block_mean(bx, by):
            px = [img[y][x] for y in range(by * k, min(h0, by * k + k)) for x in range(bx * k, min(w0, bx * k + k))]
            return sum(px) / len(px)
        worst = max(abs(got[by][bx] - block_mean(bx, by)) for by in range(oh) for bx in range(ow))
        check(worst <= 0.5 + 1e-9, "preprocess --downscale %d %s: each pixel the %dx%d block mean (edge blocks: their pixels), rounded (worst %.3f)"
              % (k, " ".join(opts), k, k, worst))
refused(run(["preprocess", F0, path("x.png"), "--downscale", "0"]), "preprocess --downscale 0", "--downscale")

# ---- preprocess --gradient -----------------------------------------------------------------
for opts in ([], ["--roi", roi]):
    out, plain = path("grad.png"), path("grad_plain.png")
    if ok(run(["preprocess", F0, out, "--gradient"] + opts), "preprocess --gradient %s" % opts) and \
            ok(run(["preprocess", F0, plain] + opts), "preprocess %s" % opts):
        want = preview8(g2_field(read_png(plain)))
        got = read_png(out)
        worst = max(abs(a - b) for ra, rb in zip(got, want) for a, b in zip(ra, rb))
        check(len(got) == len(want) and worst == 0,
              "preprocess --gradient %s: G^2 of the result scaled min..max to 0..255 (worst %d)" % (" ".join(opts), worst))

# ---- series images: each option = diagram image of preprocess with it --------------------
N = 4
sample = files[:2]  # two frames checked through preprocess + diagram image (the rest by --max-frames)
for opts, size in ((["--roi", roi], (RW, RH)), (["--mask", M], (W, H)), (["--roi", roi, "--mask", MR], (RW, RH)),
                   (["--rescale", "global", "--rescale-range", "30,140"], (W, H)), (["--downscale", "2"], (-(-W // 2), -(-H // 2))),
                   (["--downscale", "3", "--roi", roi], (-(-RW // 3), -(-RH // 3)))):
    rows, _ = series(FR, opts + ["--max-frames", str(N), "--previews", "0"], "s_" + re.sub(r"\W", "", "".join(opts)))
    if rows is not None:
        check(len(rows) == N, "series images %s --max-frames %d: %d rows" % (" ".join(opts), N, N))
        expect_rows_like_preprocess(FR, sample, opts, rows, "series images " + " ".join(opts), size)
# --roi against a folder of frames cropped here
CR = path("cropped_frames")
os.makedirs(CR)
for f in files[:8]:
    write_png(os.path.join(CR, f), crop(read_png(os.path.join(FR, f)), RX, RY, RW, RH))
a, _ = series(FR, ["--roi", roi, "--max-frames", "8", "--previews", "0", "--w2"], "s_roi8")
b, _ = series(CR, ["--previews", "0", "--w2"], "s_crop8")
if a and b:
    keys = ["frame", "file", "tp0", "tp1", "n0", "n1", "w2_0", "w2_1", "width", "height"]
    check([[r[k] for k in keys] for r in a] == [[r[k] for k in keys] for r in b],
          "series images --roi %s = series images of the frames cropped here (8 rows, W2 too)" % roi)
# --rescale-range changes the answer against the first-pass range
g1, _ = series(FR, ["--rescale", "global", "--rescale-range", "30,140", "--max-frames", "4", "--previews", "0"], "s_g1")
g2, _ = series(FR, ["--rescale", "global", "--max-frames", "4", "--previews", "0"], "s_g2")
if g1 and g2:
    check([r["tp0"] for r in g1] != [r["tp0"] for r in g2], "series images --rescale-range 30,140: not the first pass's range")

# ---- series images --max-frames ------------------------------------------------------------
allrows, _ = series(FR, ["--previews", "0"], "s_all")
for k in (3, 1, 60, 100):
    rows, _ = series(FR, ["--max-frames", str(k), "--previews", "0"], "s_max%d" % k)
    if rows is not None and allrows is not None:
        check(len(rows) == min(k, 60) and rows == allrows[:min(k, 60)],
              "series images --max-frames %d: the first %d rows of the whole run (%d)" % (k, min(k, 60), len(rows)))

rows, _ = series(FR, ["--max-frames", "0", "--previews", "0"], "s_max0")
check(rows == [], "series images --max-frames 0: the header only")
refused(run(["series", "images", FR, "--out", path("s_neg.csv"), "--max-frames", "-1"]),
        "series images --max-frames -1 (was: every frame)", "--max-frames")
refused(run(["series", "images", FR, "--out", path("s_rr.csv"), "--rescale-range", "30,140"]),
        "series images --rescale-range without --rescale global", "--rescale global")

# ---- series images --gradient --------------------------------------------------------------
PD = path("grad_previews")
rows, _ = series(FR, ["--gradient", "--max-frames", "3", "--previews", "3", "--preview-dir", PD], "s_grad")
if rows is not None:
    bad = []
    for i in range(3):
        plain = path("gplain%d.png" % i)
        run(["preprocess", os.path.join(FR, files[i]), plain])
        g = g2_field(read_png(plain))
        tp, n = tp0_superlevel(g)
        if not (close(float(rows[i]["tp0"]), tp, 1e-6) and int(rows[i]["n0"]) == n):
            bad.append((i, rows[i]["tp0"], tp, rows[i]["n0"], n))
        if read_png(os.path.join(PD, "frame_%06d_processed.png" % i)) != preview8(g):
            bad.append(("preview", i))
    check(not bad, "series images --gradient: tp0, n0 of the G^2 field (union-find here) and its preview (bad %s)" % bad)
    if allrows:
        check(rows[0]["tp0"] != allrows[0]["tp0"], "series images --gradient: not the grey-level filtration")
# the union-find agrees with the engine on grey levels (so the G^2 check means something)
tp, n = tp0_superlevel(full)
d0 = path("full.csv")
run(["diagram", "image", base, "--out", d0])
tps, ns = summary(d0)
check(close(tp, tps[0]) and n == ns[0], "the test's union-find = diagram image's dim 0 on a frame (%g %d / %g %d)"
      % (tp, n, tps[0], ns[0]))

# ---- series images --preview-dir -----------------------------------------------------------
PD = path("my_previews")
out = path("pv.csv")
r = run(["series", "images", FR, "--out", out, "--max-frames", "10", "--previews", "3", "--preview-dir", PD])
if ok(r, "series images --preview-dir"):
    want = sorted("frame_%06d_%s.png" % (i, k) for i in (0, 5, 9) for k in ("raw", "processed"))
    check(sorted(os.listdir(PD)) == want, "series images --previews 3 --preview-dir: frames 0, 5, 9 raw+processed (%s)"
          % sorted(os.listdir(PD)))
    check(not os.path.exists(path("pv_previews")), "series images --preview-dir: no default pv_previews folder")
    check(PD in r.stderr, "series images --preview-dir: named on stderr")
    bad = []
    for i in (0, 5, 9):
        pre = path("pv_pre%d.png" % i)
        run(["preprocess", os.path.join(FR, files[i]), pre])
        if read_png(os.path.join(PD, "frame_%06d_raw.png" % i)) != read_png(os.path.join(FR, files[i])):
            bad.append(("raw", i))
        if read_png(os.path.join(PD, "frame_%06d_processed.png" % i)) != read_png(pre):
            bad.append(("processed", i))
    check(not bad, "series images --preview-dir: raw = the frame, processed = preprocess of it (bad %s)" % bad)

refused(run(["series", "images", FR, "--out", path("pv0.csv"), "--previews", "0", "--preview-dir", PD]),
        "series images --preview-dir with --previews 0 (wrote nothing)", "--previews 0")

# ---- series images --timestamps ------------------------------------------------------------
times = [0.25 * i * i + 0.125 for i in range(60)]
TS = path("times.txt")
with open(TS, "w") as f:
    f.write("time_s\n" + "".join("%r\n" % t for t in times))
rows, _ = series(FR, ["--timestamps", TS, "--previews", "0"], "s_ts")
if rows is not None:
    check([float(r["time"]) for r in rows] == times, "series images --timestamps: the time column is the file's")
with open(path("short.txt"), "w") as f:
    f.write("".join("%r\n" % t for t in times[:20]))
r = run(["series", "images", FR, "--out", path("s_short.csv"), "--timestamps", path("short.txt"), "--previews", "0"])
check(r.returncode == 1 and "short.txt" in r.stderr and "20 timestamps" in r.stderr and len(r.stderr.strip().splitlines()) == 1,
      "series images --timestamps with 20 times for 60 frames: one line naming the file (%r)" % r.stderr[:300])
r = run(["series", "images", FR, "--out", path("s_x.csv"), "--timestamps", TS, "--rate", "30"])
refused(r, "series images --timestamps with --rate", "--rate")

# ---- series images --timings ---------------------------------------------------------------
import resource  # noqa: E402
for w2 in (True, False):
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    rows, r = series(FR, ["--timings", "--previews", "0"] + (["--w2"] if w2 else []), "s_tm")
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if rows is None:
        continue
    m = re.search(r"CPU time per frame: decode ([0-9.]+) ms, preprocess ([0-9.]+) ms, persistence ([0-9.]+) ms, "
                  r"W2 ([0-9.]+) ms", r.stderr)
    check(m is not None, "series images --timings: the per-stage CPU times on stderr (%r)" % r.stderr[-300:])
    if m is None:
        continue
    t = [float(v) for v in m.groups()]
    child = (after.ru_utime + after.ru_stime) - (before.ru_utime + before.ru_stime)
    check(all(v >= 0 for v in t) and sum(t) * 60 / 1e3 <= child + 0.02 + 60 * 4 * 0.005e-3,
          "series images --timings: 60 frames x the stage times (%.4f s) within the process's CPU time (%.3f s)"
          % (sum(t) * 60 / 1e3, child))
    check(t[1] > 0 or t[2] > 0, "series images --timings: preprocess or persistence time > 0 (%s)" % t)
    if not w2:
        check(t[3] == 0, "series images --timings without --w2: W2 0.00 ms (%s)" % m.group(4))
    check(allrows is not None and [x["tp0"] for x in rows] == [x["tp0"] for x in allrows], "series images --timings: same rows")
_, r = series(FR, ["--previews", "0"], "s_notm")
check("CPU time per frame" not in r.stderr, "series images without --timings: no stage times")

# ---- a real frame: PeGS2 Step09-0001, green channel -----------------------------------------
REAL = os.path.join(data, "pegs2_step09", "Step09-0001.jpg")
if not os.path.exists(REAL):
    print("%d failures" % len(failures))
    if failures:
        sys.exit(1)
    missing_data("real photoelastic frames not found at %s" % REAL)
green = path("green.png")
if ok(run(["preprocess", REAL, green, "--channel", "green"] + ident), "preprocess real --channel green (raw)"):
    g = read_png(green)
    check((len(g[0]), len(g)) == (900, 840), "the real frame is 900x840")
    RR = (310, 260, 240, 200)
    rr = "%d,%d,%d,%d" % RR
    cg = write_png(path("green_crop.png"), crop(g, *RR))
    for opts in (["--threshold", "p90"], []):
        a, b = path("real_roi.png"), path("real_crop.png")
        if ok(run(["preprocess", REAL, a, "--channel", "green", "--roi", rr] + opts), "preprocess real --roi") and \
                ok(run(["preprocess", cg, b] + opts), "preprocess real crop"):
            check(read_png(a) == read_png(b), "real frame: preprocess --roi %s %s = preprocess of the crop" % (rr, opts))
            da, db = a + ".csv", b + ".csv"
            run(["diagram", "image", a, "--out", da])
            run(["diagram", "image", b, "--out", db])
            check(open(da).read() == open(db).read() and os.path.getsize(da) > 100,
                  "real frame: diagram image of the --roi result = that of the cropped pixels %s" % opts)

print("%d failures" % len(failures))
sys.exit(1 if failures else 0)
