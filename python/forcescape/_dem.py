"""DEM frames as iterators (LAMMPS/LIGGGHTS dumps, in-house CSV tables, PeGS2 solutions),
their classical, dynamic and regional (slab) measures, and their contact networks'
persistence."""
import math
from types import SimpleNamespace

from . import _core
from ._files import check_readable
from ._progress import Progress
from ._topology import flag_persistence

__all__ = ["read_dem", "read_dem_csv", "read_pegs2", "dem_persistence", "dem_measures"]

_AXES = {"x": 0, "y": 1, "z": 2, 0: 0, 1: 1, 2: 2}


class DemFrame(SimpleNamespace):
    """One DEM frame: timestep, particles (id, type, x (n, 3), v, omega, radius, mass,
    wall) and contacts (id1, id2, fn, ft, fn_signed, overlap, contact_wall) as numpy arrays.
    .graph(...) gives the engine's weighted contact network."""

    def graph(self, weight="normal", exclude_walls=False, cutoff=0.0):
        """(u, v, w, contact) of the force network: one edge per particle-particle contact,
        w = |normal| (or "tangential", "total", a kept column's name); contact = the row of
        the contact arrays each edge comes from."""
        return self._net.graph(str(weight), bool(exclude_walls), float(cutoff))

    def measures(self, mu=0.0, rattler_contacts=2, density=1.0, kn=0.0, hertz=False,
                 gravity=(0.0, 0.0, 0.0)):
        """The classical DEM measures of this frame (docs/dem.md), as a dict: n_particles,
        n_contacts, mean_fn, mean_ft, mean_ft_over_fn, coordination (2M/N), n_rattlers
        (fewer than `rattler_contacts` contacts), c_star, sliding_fraction and mobile_ratio
        (with a friction coefficient mu > 0), kinetic / potential / elastic (kn > 0) energies,
        the contact stress tensor (xx yy zz xy xz yz) and pressure, volume_fraction, speeds."""
        return self._net.measures(float(mu), int(rattler_contacts), float(density), float(kn),
                                  bool(hertz), [float(g) for g in gravity])

    def dynamic_measures(self, next_frame, face_band=0.0):
        """What changed from this frame to `next_frame` (the next one of the series), as a
        dict: broken_ratio (contacts of this frame missing in the next, over this frame's
        contacts), mean_fn_broken (their mean |Fn| here), and the differential force
        network |fn(t+dt) - fn(t)| (normal force vectors; a contact of one frame only
        counts with 0 in the other): percolation_lr / percolation_tb, the largest
        threshold at which the contacts above it join the two x faces / y faces. Faces:
        particles within `face_band` (0: the largest diameter) of the packing's extent.
        NaN where undefined (no contacts, a box thinner than two bands)."""
        if not isinstance(next_frame, DemFrame):
            raise TypeError("next_frame must be a DemFrame (a frame of read_dem / read_dem_csv / read_pegs2)")
        return self._net.dynamic_measures(next_frame._net, float(face_band))

    def slab_measures(self, n_slabs, axis="y", tp=False):
        """Regional measures: the box cut into `n_slabs` slabs of equal width along `axis`
        ("x", "y", "z"); a particle belongs to the slab of its centre, a contact to the slab
        of its midpoint. Returns a dict of arrays, one entry per slab: n_particles,
        n_contacts, mean_fn, coordination, contacts (each slab's rows of the contact
        arrays); with tp=True also tp0 and tp1, the total persistence of the slab's force
        network (weight |normal force|) divided by its particle count (NaN for an empty
        slab), as `forcescape measures dem --slabs N --slab-tp` writes them."""
        if axis not in _AXES:
            raise ValueError(f"axis must be 'x', 'y' or 'z', got {axis!r}")
        s = self._net.slab_measures(_AXES[axis], int(n_slabs))
        if tp:
            import numpy as np
            tp0, tp1 = [], []
            for rows, n in zip(s["contacts"], s["n_particles"]):
                u, v, w = self._net.subgraph(rows, "normal")
                d = flag_persistence(u, v, w, dims=(0, 1))
                tp0.append(d.total_persistence(0) / n if n else math.nan)
                tp1.append(d.total_persistence(1) / n if n else math.nan)
            s["tp0"], s["tp1"] = np.array(tp0), np.array(tp1)
        return s


def read_dem(atoms, contacts=None, columns="id1=1,id2=2,fn=3", wall_types="", wall_ids="",
             dimension=0, skip_unmatched=False, keep_columns=(), progress=None):
    """Iterate over the frames of a LAMMPS/LIGGGHTS `dump custom` atom file and its `dump
    local` contact file (plain or .gz), matched by timestep. columns: which contact column
    holds what, as `forcescape diagram dem --columns` (e.g.
    "id1=1,id2=2,fnx=7,fny=8,fnz=9,ftx=10,fty=11,ftz=12"). wall_types / wall_ids: "3,4".
    OSError when a file cannot be opened; InputError (a ValueError) naming the file and
    timestep on bad content."""
    check_readable(atoms)
    if contacts is not None:
        check_readable(contacts)
    r = _core.dump_pair_reader(str(atoms), "" if contacts is None else str(contacts), str(columns),
                               str(wall_types), str(wall_ids), int(dimension), bool(skip_unmatched),
                               [str(c) for c in keep_columns])
    return _frames(r, progress)


