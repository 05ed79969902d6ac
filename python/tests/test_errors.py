"""Every bad input is a Python exception naming what is wrong, never a crash."""
import numpy as np
import pytest

import forcescape as fs


def test_nan_and_inf_in_a_float_image():
    a = np.random.default_rng(0).random((20, 30))
    a[3, 7] = np.nan
    with pytest.raises(ValueError, match=r"NaN at index \(3, 7\)"):
        fs.cubical_persistence(a)
    b = np.asfortranarray(a.astype(np.float32))
    b[3, 7] = 0
    b[5, 1] = np.inf
    with pytest.raises(ValueError, match=r"inf at index \(5, 1\)"):
        fs.cubical_persistence(b)


@pytest.mark.parametrize("shape", [(5,), (2, 3, 4, 5), (), (1, 10), (10, 1), (4, 1, 4), (1, 1)])
def test_bad_shapes(shape):
    with pytest.raises(ValueError, match="2D image or a 3D volume|at least 2 pixels"):
        fs.cubical_persistence(np.zeros(shape, np.uint8))


@pytest.mark.parametrize("dtype", [np.int32, np.int8, np.complex128, object, np.float16])
def test_bad_dtypes(dtype):
    with pytest.raises(ValueError, match="uint8, uint16, float32 or float64"):
        fs.cubical_persistence(np.zeros((4, 4), dtype))


def test_bool_is_read_as_0_1():
    a = np.zeros((6, 6), bool)
    a[1:3, 1:3] = True
    d = fs.cubical_persistence(a)
    assert d.in_dim(0).tolist() == [[1.0, 0.0]] and not d.copied


@pytest.mark.parametrize("kwargs, match", [
    (dict(dims=(0, 2)), "dims: 2 is not a homology dimension of a 2D image"),
    (dict(dims=(-1,)), "dims: -1"),
    (dict(dims=()), "dims is empty"),
    (dict(dims="01"), "dims"),
    (dict(connectivity=6), "connectivity 6 is not one of 8"),
    (dict(connectivity="8"), "connectivity must be"),
    (dict(threads=0), "threads must be >= 1"),
    (dict(threads=1.5), "threads must be"),
    (dict(floor=float("nan")), "floor is NaN"),
    (dict(floor=float("inf")), "floor must be finite"),
    (dict(floor="low"), "floor must be a number"),
    (dict(superlevel=False, copy=False), "copy=False"),
])
def test_bad_cubical_options(kwargs, match):
    with pytest.raises(ValueError, match=match):
        fs.cubical_persistence(np.zeros((5, 5), np.uint8), **kwargs)


def test_bad_volume_options():
    with pytest.raises(ValueError, match="connectivity 8 is not one of 26"):
        fs.cubical_persistence(np.zeros((3, 3, 3)), connectivity=8)
    with pytest.raises(ValueError, match="dims: 3 is not a homology dimension of a 3D volume"):
        fs.cubical_persistence(np.zeros((3, 3, 3)), dims=(3,))


@pytest.mark.parametrize("u, v, w, match", [
    ([0, 1], [1, 2, 3], [1.0, 1.0], "same length"),
    ([0, 1], [1, 2], [1.0, -2.0], r"contact 1 \(u=1, v=2, weight=-2.0\): .*negative"),
    ([0, 1], [1, 2], [1.0, np.nan], r"contact 1 .*"),
    ([0, 1], [1, 1], [1.0, 1.0], r"contact 1 .*self"),
    ([0, 1], [1, 0], [1.0, 2.0], r"contact 1 .*duplicate"),
    ([0, -1], [1, 2], [1.0, 2.0], r"contact 1 .*negative"),
    ([0.5, 1], [1, 2], [1.0, 2.0], "integer arrays"),
    ([[0, 1]], [[1, 2]], [[1.0, 2.0]], "1-D arrays"),
    ([0, 1], [1, 2], ["a", "b"], "numeric"),
])
def test_bad_graphs(u, v, w, match):
    with pytest.raises(ValueError, match=match):
        fs.flag_persistence(np.asarray(u), np.asarray(v), np.asarray(w))


def test_bad_flag_options():
    with pytest.raises(ValueError, match="dims: 3 is not a homology dimension of a flag complex"):
        fs.flag_persistence([0], [1], [1.0], dims=(0, 3))
    with pytest.raises(ValueError, match="floor must be finite"):
        fs.flag_persistence([0], [1], [1.0], floor=float("nan"))


@pytest.mark.parametrize("kwargs, match", [
    (dict(q=0.5), "q must be >= 1"),
    (dict(q=float("nan")), "q must be >= 1"),
    (dict(q="two"), "must be numbers"),
    (dict(rel_error=-1), "rel_error must be"),
    (dict(rel_error=float("inf")), "rel_error must be"),
])
def test_bad_distance_options(kwargs, match):
    with pytest.raises(ValueError, match=match):
        fs.wasserstein([[2.0, 1.0]], [[3.0, 1.0]], **kwargs)


@pytest.mark.parametrize("a, match", [
    ([[1.0, np.nan]], "NaN"),
    ([[1.0, np.inf]], "infinite"),
    ([[2.0, 1.0], [1.0, 2.0]], "mixes"),
    ([1.0, 2.0, 3.0], r"\(n, 2\) array"),
])
def test_bad_diagrams(a, match):
    with pytest.raises(ValueError, match=match):
        fs.wasserstein(a, [[3.0, 1.0]])


def test_diagram_methods_refuse_bad_dims():
    d = fs.cubical_persistence(np.eye(5))
    with pytest.raises(ValueError, match="dim 2 was not computed"):
        d.total_persistence(2)
    with pytest.raises(ValueError, match="non-negative integer"):
        d.in_dim(0.5)
    with pytest.raises(ValueError, match="theta is NaN"):
        d.betti(float("nan"))
    with pytest.raises(ValueError, match="not a Diagram"):
        fs.distance_series([d, "x"])


def test_out_of_memory_is_memory_error():
    # A 3D volume whose complex cannot be allocated under a small address-space limit,
    # in a child process (the limit must not hurt the test runner).
    import subprocess
    import sys
    # The limit: what the process maps once the array exists, plus 160 MB (the complex of
    # 200^3 voxels needs more than that whatever the engine's layout; a fixed limit broke
    # when an engine got leaner).
    code = ("import resource, numpy as np, forcescape as fs\n"
            "a = np.random.default_rng(0).integers(0, 255, (200, 200, 200), dtype=np.uint8)\n"
            "fs.cubical_persistence(a[:8, :8, :8], dims=(0, 1, 2), threads=1)\n"  # worker started
            "vm = [int(l.split()[1]) for l in open('/proc/self/status') if l.startswith('VmSize')][0] << 10\n"
            "resource.setrlimit(resource.RLIMIT_AS, (vm + (160 << 20), vm + (160 << 20)))\n"
            "try:\n"
            "    fs.cubical_persistence(a, dims=(0, 1, 2), threads=1)\n"
            "except MemoryError as e:\n"
            "    print('MemoryError:', e)\n")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert "MemoryError: out of memory" in r.stdout, r.stdout
