"""cubical_persistence against python3-gudhi's CubicalComplex: exact multisets on random
and real arrays of every dtype, 2D and 3D, superlevel and sublevel, every layout."""
import numpy as np
import pytest

import forcescape as fs
from conftest import gudhi_cubical, multiset, need_module

DTYPES = [np.uint8, np.uint16, np.float32, np.float64]


def random_array(rng, shape, dtype, levels=None):
    if np.issubdtype(dtype, np.integer):
        hi = levels or np.iinfo(dtype).max
        return rng.integers(0, hi + 1, shape).astype(dtype)
    a = rng.random(shape).astype(dtype)
    if levels:  # ties
        a = (np.floor(a * levels) / levels).astype(dtype)
    return a


@pytest.mark.parametrize("dtype", DTYPES)
@pytest.mark.parametrize("shape", [(37, 53), (2, 2), (64, 3), (9, 11, 13)])
@pytest.mark.parametrize("levels", [None, 7])
def test_equals_gudhi_superlevel(gudhi, dtype, shape, levels):
    rng = np.random.default_rng(hash((str(dtype), shape, levels)) % 2**32)
    a = random_array(rng, shape, dtype, levels)
    dims = tuple(range(a.ndim))
    # Floor at or below the minimum: the full filtration, which is what GUDHI computes.
    floor = 0.0 if np.issubdtype(dtype, np.integer) else float(a.min())
    d = fs.cubical_persistence(a, dims=dims, floor=floor)
    assert multiset(d.persistence()) == multiset(gudhi_cubical(gudhi, a).persistence())
    for k in dims:
        ours = np.sort(d.persistence_intervals_in_dimension(k), axis=0)
        cc = gudhi_cubical(gudhi, a)
        theirs = np.sort(cc.persistence_intervals_in_dimension(k), axis=0) if d.count(k) else np.empty((0, 2))
        np.testing.assert_array_equal(ours, theirs.reshape(-1, 2))


@pytest.mark.parametrize("dtype", DTYPES)
@pytest.mark.parametrize("shape", [(41, 29), (8, 9, 10)])
def test_equals_gudhi_sublevel(gudhi, dtype, shape):
    rng = np.random.default_rng(7)
    a = random_array(rng, shape, dtype, 11)
    d = fs.cubical_persistence(a, dims=tuple(range(a.ndim)), superlevel=False)
    assert not d.superlevel
    assert (d.birth <= d.death).all()
    assert multiset(d.persistence()) == multiset(gudhi_cubical(gudhi, a, superlevel=False).persistence())


def test_real_frame_equals_gudhi(gudhi, real_frame):
    d = fs.cubical_persistence(real_frame)
    assert d.shape == real_frame.shape
    assert multiset(d.persistence()) == multiset(gudhi_cubical(gudhi, real_frame).persistence())
    # and the float64 version of the same frame, floor at its minimum
    f = real_frame.astype(np.float64) / 255.0
    d2 = fs.cubical_persistence(f, floor=float(f.min()))
    np.testing.assert_array_equal(np.sort(d2.in_dim(1) * 255.0, axis=0).round(9),
                                  np.sort(d.in_dim(1), axis=0).astype(float))


def test_floor_truncates_like_the_engine_convention(gudhi):
    rng = np.random.default_rng(3)
    a = rng.random((30, 40))
    floor = 0.4
    d = fs.cubical_persistence(a, floor=floor)
    assert (d.death >= floor).all() and (d.birth > floor).all()
    assert (d.death[d.essential] == floor).all()
    # GUDHI's full diagram truncated at the floor (tests/topology/gudhi_oracle.hpp's rule)
    want = []
    for k, (b, e) in gudhi_cubical(gudhi, a).persistence():
        birth, death = -b, -e
        if birth < floor:
            continue
        ess = death < floor
        death = floor if ess else death
        if birth != death:
            want.append((k, birth, death, ess))
    got = list(zip(d.dim.tolist(), d.birth.tolist(), d.death.tolist(), d.essential.tolist()))
    assert sorted(got) == sorted(want)


def test_locations_point_at_the_values():
    rng = np.random.default_rng(5)
    for a in (rng.integers(0, 256, (50, 70)).astype(np.uint8), rng.random((7, 8, 9))):
        for view in (a, np.asfortranarray(a), a.T, a[::-1], a[..., ::-1]):
            d = fs.cubical_persistence(view, dims=tuple(range(a.ndim)), floor=0.0)
            np.testing.assert_array_equal(view[d.birth_index()], d.birth)
            fin = ~d.essential
            np.testing.assert_array_equal(view[d.death_index()][fin], d.death[fin])
            assert (d.death_cell[d.essential] == -1).all()


