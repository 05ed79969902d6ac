"""flag_persistence against GUDHI's SimplexTree, wasserstein/bottleneck against POT (through
gudhi.wasserstein) and GUDHI's bottleneck, the series and matrix helpers."""
import math

import numpy as np
import pytest

import forcescape as fs
from conftest import multiset, need_module


def random_graph(rng, n=40, p=0.25, ties=False):
    u, v = np.triu_indices(n, 1)
    keep = rng.random(u.size) < p
    u, v = u[keep], v[keep]
    w = rng.random(u.size) + 0.01
    if ties:
        w = np.round(w * 5) / 5 + 0.2
    perm = rng.permutation(u.size)
    return u[perm] * 3 + 1, v[perm] * 3 + 1, w[perm]  # sparse, non-dense ids


def gudhi_flag(gudhi, u, v, w, max_dim):
    st = gudhi.SimplexTree()
    vmax = {}
    for a, b, x in zip(u.tolist(), v.tolist(), w.tolist()):
        vmax[a] = max(vmax.get(a, -math.inf), x)
        vmax[b] = max(vmax.get(b, -math.inf), x)
    for a, x in vmax.items():
        st.insert([a], filtration=-x)
    for a, b, x in zip(u.tolist(), v.tolist(), w.tolist()):
        st.insert([a, b], filtration=-x)
    st.expansion(max_dim + 1)
    # GUDHI leaves out the essential classes of the complex's top dimension (a graph
    # without triangles reports no loops at all, even with persistence_dim_max=True):
    # declare one dimension more than asked for.
    if st.dimension() <= max_dim:
        st.set_dimension(max_dim + 1)
    st.compute_persistence(persistence_dim_max=True)
    return [(k, p) for k, p in st.persistence() if k <= max_dim]


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("ties", [False, True])
def test_flag_equals_gudhi(gudhi, seed, ties):
    rng = np.random.default_rng(seed)
    u, v, w = random_graph(rng, n=30 + 5 * seed, ties=ties)
    d = fs.flag_persistence(u, v, w, dims=(0, 1, 2))
    assert d.shape is None and d.cell_kind == "graph_edge"
    assert multiset(d.persistence()) == multiset(gudhi_flag(gudhi, u, v, w, 2))
    # locations index the contacts
    np.testing.assert_array_equal(w[d.birth_cell], d.birth)
    fin = ~d.essential
    np.testing.assert_array_equal(w[d.death_cell[fin]], d.death[fin])


def test_flag_dims_and_types():
    rng = np.random.default_rng(1)
    u, v, w = random_graph(rng)
    d01 = fs.flag_persistence(u.astype(np.int32), v.astype(np.uint64), w.astype(np.float32))
    assert d01.dims == (0, 1)
    d0 = fs.flag_persistence(u, v, w.astype(np.float32), dims=(0,))
    np.testing.assert_array_equal(d0.in_dim(0), d01.in_dim(0))
    with pytest.raises(ValueError, match="dim 1 was not computed"):
        d0.in_dim(1)


def diagram_pair(rng, n, m):
    def one(k):
        b = rng.random(k) * 10
        return np.column_stack((b, b - rng.random(k) * 3))
    return one(n), one(m)


@pytest.mark.parametrize("q", [1, 2, 3.5])
@pytest.mark.parametrize("seed", range(5))
def test_wasserstein_equals_pot(gudhi, q, seed):
    wmod = need_module("gudhi.wasserstein", "python3-gudhi + python3-pot")
    rng = np.random.default_rng(seed)
    a, b = diagram_pair(rng, 30 + seed * 20, 25 + seed * 15)
    want = wmod.wasserstein_distance(a[:, ::-1], b[:, ::-1], order=q, internal_p=np.inf)  # GUDHI: birth <= death
    got = fs.wasserstein(a, b, q=q)
    assert got == pytest.approx(want, rel=1e-9, abs=1e-12)
    # GUDHI's orientation (birth < death) gives the same
    assert fs.wasserstein(a[:, ::-1], b[:, ::-1], q=q) == pytest.approx(got, rel=1e-15)
    lo_v, lo, hi = fs.wasserstein(a, b, q=q, rel_error=0.01, bounds=True)
    assert lo <= want * (1 + 1e-9) and want <= hi * (1 + 1e-9) and hi <= (1.01 + 1e-12) * lo


@pytest.mark.parametrize("seed", range(5))
def test_bottleneck_equals_gudhi(gudhi, seed):
    rng = np.random.default_rng(100 + seed)
    a, b = diagram_pair(rng, 40, 33)
    assert fs.bottleneck(a, b) == pytest.approx(gudhi.bottleneck_distance(a[:, ::-1], b[:, ::-1]), rel=1e-12)
    assert fs.wasserstein(a, b, q=math.inf) == fs.bottleneck(a, b)


def test_distances_of_engine_diagrams(gudhi):
    wmod = need_module("gudhi.wasserstein", "python3-gudhi + python3-pot")
    rng = np.random.default_rng(9)
    f1 = rng.integers(0, 256, (64, 64), dtype=np.uint8)
    f2 = np.clip(f1.astype(int) + rng.integers(-10, 11, f1.shape), 0, 255).astype(np.uint8)
    d1, d2 = fs.cubical_persistence(f1), fs.cubical_persistence(f2)
    for dim in (0, 1):
        want = wmod.wasserstein_distance(-d1.in_dim(dim), -d2.in_dim(dim), order=2, internal_p=np.inf)
        assert fs.wasserstein(d1, d2, dim=dim) == pytest.approx(want, rel=1e-9)
        # GUDHI-format intervals without the essential class give the same as POT on them
        g1 = d1.persistence_intervals_in_dimension(dim)
        g2 = d2.persistence_intervals_in_dimension(dim)
        g1, g2 = g1[np.isfinite(g1[:, 1])], g2[np.isfinite(g2[:, 1])]
        assert fs.wasserstein(g1, g2) == pytest.approx(
            wmod.wasserstein_distance(g1, g2, order=2, internal_p=np.inf), rel=1e-9)
    with pytest.raises(ValueError, match="dim="):
        fs.wasserstein(d1, d2)
    # series and matrix
    frames = [fs.cubical_persistence(np.roll(f1, k, axis=0)[:, : 40 + k]) for k in range(5)]
    s = fs.distance_series(frames, dim=1, stride=1)
    mtx = fs.distance_matrix(frames, dim=1, threads=2)
    assert s.shape == (4,) and mtx.shape == (5, 5)
    np.testing.assert_array_equal(np.diag(mtx), 0)
    np.testing.assert_array_equal(mtx, mtx.T)
    for t in range(4):
        assert s[t] == pytest.approx(fs.wasserstein(frames[t], frames[t + 1], dim=1), rel=1e-12)
        assert mtx[t, t + 1] == pytest.approx(s[t], rel=1e-12)
    np.testing.assert_array_equal(fs.distance_matrix(frames, dim=1, threads=1), mtx)
    s2 = fs.distance_series(frames, dim=1, stride=2, particles=np.full(5, 2.0))
    assert s2[0] == pytest.approx(fs.wasserstein(frames[0], frames[2], dim=1) / 2, rel=1e-12)


def test_distance_edge_cases():
    assert fs.wasserstein(np.empty((0, 2)), np.empty((0, 2))) == 0
    assert fs.wasserstein([[3.0, 1.0]], np.empty((0, 2)), q=2) == pytest.approx(1.0)
    assert fs.bottleneck([[3.0, 1.0]], [[3.0, 1.0]]) == 0
