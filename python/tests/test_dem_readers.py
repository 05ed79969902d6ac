"""The DEM readers (dump pairs, CSV tables, PeGS2), the dynamic and slab measures and
dem_measures(), each against the C++ command line on the same input (`forcescape measures
dem|csv|pegs2`, every column, exact), and the slabs' persistence against gudhi."""
import math

import numpy as np
import pytest

import forcescape as fs
from conftest import csv_rows, gudhi, multiset, need_data, same_number  # noqa: F401
from test_flag_distances import gudhi_flag

A_COLS = "id1=1,id2=2,fnx=7,fny=8,fnz=9,ftx=10,fty=11,ftz=12"
B_COLS = "id1=2,id2=3,fn=5,ft=12"


def same_rows(py_rows, cli_rows):
    assert len(py_rows) == len(cli_rows) > 0
    for p, c in zip(py_rows, cli_rows):
        assert set(c) <= set(p), sorted(set(c) - set(p))
        bad = {k: (p[k], c[k]) for k in c if not same_number(float(p[k]), c[k])}
        assert not bad, f"timestep {c['timestep']}: {bad}"


def test_dump_measures_are_the_clis(cli, tmp_path):
    # Static, dynamic (broken contacts, differential-network percolation) and slab measures
    # with the slabs' total persistence: the rows of `measures dem --slabs 3 --slab-tp`.
    B = need_data("dem/B_shear")
    atoms, contacts = B / "B_shear_particles.dump", B / "B_shear_contacts.dump"
    out = tmp_path / "m.csv"
    cli("measures", "dem", "--atoms", atoms, "--contacts", contacts, "--columns", B_COLS,
        "--wall-types", "3,4", "--mu", "0.5", "--slabs", "3", "--slab-axis", "y", "--slab-tp",
        "--out", out)
    rows = list(fs.dem_measures(fs.read_dem(atoms, contacts, columns=B_COLS, wall_types="3,4",
                                            progress=False),
                                mu=0.5, slabs=3, slab_axis="y", slab_tp=True))
    same_rows(rows, csv_rows(out))
    # the dynamic measures are defined on every frame but the last
    assert all(math.isfinite(r["broken_ratio"]) for r in rows[:-1])
    assert math.isnan(rows[-1]["broken_ratio"])


def test_dynamic_measures_follow_the_definition():
    # broken_ratio recomputed from the contact arrays of two consecutive frames.
    A = need_data("dem/A_mu0p1")
    frames = list(fs.read_dem(A / "A_mu0p1_particles.dump", A / "A_mu0p1_contacts.dump",
                              columns=A_COLS, progress=False))
    for t, nxt in zip(frames, frames[1:]):
        d = t.dynamic_measures(nxt)
        now = set(zip(t.id1.tolist(), t.id2.tolist()))
        later = set(zip(nxt.id1.tolist(), nxt.id2.tolist()))
        if not now:
            assert math.isnan(d["broken_ratio"])
            continue
        broken = now - later
        assert d["broken_ratio"] == len(broken) / len(now)
        if broken:
            rows = [k for k, p in enumerate(zip(t.id1.tolist(), t.id2.tolist())) if p in broken]
            assert d["mean_fn_broken"] == pytest.approx(float(np.mean(t.fn[rows])), rel=1e-13)
    with pytest.raises(TypeError, match="DemFrame"):
        frames[0].dynamic_measures("next")
    with pytest.raises(ValueError, match="face_band"):
        frames[0].dynamic_measures(frames[1], face_band=-1)


def test_slabs_partition_the_frame_and_their_persistence_is_gudhis(gudhi):
    B = need_data("dem/B_shear")
    f = next(fs.read_dem(B / "B_shear_particles.dump", B / "B_shear_contacts.dump", columns=B_COLS,
                         progress=False))
    s = f.slab_measures(4, axis="x", tp=True)
    assert s["n_particles"].sum() == len(f.id)
    rows = np.sort(np.concatenate(s["contacts"]))
    assert s["n_contacts"].sum() == len(rows) <= len(f.id1)
    assert len(np.unique(rows)) == len(rows)
    for k, r in enumerate(s["contacts"]):
        u, v, w = f._net.subgraph(r, "normal")
        d = fs.flag_persistence(u, v, w, dims=(0, 1))
        want = gudhi_flag(gudhi, u, v, w, 1)
        assert multiset(d.persistence()) == multiset(want), f"slab {k}"
        n = s["n_particles"][k]
        assert s["tp0"][k] == (d.total_persistence(0) / n if n else s["tp0"][k])
    with pytest.raises(ValueError, match="axis"):
        f.slab_measures(3, axis="w")
    with pytest.raises(ValueError, match="not an axis of this 2D frame"):  # no z slabs
        f.slab_measures(3, axis="z")
    with pytest.raises(ValueError, match="n_slabs"):
        f.slab_measures(0)
    with pytest.raises(ValueError, match="slab_tp needs"):
        list(fs.dem_measures([f], slab_tp=True))


