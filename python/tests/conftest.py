"""Shared helpers of the forcescape Python tests (run by ctest python_pytest, or
`PYTHONPATH=build/python /usr/bin/python3 -m pytest python/tests`).

A missing oracle (gudhi, POT, cv2, h5py) or ../shared/data skips the test visibly, and
fails it when FORCESCAPE_REQUIRE_ORACLES=1 / FORCESCAPE_REQUIRE_DATA=1 (CI sets both), as
tests/support/require.py does for the other script tests."""
import importlib
import os
import pathlib

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
SHARED = pathlib.Path(os.environ.get("FORCESCAPE_SHARED_DATA", ROOT.parent / "shared" / "data"))


def _required(var):
    return os.environ.get(var, "") not in ("", "0")


def need_module(name, package):
    try:
        return importlib.import_module(name)
    except ImportError as e:
        msg = f"oracle missing: {package} (import {name}: {e})"
        if _required("FORCESCAPE_REQUIRE_ORACLES"):
            pytest.fail(msg + " and FORCESCAPE_REQUIRE_ORACLES=1")
        pytest.skip(msg)


def need_data(rel):
    p = SHARED / rel
    if not p.exists():
        msg = f"shared data missing: {p}"
        if _required("FORCESCAPE_REQUIRE_DATA"):
            pytest.fail(msg + " and FORCESCAPE_REQUIRE_DATA=1")
        pytest.skip(msg)
    return p


def multiset(pairs):
    """A GUDHI-format persistence list as a sorted list (exact multiset comparison)."""
    return sorted((int(k), (float(b), float(d))) for k, (b, d) in pairs)


def gudhi_cubical(g, a, superlevel=True):
    import numpy as np
    cells = -a.astype(np.float64) if superlevel else a.astype(np.float64)
    cc = g.CubicalComplex(top_dimensional_cells=cells)
    cc.compute_persistence()
    return cc


@pytest.fixture(scope="session")
def gudhi():
    return need_module("gudhi", "python3-gudhi")


@pytest.fixture(scope="session")
def cv2():
    return need_module("cv2", "python3-opencv")


@pytest.fixture(scope="session")
def real_frame(cv2):
    """Green channel of PeGS2 Step09-0001 (900x840, the photoelastic fringes), uint8."""
    p = need_data("photoelastic/pegs2_step09/Step09-0001.jpg")
    img = cv2.imread(str(p), cv2.IMREAD_COLOR)
    assert img is not None, p
    return img[:, :, 1].copy()


@pytest.fixture(scope="session")
def cli():
    """The C++ command line of this build (forcescape-cv: every command), as a function
    cli(args...) -> CompletedProcess; the oracle the bindings are compared with."""
    import subprocess
    build = pathlib.Path(os.environ.get("FORCESCAPE_BUILD_DIR", ROOT / "build"))
    for name in ("forcescape-cv", "forcescape"):
        exe = build / "cli" / name
        if exe.exists():
            break
    else:
        msg = f"the forcescape CLI is not built in {build}/cli"
        if _required("FORCESCAPE_REQUIRE_ORACLES"):
            pytest.fail(msg)
        pytest.skip(msg)

    def run(*args):
        r = subprocess.run([str(exe)] + [str(a) for a in args], capture_output=True, text=True)
        assert r.returncode == 0, f"{exe.name} {' '.join(map(str, args))}: exit {r.returncode}: {r.stderr[-500:]}"
        return r
    return run


def csv_rows(path):
    """A CLI CSV as dicts of floats (empty field = NaN; text columns kept)."""
    import csv
    import math
    out = []
    with open(path) as f:
        for r in csv.DictReader(f):
            row = {}
            for k, v in r.items():
                try:
                    row[k] = float(v) if v != "" else math.nan
                except ValueError:
                    row[k] = v
            out.append(row)
    return out


def same_number(a, b):
    """Exact equality, NaN equal to NaN."""
    import math
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return True
    return a == b
