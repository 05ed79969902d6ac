#!/usr/bin/python3
"""OpenCV-Python (+ numpy, GUDHI) oracle for forcescape's photoelastic preprocessing.

For each input image k it writes OUTDIR/<k>_exact.png (threshold, min-max rescale with
exact round-half-up, cv2.dilate then cv2.erode with cv2.MORPH_ELLIPSE (2R+1)) and
OUTDIR/<k>_cvnorm.png (the same with cv2.normalize(NORM_MINMAX) for the rescale, whose
rounding differs by at most one grey level). With --gudhi it prints, per input,
"k tp0 tp1 n0 n1" of superlevel cubical persistence (pixels as top cells, floor 0) of
the exact image, from GUDHI's CubicalComplex on the negated image.
"""
import argparse
import math
import sys

import cv2
import numpy as np


def channel(img, name):
    if img.ndim == 2:
        return img
    if img.shape[2] == 4:
        img = cv2.cvtColor(img, cv2.COLOR_BGRA2BGR)
    if name == "luminance":
        return cv2.cvtColor(img, cv2.COLOR_BGR2GRAY)
    idx = {"blue": 0, "green": 1, "red": 2}
    if name in idx:
        return img[:, :, idx[name]].copy()
    w = {"b": 0.0, "g": 0.0, "r": 0.0}
    # tiny parser for the mixes used in the tests: "green-red/2"
    if name == "green-red/2":
        w["g"], w["r"] = 1.0, -0.5
    else:
        raise SystemExit("oracle: unsupported channel " + name)
    m = np.array([[w["b"], w["g"], w["r"]]], dtype=np.float32)
    return cv2.transform(img, m)


def cut_value(g, spec):
    if spec == "none":
        return None
    if spec.startswith("p"):
        p = float(spec[1:])
        hist = np.bincount(g.ravel(), minlength=65536 if g.dtype == np.uint16 else 256)
        need = p / 100.0 * g.size
        cum = np.cumsum(hist)
        ok = np.nonzero((hist > 0) & (cum >= need))[0]
        v = int(ok[0]) if ok.size else hist.size - 1
        ref = np.percentile(g, p, method="inverted_cdf")
        if int(ref) != v:
            print("oracle: warning: inverted_cdf percentile %s != %d" % (ref, v), file=sys.stderr)
        return v
    return float(spec)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--channel", default="luminance")
    ap.add_argument("--threshold", default="90")
    ap.add_argument("--radius", type=int, default=2)
    ap.add_argument("--outdir", required=True)
    ap.add_argument("--gudhi", action="store_true")
    ap.add_argument("files", nargs="+")
    a = ap.parse_args()
    for k, f in enumerate(a.files):
        img = cv2.imread(f, cv2.IMREAD_UNCHANGED)
        if img is None:
            raise SystemExit("oracle: cannot read " + f)
        g = channel(img, a.channel)
        t = g.copy()
        cut = cut_value(g, a.threshold)
        if cut is not None:
            t[t < cut] = 0
        lo, hi = int(t.min()), int(t.max())
        if hi > lo:
            exact = np.floor((t.astype(np.float64) - lo) * 255.0 / (hi - lo) + 0.5).astype(np.uint8)
        else:
            exact = np.zeros(t.shape, np.uint8)
        cvn = cv2.normalize(t, None, 0, 255, cv2.NORM_MINMAX, dtype=cv2.CV_8U)
        if a.radius > 0:
            se = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * a.radius + 1, 2 * a.radius + 1))
            exact = cv2.erode(cv2.dilate(exact, se), se)
            cvn = cv2.erode(cv2.dilate(cvn, se), se)
        cv2.imwrite("%s/%d_exact.png" % (a.outdir, k), exact)
        cv2.imwrite("%s/%d_cvnorm.png" % (a.outdir, k), cvn)
        if a.gudhi:
            import gudhi
            cc = gudhi.CubicalComplex(top_dimensional_cells=-exact.astype(np.float64))
            cc.compute_persistence(homology_coeff_field=2, min_persistence=0)
            tp, n = [0.0, 0.0], [0, 0]
            for dim in (0, 1):
                for b, d in cc.persistence_intervals_in_dimension(dim):
                    life = (0.0 - b) if math.isinf(d) else (d - b)  # essential: death = floor 0
                    if life > 0:
                        tp[dim] += life
                        n[dim] += 1
            print("%d %.17g %.17g %d %d" % (k, tp[0], tp[1], n[0], n[1]))
    return 0


if __name__ == "__main__":
    sys.exit(main())