def test_layouts_same_multiset_and_no_copy():
    rng = np.random.default_rng(11)
    a = rng.integers(0, 256, (60, 45), dtype=np.uint8)
    ref = fs.cubical_persistence(a)
    assert not ref.copied
    key = lambda d: sorted(zip(d.dim.tolist(), d.birth.tolist(), d.death.tolist(), d.essential.tolist()))
    for view, in_place in [(np.asfortranarray(a), True), (a.T, True), (a[::-1, ::-1], True),
                           (np.ascontiguousarray(a.T).T, True), (a[::2, ::3], False),
                           (a[:, 5:40], False)]:
        d = fs.cubical_persistence(view)
        assert d.copied is (not in_place)
        if view.shape == a.shape or view.T.shape == a.shape:
            assert key(d) == key(ref)
        else:
            assert key(d) == key(fs.cubical_persistence(np.ascontiguousarray(view)))
        if not in_place:
            with pytest.raises(ValueError, match="copy=False"):
                fs.cubical_persistence(view, copy=False)
        else:
            fs.cubical_persistence(view, copy=False)
    v = rng.random((6, 7, 8))
    for view in (v, np.asfortranarray(v), v.transpose(1, 2, 0), v[:, ::-1]):
        d = fs.cubical_persistence(view, dims=(0, 1, 2), copy=False)
        assert not d.copied
        assert key(d) == key(fs.cubical_persistence(v, dims=(0, 1, 2)))


def test_connectivity_4_dim0_against_union_find():
    rng = np.random.default_rng(2)
    a = rng.integers(0, 6, (23, 31)).astype(np.uint8)
    d = fs.cubical_persistence(a, dims=(0,), connectivity=4)
    # plain superlevel union-find, 4-neighbours, elder rule
    h, w = a.shape
    order = sorted(range(h * w), key=lambda i: (-int(a.flat[i]), i))
    parent, birth, pts = {}, {}, []

    def find(x):
        while parent[x] != x:
            parent[x] = parent[parent[x]]
            x = parent[x]
        return x
    for i in order:
        parent[i], birth[i] = i, int(a.flat[i])
        y, x = divmod(i, w)
        for yy, xx in ((y - 1, x), (y + 1, x), (y, x - 1), (y, x + 1)):
            j = yy * w + xx
            if 0 <= yy < h and 0 <= xx < w and j in parent:
                ri, rj = find(i), find(j)
                if ri != rj:
                    young, old = (ri, rj) if birth[ri] < birth[rj] else (rj, ri)
                    if birth[young] > a.flat[i]:
                        pts.append((birth[young], int(a.flat[i])))
                    parent[young] = old
    roots = {find(i) for i in parent}
    pts += [(birth[r], 0) for r in roots if birth[r] > 0]
    assert sorted(pts) == sorted(zip(d.birth.astype(int).tolist(), d.death.astype(int).tolist()))


def test_measures():
    rng = np.random.default_rng(4)
    a = rng.integers(0, 256, (80, 90), dtype=np.uint8)
    d = fs.cubical_persistence(a)
    for k in (0, 1):
        pts = d.in_dim(k)
        assert pts.shape == (d.count(k), 2)
        assert d.total_persistence(k) == float(np.sum(pts[:, 0] - pts[:, 1]))
    for theta in (0.5, 10, 100, 255, 300):
        b0, b1 = d.betti(theta)
        assert b0 == int(np.sum((d.in_dim(0)[:, 1] < theta) & (theta <= d.in_dim(0)[:, 0])))
        assert b1 == d.betti(theta, dim=1)
    # Betti numbers at theta = the components / holes of the superlevel set {a >= theta}
    cv2 = need_module("cv2", "python3-opencv")
    for theta in (60, 128, 200):
        n, _ = cv2.connectedComponents((a >= theta).astype(np.uint8), connectivity=8)
        assert d.betti(theta, dim=0) == n - 1
    np.testing.assert_array_equal(d.betti(np.array([10.0, 100.0]), dim=0),
                                  [d.betti(10.0, dim=0), d.betti(100.0, dim=0)])
    assert d.betti_numbers() == [1, 0]


def test_threads_do_not_change_the_result():
    rng = np.random.default_rng(8)
    a = rng.integers(0, 256, (300, 300), dtype=np.uint8)
    d1 = fs.cubical_persistence(a, threads=1)
    d2 = fs.cubical_persistence(a, threads=2)
    for name in ("dim", "birth", "death", "essential", "birth_cell", "death_cell"):
        np.testing.assert_array_equal(getattr(d1, name), getattr(d2, name))


def test_byte_order_and_sublevel_ceiling(gudhi):
    rng = np.random.default_rng(12)
    a = rng.random((30, 20))
    big = a.astype(">f8")
    d = fs.cubical_persistence(big, floor=0.0)
    assert d.copied
    np.testing.assert_array_equal(d.birth, fs.cubical_persistence(a, floor=0.0).birth)
    with pytest.raises(ValueError, match="byte order"):
        fs.cubical_persistence(big, copy=False)
    u = rng.integers(0, 1000, (25, 25)).astype(">u2")
    assert multiset(fs.cubical_persistence(u).persistence()) == multiset(gudhi_cubical(gudhi, u.astype(np.uint16)).persistence())
    # sublevel with a ceiling: values above it never enter, essential features die at it
    s = fs.cubical_persistence(a, superlevel=False, floor=0.5)
    assert s.floor == 0.5 and (s.birth < 0.5).all() and (s.death[s.essential] == 0.5).all()
