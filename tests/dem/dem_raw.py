"""Independent reading of LAMMPS/LIGGGHTS text dumps (no forcescape code): frames of a
dump file as (timestep, column names, rows of floats). Used by the dem CLI tests to
compute n_contacts and mean_fn straight from the raw text."""
import math


def frames(path):
    with open(path) as f:
        lines = f.read().split("\n")
    i = 0
    while i < len(lines):
        if lines[i].strip() != "ITEM: TIMESTEP":
            i += 1
            continue
        ts = int(lines[i + 1])
        n = int(lines[i + 3])
        cols = lines[i + 8].split()[2:]
        rows = [[float(x) for x in l.split()] for l in lines[i + 9:i + 9 + n]]
        yield ts, cols, rows
        i += 9 + n


def contact_stats(path, id1, id2, fn_cols):
    """Per frame: (timestep, n_contacts over distinct pairs, mean |Fn|), fn_cols =
    one 0-based column (signed magnitude) or three (vector)."""
    out = []
    for ts, cols, rows in frames(path):
        seen = {}
        for r in rows:
            key = (min(r[id1], r[id2]), max(r[id1], r[id2]))
            if key in seen:
                continue
            if len(fn_cols) == 1:
                seen[key] = abs(r[fn_cols[0]])
            else:
                seen[key] = math.sqrt(sum(r[c] ** 2 for c in fn_cols))
        n = len(seen)
        out.append((ts, n, sum(seen.values()) / n if n else None))
    return out


def close(a, b, tol):
    return abs(a - b) <= tol * max(abs(a), abs(b), 1e-300)
