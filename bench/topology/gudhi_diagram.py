#!/usr/bin/python3
"""The GUDHI (python3-gudhi 3.7.1) counterpart of `forcescape diagram image|graph`:
read, compute superlevel persistence, write the diagram CSV of docs/architecture.md. Used by
bench_topology to time the whole command against GUDHI's Python interface.

usage: gudhi_diagram.py image FILE.png OUT.csv [--dims 0,1] [--floor 0]
       gudhi_diagram.py graph FILE.csv OUT.csv [--dims 0,1] [--floor 0]
"""
import sys

import numpy as np
import gudhi


def main(argv):
    mode, path, out = argv[1:4]
    dims, floor = [0, 1], 0.0
    rest = argv[4:]
    for i in range(0, len(rest), 2):
        if rest[i] == "--dims":
            dims = [int(d) for d in rest[i + 1].split(",")]
        elif rest[i] == "--floor":
            floor = float(rest[i + 1])
    if mode == "image":
        import cv2
        img = cv2.imread(path, cv2.IMREAD_UNCHANGED)
        if img is None:
            sys.exit(f"{path}: not an image")
        cpx = gudhi.CubicalComplex(top_dimensional_cells=-img.astype(np.float64))
        pairs = cpx.persistence(homology_coeff_field=2, min_persistence=0)
    else:
        data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
        u, v, w = data[:, 0].astype(np.int64), data[:, 1].astype(np.int64), data[:, 2]
        ids, inv = np.unique(np.concatenate([u, v]), return_inverse=True)
        a, b = inv[: len(u)], inv[len(u):]
        vmax = np.full(len(ids), -np.inf)
        np.maximum.at(vmax, a, w)
        np.maximum.at(vmax, b, w)
        st = gudhi.SimplexTree()
        for i in range(len(ids)):
            st.insert([i], filtration=-vmax[i])
        for i in range(len(u)):
            st.insert([a[i], b[i]], filtration=-w[i])
        st.expansion(max(dims) + 1)
        pairs = st.persistence(homology_coeff_field=2, min_persistence=0, persistence_dim_max=True)
    with open(out, "w") as f:
        f.write("dim,birth,death,essential\n")
        for dim, (bs, ds) in pairs:
            if dim not in dims:
                continue
            birth, death = -bs, -ds  # ds = inf -> death = -inf
            if birth < floor:
                continue
            essential = death < floor
            if essential:
                death = floor
            if birth == death:
                continue
            f.write("%d,%.17g,%.17g,%d\n" % (dim, birth, death, 1 if essential else 0))


if __name__ == "__main__":
    main(sys.argv)
