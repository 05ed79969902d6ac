#!/usr/bin/python3
"""Anchor of bench_image_measures: mean brightness and mean G^2 (cv2.Sobel ksize 3,
scale 1/8, float32, as a lab's OpenCV-Python pipeline computes them) of each frame over a
ROI and a circle, whole and per slab (the slab of a pixel's centre, docs/imaging.md), timed
with time.process_time() (CPU of this process) around the computation only (frames are
decoded before). Prints "cpu REP SECONDS" per repetition, then "frame K v1 v2 ..." (whole
brightness, whole G^2, slab brightnesses, slab G^2s) of the last repetition.
usage: cv2_image_measures.py --roi X,Y,W,H --circle X,Y,R --slabs N --axis x|y --reps R FRAME..."""
import argparse
import time

import cv2
import numpy as np

ap = argparse.ArgumentParser()
ap.add_argument("frames", nargs="+")
ap.add_argument("--roi", required=True)
ap.add_argument("--circle", required=True)
ap.add_argument("--slabs", type=int, default=0)
ap.add_argument("--axis", default="y")
ap.add_argument("--reps", type=int, default=3)
a = ap.parse_args()
cv2.setNumThreads(1)  # one core, as ours
imgs = [cv2.imread(f, cv2.IMREAD_UNCHANGED) for f in a.frames]
H, W = imgs[0].shape
x0, y0, w, h = map(int, a.roi.split(","))
cx, cy, r = map(float, a.circle.split(","))
out = []
for rep in range(a.reps):
    t0 = time.process_time()
    out = []
    for img in imgs:
        gx = cv2.Sobel(img, cv2.CV_32F, 1, 0, ksize=3, scale=1.0 / 8.0)
        gy = cv2.Sobel(img, cv2.CV_32F, 0, 1, ksize=3, scale=1.0 / 8.0)
        g2 = gx * gx + gy * gy
        yy, xx = np.mgrid[y0:y0 + h, x0:x0 + w]
        keep = (xx - cx) ** 2 + (yy - cy) ** 2 <= r * r
        b = img[y0:y0 + h, x0:x0 + w][keep].astype(np.float64)
        g = g2[y0:y0 + h, x0:x0 + w][keep].astype(np.float64)
        row = [b.mean(), g.mean()]
        if a.slabs > 0:
            c = (xx - x0) if a.axis == "x" else (yy - y0)
            s = ((2 * c + 1) * a.slabs // (2 * (w if a.axis == "x" else h)))[keep]
            n = np.bincount(s, minlength=a.slabs).astype(np.float64)
            with np.errstate(invalid="ignore", divide="ignore"):
                row += list(np.bincount(s, weights=b, minlength=a.slabs) / n)
                row += list(np.bincount(s, weights=g, minlength=a.slabs) / n)
        out.append(row)
    print("cpu", rep, repr(time.process_time() - t0))
for k, row in enumerate(out):
    print("frame", k, " ".join(repr(float(v)) for v in row))
