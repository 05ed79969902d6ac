#!/usr/bin/python3
"""Compares two forcescape stores dataset by dataset, value by value (docs/scaling.md).

usage: compare_stores.py A.h5 B.h5 [--ignore-attr NAME ...]

Every group, dataset and attribute of A must be in B and the other way round, with the
same dtype, shape and values (NaN equal to NaN, bit for bit otherwise). Attributes that
may differ between two runs of the same description (provenance: the build that wrote it)
are named with --ignore-attr. Prints one line per difference; exit 1 if there is any.
"""
import argparse
import sys

import h5py
import numpy as np


def walk(f):
    out = {}
    f.visititems(lambda name, obj: out.__setitem__("/" + name, obj))
    out["/"] = f
    return out


def same_values(a, b):
    if a.dtype != b.dtype or a.shape != b.shape:
        return False
    if a.dtype.kind == "f":
        return np.array_equal(a.view(np.uint64 if a.dtype.itemsize == 8 else np.uint32),
                              b.view(np.uint64 if b.dtype.itemsize == 8 else np.uint32)) or \
            np.array_equal(a, b, equal_nan=True)
    return np.array_equal(a, b)


def compare(pa, pb, ignore):
    diffs = []
    with h5py.File(pa, "r") as fa, h5py.File(pb, "r") as fb:
        oa, ob = walk(fa), walk(fb)
        for name in sorted(set(oa) | set(ob)):
            if name not in oa or name not in ob:
                diffs.append("%s: only in %s" % (name, pa if name in oa else pb))
                continue
            a, b = oa[name], ob[name]
            if isinstance(a, h5py.Dataset) != isinstance(b, h5py.Dataset):
                diffs.append("%s: a dataset in one, a group in the other" % name)
                continue
            if isinstance(a, h5py.Dataset):
                va, vb = np.asarray(a[()]), np.asarray(b[()])
                if not same_values(va, vb):
                    diffs.append("%s: values differ (%s %s vs %s %s)" % (name, va.dtype, va.shape, vb.dtype, vb.shape))
            for k in sorted(set(a.attrs) | set(b.attrs)):
                if k in ignore:
                    continue
                if k not in a.attrs or k not in b.attrs:
                    diffs.append("%s attribute %s: only in %s" % (name, k, pa if k in a.attrs else pb))
                    continue
                va, vb = np.asarray(a.attrs[k]), np.asarray(b.attrs[k])
                if not same_values(va, vb):
                    diffs.append("%s attribute %s: %r vs %r" % (name, k, a.attrs[k], b.attrs[k]))
    return diffs


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("a")
    ap.add_argument("b")
    ap.add_argument("--ignore-attr", action="append", default=[])
    args = ap.parse_args()
    diffs = compare(args.a, args.b, set(args.ignore_attr))
    for d in diffs:
        print("%s vs %s: %s" % (args.a, args.b, d))
    return 1 if diffs else 0


if __name__ == "__main__":
    sys.exit(main())