def _write_csv_tables(frames, pc, cc):
    with open(pc, "w") as f:
        f.write("step,pid,kind,px,py,pz,rad\n")
        for fr in frames:
            for i, t, x, r in zip(fr.id.tolist(), fr.type.tolist(), fr.x.tolist(), fr.radius.tolist()):
                f.write("%d,%d,%d,%r,%r,%r,%r\n" % (fr.timestep, i, t, x[0], x[1], x[2], r))
    with open(cc, "w") as f:
        f.write("step,a,b,force,tang\n")
        for fr in frames:
            for a, b, w, t in zip(fr.id1.tolist(), fr.id2.tolist(), fr.fn_signed.tolist(), fr.ft.tolist()):
                f.write("%d,%d,%d,%r,%r\n" % (fr.timestep, a, b, w, t))


def test_csv_reader_is_the_clis(cli, tmp_path):
    # Three frames of B written as an in-house code's tables (renamed columns).
    B = need_data("dem/B_shear")
    frames = list(fs.read_dem(B / "B_shear_particles.dump", B / "B_shear_contacts.dump", columns=B_COLS,
                              wall_types="3,4", progress=False))[:3]
    pc, cc = tmp_path / "particles.csv", tmp_path / "contacts.csv"
    _write_csv_tables(frames, pc, cc)
    cols, pcols = "id1=a,id2=b,fn=force,ft=tang", "id=pid,type=kind,x=px,y=py,z=pz,radius=rad"
    out = tmp_path / "m.csv"
    cli("measures", "csv", "--particles", pc, "--contacts", cc, "--columns", cols, "--frame-column", "step",
        "--particle-columns", pcols, "--wall-types", "3,4", "--slabs", "2", "--out", out)
    got = list(fs.read_dem_csv(pc, cc, cols, particle_columns={"id": "pid", "type": "kind", "x": "px",
                                                               "y": "py", "z": "pz", "radius": "rad"},
                               frame_column="step", wall_types="3,4", progress=False))
    assert [g.timestep for g in got] == [f.timestep for f in frames]
    for g, f in zip(got, frames):
        np.testing.assert_array_equal(g.id, f.id)
        np.testing.assert_array_equal(g.x, f.x)
        np.testing.assert_array_equal(g.id1, f.id1)
        np.testing.assert_array_equal(g.fn, f.fn)
        np.testing.assert_array_equal(g.wall, f.wall)
    same_rows(list(fs.dem_measures(got, slabs=2)), csv_rows(out))
    # the string form of particle_columns is the CLI's
    again = list(fs.read_dem_csv(pc, cc, cols, particle_columns=pcols, frame_column="step", progress=False))
    assert [len(g.id1) for g in again] == [len(g.id1) for g in got]
    with pytest.raises(ValueError, match="particle_columns"):
        fs.read_dem_csv(pc, cc, cols, particle_columns="id")
    with pytest.raises(OSError, match="nope.csv"):
        fs.read_dem_csv(tmp_path / "nope.csv", cc, cols)
    with pytest.raises(ValueError, match="columns"):
        fs.read_dem_csv(pc, cc, "id1=a")
    (tmp_path / "bad.csv").write_text("step,a,b,force,tang\n1,1,2,zz,0\n")
    with pytest.raises(fs.InputError, match="bad.csv"):
        list(fs.read_dem_csv(pc, tmp_path / "bad.csv", cols, particle_columns=pcols, frame_column="step"))


def test_pegs2_reader_is_the_clis(cli, tmp_path, gudhi):
    P = need_data("photoelastic/pegs2_step09/pegs2_solution_luedkej")
    pos, adj = P / "particle_positions.txt", P / "Adjacency_list.txt"
    out = tmp_path / "m.csv"
    cli("measures", "pegs2", "--positions", pos, "--adjacency", adj, "--slabs", "2", "--slab-tp", "--out", out)
    frames = list(fs.read_pegs2(pos, adj, progress=False))
    assert len(frames) > 1 and [f.timestep for f in frames] == sorted(f.timestep for f in frames)
    same_rows(list(fs.dem_measures(frames, slabs=2, slab_tp=True)), csv_rows(out))
    # each disk-disk contact once (PeGS2 lists it from both sides), walls never graph edges
    f = frames[0]
    pairs = list(zip(f.id1.tolist(), f.id2.tolist()))
    assert len(pairs) == len(set(pairs))
    u, v, w, contact = f.graph()
    assert not f.contact_wall[contact].any()
    # the frame's persistence, gudhi's on the same graph
    d = fs.dem_persistence(f, dims=(0, 1))
    assert multiset(d.persistence()) == multiset(gudhi_flag(gudhi, u, v, w, 1))
    with pytest.raises(OSError, match="missing.txt"):
        fs.read_pegs2(P / "missing.txt", adj)
    (tmp_path / "adj.txt").write_text("1,1,2,0.5\n")
    with pytest.raises(fs.InputError, match="adj.txt"):
        list(fs.read_pegs2(pos, tmp_path / "adj.txt"))
