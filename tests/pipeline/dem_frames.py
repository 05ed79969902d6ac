"""A longer DEM run from a short real one: a LAMMPS dump's frames repeated, timesteps
renumbered 0, 1000, 2000, ... (used by crash_test.py, mpi_test.py and
bench/mpi/bench_scaling.py on the shared B_shear dumps)."""
import re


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
