"""DEM dumps as an iterator of frames, and their contact networks' persistence."""
from types import SimpleNamespace

from . import _core
from ._files import check_readable
from ._progress import Progress
from ._topology import flag_persistence

__all__ = ["read_dem", "dem_persistence"]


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
    r = _core.DumpPairReader(str(atoms), "" if contacts is None else str(contacts), str(columns),
                             str(wall_types), str(wall_ids), int(dimension), bool(skip_unmatched),
                             [str(c) for c in keep_columns])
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
