"""A longer DEM run from a short real one: a LAMMPS dump's frames repeated, timesteps
renumbered 0, 1000, 2000, ... (used by crash_test.py, mpi_test.py and
bench/mpi/bench_scaling.py on the shared B_shear dumps), and their [dem] table."""
import re

# The [dem] table of a run over the shared B_shear dumps (their file names, the columns
# of its contact dump: ../shared/data/dem/README.md, the walls' types and the friction),
# for the run descriptions of crash_test.py, mpi_test.py, cycles_run_test.py and
# bench/mpi/bench_scaling.py; each adds its own keys after it.
B_SHEAR_DEM = ('[dem]\natoms = "B_shear_particles.dump"\ncontacts = "B_shear_contacts.dump"\n'
               'columns = "id1=2,id2=3,fn=5,fnx=6,fny=7,fnz=8,ftx=9,fty=10,ftz=11,ft=12"\n'
               'wall_types = [3, 4]\nexclude_walls = true\nmu = 0.5\n')


def write_repeated(src, dst, count=None, times=None):
    """Writes `count` frames (or `times` times src's n frames) to dst, src's frames
    repeated in order: frame k is src's frame k mod n, with timestep 1000 k."""
    with open(src) as f:
        frames = [x for x in re.split(r"(?=ITEM: TIMESTEP\n)", f.read()) if x]
    if count is None:
        count = times * len(frames)
    with open(dst, "w") as out:
        for k in range(count):
            lines = frames[k % len(frames)].split("\n")
            lines[1] = str(1000 * k)
            out.write("\n".join(lines))
    return len(frames)
