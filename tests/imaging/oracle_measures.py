#!/usr/bin/python3
"""OpenCV-Python / numpy oracle for imaging::image_measures (mean brightness, mean G^2).

Each --case "FRAME [options]" (several in one run: cv2 takes a second to import) is one
frame file (read as is, cv2.IMREAD_UNCHANGED: 8- or 16-bit grey) and a region
(--roi X,Y,W,H; --crop W,H cuts the frame top-left first; --circle X,Y,R keeps the
pixels (x - X)^2 + (y - Y)^2 <= R^2 of the frame; --mask FILE keeps its non-zero pixels,
the frame's size) it prints one line per slab set, prefixed by the case's number:

  <i> all   <n> <mean brightness> <mean G^2, cv2> <mean G^2, numpy>
  <i> s<k>  ...                     (--slabs N --axis x|y: slab k)

G^2 twice: "cv2" is cv2.Sobel(ksize=3, scale=1/8) in float32 on the whole frame, squared
and summed in float32 (what labs' OpenCV pipelines compute); "numpy" is the same stencil
written out in float64 with numpy (border reflect-101 = np.pad mode "reflect"), an
independent check of the stencil. Means are math.fsum / n (exactly rounded sums); "nan"
when no pixel is kept. Slab of column c of a region W wide: (2c + 1) N // (2W) (the
pixel's centre, docs/imaging.md); rows likewise.
"""
import argparse
import math
import shlex

import cv2
import numpy as np


def measure(case, argv):
    ap = argparse.ArgumentParser()
    ap.add_argument("frame")
    ap.add_argument("--roi")
    ap.add_argument("--crop")
    ap.add_argument("--circle")
    ap.add_argument("--mask")
    ap.add_argument("--slabs", type=int, default=0)
    ap.add_argument("--axis", default="y")
    a = ap.parse_args(argv)

    img = cv2.imread(a.frame, cv2.IMREAD_UNCHANGED)
    assert img is not None and img.ndim == 2 and img.dtype in (np.uint8, np.uint16), a.frame
    H, W = img.shape

    gx = cv2.Sobel(img, cv2.CV_32F, 1, 0, ksize=3, scale=1.0 / 8.0)
    gy = cv2.Sobel(img, cv2.CV_32F, 0, 1, ksize=3, scale=1.0 / 8.0)
    g2_cv = gx * gx + gy * gy  # float32

    f = np.pad(img.astype(np.float64), 1, mode="reflect")
    c = f[1:-1, 1:-1]
    dx = ((f[:-2, 2:] - f[:-2, :-2]) + 2 * (f[1:-1, 2:] - f[1:-1, :-2]) + (f[2:, 2:] - f[2:, :-2])) / 8.0
    dy = ((f[2:, :-2] - f[:-2, :-2]) + 2 * (f[2:, 1:-1] - f[:-2, 1:-1]) + (f[2:, 2:] - f[:-2, 2:])) / 8.0
    g2_np = dx * dx + dy * dy

    fw, fh = W, H
    if a.crop:
        fw, fh = map(int, a.crop.split(","))
    x0, y0, w, h = (0, 0, fw, fh) if not a.roi else tuple(map(int, a.roi.split(",")))
    keep = np.zeros((H, W), dtype=bool)
    keep[y0:y0 + h, x0:x0 + w] = True
    yy, xx = np.mgrid[0:H, 0:W]
    if a.circle:
        X, Y, R = map(float, a.circle.split(","))
        keep &= (xx - X) ** 2 + (yy - Y) ** 2 <= R ** 2
    if a.mask:
        m = cv2.imread(a.mask, cv2.IMREAD_UNCHANGED)
        assert m.shape == (H, W), "the oracle takes masks of the frame's size"
        keep &= m != 0

    if a.slabs > 0:
        if a.axis == "x":
            slab = (2 * (xx - x0) + 1) * a.slabs // (2 * w)
        else:
            slab = (2 * (yy - y0) + 1) * a.slabs // (2 * h)

    def line(name, sel):
        n = int(sel.sum())
        if n == 0:
            print(case, name, 0, "nan", "nan", "nan")
            return
        mean = lambda v: repr(math.fsum(v[sel].astype(np.float64).tolist()) / n)
        print(case, name, n, mean(img), mean(g2_cv), mean(g2_np))

    line("all", keep)
    for k in range(a.slabs):
        line("s%d" % k, keep & (slab == k))


top = argparse.ArgumentParser()
top.add_argument("--case", action="append", required=True)
for i, c in enumerate(top.parse_args().case):
    measure(i, shlex.split(c))
