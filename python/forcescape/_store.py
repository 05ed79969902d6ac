"""A run's HDF5 store in numpy (through h5py, docs/store.md), and run() to make one."""
import os
import sys
from types import SimpleNamespace

import numpy as np

from . import _core
from ._files import check_readable
from ._topology import Diagram

__all__ = ["open_store", "run", "Store"]


class Store:
    """A forcescape run store, read with h5py (docs/store.md has the layout).

        s = forcescape.open_store("run.h5")
        s.n, s.time, s.series["tp1"], s.signals["force"]
        s.diagram(10)               # Diagram of frame 10 (every stored dim)
        s.heatmap(1), s.correlation("force", "tp1"), s.events

    Values are read when asked for; close() (or a with block) closes the file."""

    def __init__(self, path):
        try:
            import h5py
        except ImportError as e:  # pragma: no cover
            raise ImportError("open_store needs h5py (Debian: python3-h5py)") from e
        check_readable(path)
        self.path = os.fspath(path)
        try:
            self.f = h5py.File(self.path, "r")
        except OSError as e:
            raise OSError(f"{self.path}: not an HDF5 file h5py can read ({e})") from None
        if self.f.attrs.get("format", b"") not in ("forcescape-store", b"forcescape-store"):
            self.f.close()
            raise ValueError(f"{self.path}: not a forcescape store (no format = forcescape-store attribute)")

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def close(self):
        self.f.close()

    def __repr__(self):
        return f"<forcescape.Store {self.path}: {self.n} frames, series {sorted(self.series)}>"

    @property
    def attrs(self):
        return {k: (v.decode() if isinstance(v, bytes) else v) for k, v in self.f.attrs.items()}

    @property
    def complete(self):
        return bool(self.f.attrs.get("complete", 0))

    @property
    def n(self):
        """Frames stored."""
        return int(self.f["frames"].attrs["frames_done"])

    @property
    def time(self):
        return self.f["frames/time"][: self.n]

    @property
    def index(self):
        return self.f["frames/index"][: self.n]

    @property
    def files(self):
        if "frames/file" not in self.f:
            return None
        return [x.decode() if isinstance(x, bytes) else x for x in self.f["frames/file"][: self.n]]

    @property
    def description(self):
        v = self.f["run/description"][()]
        return v.decode() if isinstance(v, bytes) else v

    @property
    def series(self):
        """Per-frame measures (tp0, n1, w2_1, ...) as {name: float64 array}."""
        return {k: v[: self.n] for k, v in self.f["series"].items()} if "series" in self.f else {}

    @property
    def signals(self):
        return {k: v[:] for k, v in self.f["signals"].items()} if "signals" in self.f else {}

    @property
    def dims(self):
        return tuple(sorted(int(k[3:]) for k in self.f["diagrams"].keys())) if "diagrams" in self.f else ()

    def diagram(self, frame, dims=None):
        """The Diagram of stored frame `frame` (0 .. n-1), the dims given or all stored."""
        if not 0 <= frame < self.n:
            raise IndexError(f"frame {frame} is not stored (0..{self.n - 1})")
        dims = self.dims if dims is None else tuple(dims)
        cols = {k: [] for k in ("dim", "birth", "death", "essential", "birth_cell", "death_cell")}
        for d in dims:
            g = self.f[f"diagrams/dim{d}"]
            lo, hi = g["offsets"][frame: frame + 2]
            cols["birth"].append(g["birth"][lo:hi])
            cols["death"].append(g["death"][lo:hi])
            cols["essential"].append(g["essential"][lo:hi].astype(bool))
            cols["birth_cell"].append(g["birth_cell"][lo:hi])
            cols["death_cell"].append(g["death_cell"][lo:hi])
            cols["dim"].append(np.full(hi - lo, d, np.int32))
        out = {k: (np.concatenate(v) if v else np.empty(0)) for k, v in cols.items()}
        floor = float(self.f["run"].attrs.get("floor", 0.0)) if "run" in self.f else 0.0
        ess = out["essential"]
        if ess.any():
            floor = float(out["death"][ess][0])
        out["floor"] = floor
        w, h = self.f["frames"].attrs.get("width"), self.f["frames"].attrs.get("height")
        out["shape"] = (int(h), int(w)) if w is not None and h is not None and int(w) > 0 else None
        return Diagram(out, dims)

    def diagrams(self, dims=None):
        """Iterate over the stored frames' Diagrams."""
        for k in range(self.n):
            yield self.diagram(k, dims)

    def heatmap(self, dim):
        """The pairwise W_q matrix over the heat-map window (attrs: first, count, q)."""
        ds = self.f[f"distances/heatmap_dim{dim}"]
        return ds[:]

    def correlation(self, x, y):
        """The stored lag correlation of series x with signal/series y."""
        g = self.f[f"correlation/{x}__{y}"]
        d = {k: v[:] for k, v in g.items()}
        d.update({k: (v.decode() if isinstance(v, bytes) else v) for k, v in g.attrs.items()})
        return SimpleNamespace(**d)

    @property
    def correlations(self):
        return sorted(self.f["correlation"].keys()) if "correlation" in self.f else []

    @property
    def events(self):
        """Slip events (start, end, peak, start_time, duration, size, peak_velocity, truncated)."""
        if "events" not in self.f:
            return None
        g = self.f["events"]
        d = {k: v[:] for k, v in g.items() if not hasattr(v, "keys")}
        d.update(dict(g.attrs.items()))
        return SimpleNamespace(**d)


def open_store(path):
    """Open a run's HDF5 store (written by run(), `forcescape run` or `forcescape demo`)."""
    return Store(path)


def run(description=None, text=None, base_dir=".", threads=0, restart=False, progress=None,
        dry_run=False):
    """Run a whole analysis from a run description (docs/run-description.md): a TOML file
    (description=PATH) or its text (text=..., paths relative to base_dir). Resumes an
    unfinished run of the same description; restart=True starts afresh. Ctrl-C stops after
    the chunk in flight (what is stored is kept; run again to resume) and raises
    KeyboardInterrupt.

    Returns the open Store (its .summary: frames computed/resumed, seconds, stage times);
    dry_run=True returns the plan as text."""
    if (description is None) == (text is None):
        raise ValueError("give a description file (description=) or its text (text=)")
    if description is not None:
        check_readable(description)
    prog = sys.stderr.isatty() if progress is None else bool(progress)
    summary = _core.run(os.fspath(description) if text is None else text, text is not None,
                        os.fspath(base_dir), int(threads), bool(restart), prog, bool(dry_run))
    if dry_run:
        return summary["plan"]
    store = Store(summary["store"])
    store.summary = SimpleNamespace(**summary)
    return store