def read_dem_csv(particles, contacts, columns, particle_columns=None, frame_column="frame",
                 wall_types="", wall_ids="", dimension=0, skip_unmatched=False, keep_columns=(),
                 progress=None):
    """Iterate over the frames of an in-house DEM code's CSV tables (header line; plain or
    .gz), as `forcescape measures csv` reads them: consecutive rows with the same value in
    `frame_column` form a frame (a file without that column is one frame, timestep 0), and
    the particles' and contacts' frames are matched by that value.

    particles: columns by the standard names (id, type, x, y, z, radius or diameter, vx,
    vy, vz, omegax, ..., mass); particle_columns maps a standard name to the header your
    code uses, as a dict ({"id": "pid", "x": "px"}) or "id=pid,x=px". contacts: `columns`
    says which column holds what, by header name or 1-based position (e.g.
    "id1=a,id2=b,fn=force" or "id1=a,id2=b,fnx=fx,fny=fy"). The box is the particles'
    bounding box (centre +- radius), nothing periodic. Yields DemFrame objects.
    OSError when a file cannot be opened; InputError naming the file and line on bad
    content; ValueError on bad options."""
    check_readable(particles)
    check_readable(contacts)
    names = []
    if particle_columns:
        items = particle_columns.items() if isinstance(particle_columns, dict) else (
            item.split("=", 1) if "=" in item else (item, "") for item in str(particle_columns).split(","))
        for standard, header in items:
            if not standard or not header:
                raise ValueError(f"particle_columns: {standard!r} is not name=header")
            names.append((str(standard), str(header)))
    r = _core.csv_pair_reader(str(particles), str(contacts), str(columns), names, str(frame_column),
                              str(wall_types), str(wall_ids), int(dimension), bool(skip_unmatched),
                              [str(c) for c in keep_columns])
    return _frames(r, progress)


def read_pegs2(positions, adjacency, progress=None):
    """Iterate over the frames of a PeGS2 (photoelastic grain solver v2) force solution:
    particle_positions.txt (frame, id, x_px, y_px, r_px, edge) and Adjacency_list.txt
    (frame, id1, id2, tangential_N, normal_N; id2 = -1 is a wall). PeGS2 solves each disk on
    its own, so every disk-disk contact is listed from both sides with two force
    estimates: they are merged (mean normal, mean |tangential|). Wall contacts count as
    wall contacts and are never graph edges. Frames in increasing frame number
    (DemFrame.timestep = the PeGS2 frame). OSError / InputError as read_dem."""
    check_readable(positions)
    check_readable(adjacency)
    return _frames(_core.pegs2_reader(str(positions), str(adjacency)), progress)


def _frames(r, progress):
    bar = Progress(None, "DEM frames", progress)
    try:
        while True:
            net = r.next()
            if net is None:
                break
            bar.step()
            yield DemFrame(_net=net, **net.as_dict())
    finally:
        bar.close()


def dem_measures(frames, mu=0.0, rattler_contacts=2, density=1.0, kn=0.0, hertz=False,
                 gravity=(0.0, 0.0, 0.0), slabs=0, slab_axis="y", slab_tp=False, face_band=0.0):
    """The measures of every frame of a series, one dict per frame, as `forcescape
    measures dem|csv|pegs2` writes its CSV rows: timestep, the static measures
    (DemFrame.measures; the stress tensor as stress_xx ... stress_yz), the dynamic ones
    against the next frame (DemFrame.dynamic_measures; NaN on the last frame) and, with
    slabs=N, slab<k>_n_particles, slab<k>_n_contacts, slab<k>_mean_fn,
    slab<k>_coordination (and slab<k>_tp0, slab<k>_tp1 with slab_tp=True). Holds two
    frames at a time. Undefined values are NaN (the CLI's empty fields)."""
    if slab_tp and not slabs:
        raise ValueError("slab_tp needs slabs=N")
    frames = iter(frames)
    cur = next(frames, None)
    while cur is not None:
        nxt = next(frames, None)
        m = cur.measures(mu=mu, rattler_contacts=rattler_contacts, density=density, kn=kn,
                         hertz=hertz, gravity=gravity)
        row = {"timestep": cur.timestep}
        for k, v in m.items():
            if k == "stress":
                for name, x in zip(("xx", "yy", "zz", "xy", "xz", "yz"), v):
                    row["stress_" + name] = x
            else:
                row[k] = v
        nan = math.nan
        d = cur.dynamic_measures(nxt, face_band) if nxt is not None else dict(
            broken_ratio=nan, mean_fn_broken=nan, percolation_lr=nan, percolation_tb=nan)
        row.update(d)
        if slabs:
            s = cur.slab_measures(slabs, slab_axis, tp=slab_tp)
            for k in range(slabs):
                for name in ("n_particles", "n_contacts", "mean_fn", "coordination") + (
                        ("tp0", "tp1") if slab_tp else ()):
                    row[f"slab{k}_{name}"] = s[name][k].item()
        yield row
        cur = nxt


def dem_persistence(frame, dims=(0, 1), weight="normal", exclude_walls=False, cutoff=0.0, floor=0.0):
    """flag_persistence of a DEM frame's force network (birth_cell/death_cell index the
    frame's contacts, as the store's DEM diagrams do)."""
    u, v, w, contact = frame.graph(weight, exclude_walls, cutoff)
    d = flag_persistence(u, v, w, dims=dims, floor=floor)
    for name in ("birth_cell", "death_cell"):
        cells = getattr(d, name)
        ok = cells >= 0
        cells[ok] = contact[cells[ok]]
    return d
