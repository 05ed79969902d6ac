"""Persistence diagrams of images, volumes and contact networks, and distances between them."""
import math

import numpy as np

from . import _core

__all__ = ["Diagram", "cubical_persistence", "flag_persistence", "wasserstein", "bottleneck",
           "distance_series", "distance_matrix"]


class Diagram:
    """A persistence diagram: one row per topological feature (a cluster of bright pixels or
    strong contacts for dim 0, a loop around a darker hole or a weaker cycle for dim 1, a
    cavity for dim 2), as numpy arrays of equal length, in canonical order (dim ascending,
    birth descending, death descending).

    Attributes
    ----------
    dim : int32 array           homology dimension of each feature
    birth, death : float64      the level where it appears and where it merges/fills in.
                                Superlevel (the default): birth >= death; the lifespan
                                birth - death is how prominent the feature is.
    essential : bool array      alive at the floor (never dies): death == floor
    birth_cell, death_cell : int64
        images: the C-order linear index of the pixel whose value is the birth (death);
        ``np.unravel_index(d.birth_cell, d.shape)`` gives (row, column). Graphs: the index
        of the contact (row of u, v, weight) whose weight it is. -1 for none.
    floor : float               the level the filtration stops at
    shape : tuple or None       the image's shape (None for graphs)
    superlevel : bool           False for sublevel diagrams (birth <= death)
    dims : tuple                the dimensions that were computed
    """

    __slots__ = ("dim", "birth", "death", "essential", "birth_cell", "death_cell", "floor",
                 "shape", "superlevel", "cell_kind", "dims", "copied", "compute_interval")

    def __init__(self, columns, dims, copied=False, compute_interval=(float("nan"), float("nan"))):
        self.dim = columns["dim"]
        self.birth = columns["birth"]
        self.death = columns["death"]
        self.essential = columns["essential"]
        self.birth_cell = columns["birth_cell"]
        self.death_cell = columns["death_cell"]
        self.floor = float(columns["floor"])
        shape = columns.get("shape")
        self.shape = None if shape is None else tuple(shape)
        self.superlevel = bool(columns.get("superlevel", True))
        self.cell_kind = columns.get("cell_kind", "none")
        self.dims = tuple(sorted(set(int(d) for d in dims)))
        #: True when the input had to be copied (strided layout, sublevel, bool) before the engine read it
        self.copied = bool(copied)
        #: (start, end) of the C++ engine's computation, on time.monotonic()'s clock
        self.compute_interval = tuple(compute_interval)

    @property
    def compute_seconds(self):
        """Seconds spent in the C++ engine alone (without the conversions and Python)."""
        return self.compute_interval[1] - self.compute_interval[0]

    # ---- basic access -------------------------------------------------------------------
    def __len__(self):
        return int(self.birth.shape[0])

    def __repr__(self):
        counts = ", ".join(f"dim {d}: {self.count(d)}" for d in self.dims)
        kind = "superlevel" if self.superlevel else "sublevel"
        return f"<forcescape.Diagram {kind}, floor {self.floor:g}, {len(self)} points ({counts})>"

    def _mask(self, dim):
        self._check_dim(dim)
        return self.dim == dim

    def _check_dim(self, dim):
        if int(dim) != dim or dim < 0:
            raise ValueError(f"dim must be a non-negative integer, got {dim!r}")
        if dim not in self.dims:
            raise ValueError(f"dim {dim} was not computed (this diagram has dims {self.dims}); "
                             f"pass dims=({', '.join(str(d) for d in sorted(set(self.dims) | {dim}))}) "
                             "when computing it")

    def count(self, dim):
        """Number of features of dimension ``dim``."""
        return int(np.count_nonzero(self._mask(dim)))

    @property
    def lifespan(self):
        """birth - death of every point (>= 0 for superlevel diagrams)."""
        return self.birth - self.death

    def in_dim(self, dim):
        """The (n, 2) array [[birth, death], ...] of the dim-``dim`` features (essential ones
        have death = floor)."""
        m = self._mask(dim)
        return np.column_stack((self.birth[m], self.death[m]))

    def total_persistence(self, dim):
        """Total persistence TP_dim: the sum of the lifespans of the dim-``dim`` features,
        essential ones included (exact sum, rounded once)."""
        m = self._mask(dim)
        return _core.exact_lifespan_sum(self.birth[m], self.death[m])

    def betti(self, theta, dim=None):
        """Betti number(s) at level ``theta``: the features alive in the superlevel set
        {value >= theta}, i.e. death < theta <= birth (sublevel: birth <= theta < death).
        dim=None gives a tuple over the computed dims 0..max; theta may be an array."""
        theta_arr = np.asarray(theta, dtype=np.float64)
        if np.isnan(theta_arr).any():
            raise ValueError("theta is NaN")
        dims = self.dims if dim is None else (dim,)
        out = []
        for d in dims:
            m = self._mask(d)
            b, de = self.birth[m], self.death[m]
            t = theta_arr[..., None]
            if self.superlevel:
                alive = (de < t) & (t <= b)
            else:
                alive = (b <= t) & (t < de) | ((b <= t) & self.essential[m])
            c = alive.sum(axis=-1)
            out.append(int(c) if c.ndim == 0 else c)
        return out[0] if dim is not None else tuple(out)

    def birth_index(self):
        """Where each feature is born, as a tuple of index arrays (rows, columns[, ...]),
        ready for ``image[d.birth_index()]``; images only, every point has a birth pixel."""
        if self.shape is None:
            raise ValueError("birth_index: this diagram is of a graph; birth_cell is the contact index")
        return np.unravel_index(self.birth_cell, self.shape)

    def death_index(self, fill=0):
        """Where each feature dies (index arrays as birth_index; essential features have no
        death pixel and get index ``fill``)."""
        if self.shape is None:
            raise ValueError("death_index: this diagram is of a graph; death_cell is the contact index")
        return np.unravel_index(np.where(self.death_cell < 0, fill, self.death_cell), self.shape)

    # ---- GUDHI's formats ----------------------------------------------------------------
    def _gudhi_pairs(self, dim=None):
        """(dims, births, deaths) in GUDHI's sublevel convention: a superlevel diagram of f is
        GUDHI's diagram of -f (values negated), essential features die at +inf."""
        m = np.ones(len(self), bool) if dim is None else self._mask(dim)
        if self.superlevel:
            b, d = -self.birth[m], -self.death[m]
        else:
            b, d = self.birth[m].copy(), self.death[m].copy()
        b = b + 0.0  # -0.0 -> 0.0
        d = d + 0.0
        d[self.essential[m]] = np.inf
        return self.dim[m], b, d

    def persistence(self):
        """The diagram in the format of ``gudhi.CubicalComplex.persistence()`` /
        ``SimplexTree.persistence()``: a list of (dim, (birth, death)) with essential
        features dying at inf, ordered as GUDHI orders it (dim descending, then lifespan
        descending). A superlevel diagram of ``a`` equals GUDHI's output for
        ``gudhi.CubicalComplex(top_dimensional_cells=-a)`` as a multiset (values negated);
        a sublevel one (superlevel=False) equals it for ``top_dimensional_cells=a``. Exact
        when the floor is at or below the data's minimum (the default for unsigned images)."""
        dims, b, d = self._gudhi_pairs()
        order = np.lexsort((-(d - b), -dims))
        return [(int(dims[i]), (float(b[i]), float(d[i]))) for i in order]

    def persistence_intervals_in_dimension(self, dim):
        """GUDHI's ``persistence_intervals_in_dimension(dim)``: an (n, 2) array of
        [birth, death] in GUDHI's convention (see persistence())."""
        _, b, d = self._gudhi_pairs(dim)
        return np.column_stack((b, d)) if len(b) else np.empty((0, 2))

    def betti_numbers(self):
        """GUDHI's ``betti_numbers()``: the number of essential features per dimension."""
        return [int(np.count_nonzero(self.essential & (self.dim == d))) for d in range(max(self.dims) + 1)]

    # ---- plain data -----------------------------------------------------------------------
    def columns(self):
        """The columns as a dict of numpy arrays (what distance_series/matrix hand to C++)."""
        return {"dim": self.dim, "birth": self.birth, "death": self.death,
                "essential": self.essential, "birth_cell": self.birth_cell,
                "death_cell": self.death_cell, "floor": self.floor}


def _dims_arg(dims, name="dims"):
    if isinstance(dims, (int, np.integer)):
        dims = (int(dims),)
    try:
        out = [int(d) for d in dims]
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a sequence of homology dimensions such as (0, 1), got {dims!r}")
    if any(o != d for o, d in zip(out, dims)):
        raise ValueError(f"{name} must hold integers, got {dims!r}")
    return out


def _nonfinite_message(array):
    bad = ~np.isfinite(array)
    idx = tuple(int(i) for i in np.argwhere(bad)[0])
    v = array[idx]
    what = "NaN" if np.isnan(v) else str(float(v))
    return (f"{what} at index {idx} ({int(bad.sum())} non-finite values in all): a filtration needs "
            "finite values; replace them first (e.g. np.nan_to_num(a, nan=0.0) to make them dark)")


def cubical_persistence(array, dims=(0, 1), superlevel=True, connectivity=None, floor=None,
                        threads=None, copy=True):
    """Cubical persistence of a 2D image or 3D volume (the brightness field of a photoelastic
    frame, a stress field, a voxel grid).

    Superlevel (default): the filtration lowers a level from the brightest value to ``floor``;
    a dim-0 feature is a bright cluster (born at its brightest pixel, dying where it merges
    into a brighter one), a dim-1 feature a loop of bright pixels around a darker hole.

    Parameters
    ----------
    array : 2D or 3D numpy array of uint8, uint16, float32 or float64 (bool is read as 0/1).
        C- or F-ordered arrays, transposes and flips are read in place (no copy); other
        strided views are copied once (``copy=False`` refuses them instead).
    dims : homology dimensions to compute, e.g. (0,), (0, 1), (0, 1, 2) for a volume.
    superlevel : False for sublevel persistence (dark pixels first, GUDHI's convention).
    connectivity : 8 or 4 in 2D, 26 or 6 in 3D. 8/26 (default): pixels are top cells, bright
        regions touching at a corner are one cluster (GUDHI's top_dimensional_cells).
        4/6: pixels are vertices.
    floor : values below it never enter; features alive at it are essential with death =
        floor. Default 0 (superlevel; every pixel of an unsigned image enters). Sublevel: the
        ceiling, default the array's maximum.
    threads : engine threads for this one array; None = one per pass (dims 0 and 1 side by
        side). Results are identical for any value. The GIL is released while it computes,
        so Python threads on different frames run in parallel (then use threads=1).
    copy : False raises ValueError instead of copying the array.

    Returns a Diagram. Raises ValueError on NaN/inf values, 1-D/4-D arrays, axes under 2
    pixels, an unknown dtype or option; MemoryError when the complex does not fit.
    """
    if not isinstance(array, np.ndarray):
        array = np.asarray(array)
    if connectivity is None:
        connectivity = 26 if array.ndim == 3 else 8
    if isinstance(connectivity, bool) or not isinstance(connectivity, (int, np.integer)):
        raise ValueError(f"connectivity must be 4 or 8 (2D), 6 or 26 (3D), got {connectivity!r}")
    if threads is not None and (isinstance(threads, bool) or not isinstance(threads, (int, np.integer))):
        raise ValueError(f"threads must be a positive integer or None, got {threads!r}")
    if floor is not None:
        try:
            floor = float(floor)
        except (TypeError, ValueError):
            raise ValueError(f"floor must be a number, got {floor!r}")
    d = _dims_arg(dims)
    try:
        cols, copied, interval = _core.cubical(array, d, bool(superlevel), int(connectivity), floor,
                                              threads, bool(copy))
    except ValueError as e:
        if "non-finite value" in str(e):
            raise ValueError(_nonfinite_message(array)) from None
        raise
    return Diagram(cols, d, copied, interval)


def flag_persistence(u, v, weight, dims=(0, 1), floor=0.0):
    """Persistence of the flag (clique) complex of a weighted contact network, superlevel:
    strong contacts enter first. A particle enters at its strongest contact, a contact at its
    weight, a triangle / tetrahedron of mutually touching particles at its weakest contact.
    dim 0: force-chain clusters; dim 1: cycles of strong contacts not filled by triangles;
    dim 2 (optional): cavities.

    u, v : integer arrays of particle ids (any non-negative ids), one entry per contact.
    weight : the contact's weight (e.g. normal force), >= 0 and finite.
    dims : up to (0, 1, 2).  floor : contacts lighter than it never enter.

    birth_cell / death_cell index the contacts (rows of u, v, weight). Raises ValueError on
    arrays of unequal length, negative/NaN weights, negative ids, self-contacts, duplicates.
    """
    d = _dims_arg(dims)
    try:
        floor = float(floor)
    except (TypeError, ValueError):
        raise ValueError(f"floor must be a number, got {floor!r}")
    u, v, weight = np.asarray(u), np.asarray(v), np.asarray(weight)
    if weight.dtype.kind not in "fiub":
        raise ValueError(f"weight must be numeric, got {weight.dtype}")
    cols, copied, interval = _core.flag(u, v, weight, d, floor)
    return Diagram(cols, d, copied, interval)


def _points(x, dim, name):
    """(births, deaths, essential) of a Diagram's dimension or of an (n, 2) array."""
    if isinstance(x, Diagram):
        if dim is None:
            if len(x.dims) != 1:
                raise ValueError(f"{name} has dims {x.dims}: say which one with dim=")
            dim = x.dims[0]
        m = x._mask(dim)
        b, d, e = x.birth[m], x.death[m], x.essential[m]
        if not x.superlevel:
            b, d = d, b
        return b, d, e
    a = np.asarray(x, dtype=np.float64)
    if a.size == 0:
        return np.empty(0), np.empty(0), None
    if a.ndim != 2 or a.shape[1] != 2:
        raise ValueError(f"{name} must be a Diagram or an (n, 2) array of (birth, death), got shape {a.shape}")
    if np.isnan(a).any():
        raise ValueError(f"{name} holds NaN")
    if np.isinf(a).any():
        raise ValueError(f"{name} holds an infinite value (an essential class in GUDHI's format): "
                         "replace inf by the floor, or use Diagram objects")
    b, d = a[:, 0], a[:, 1]
    if (b < d).any():
        if (b > d).any():
            raise ValueError(f"{name} mixes points with birth > death and birth < death")
        b, d = d, b  # sublevel / GUDHI format: the distance is the same with the columns swapped
    return b, d, None


def wasserstein(a, b, q=2, dim=None, rel_error=0.0, essentials_separately=False, bounds=False):
    """Wasserstein distance W_q between two diagrams (Diagram objects, or (n, 2) arrays of
    (birth, death) in either orientation), L-infinity ground metric, unmatched points going
    to the diagonal (GUDHI/POT/Hera's convention). q = inf is the bottleneck distance.

    dim : the homology dimension compared (required when the Diagrams hold several).
    rel_error : 0 = exact; e > 0 returns a value within a factor (1 + e) of the optimum.
    bounds : also return the certified (lower, upper) bracket: (value, lower, upper).
    """
    try:
        q = float(q)
        rel_error = float(rel_error)
    except (TypeError, ValueError):
        raise ValueError(f"q and rel_error must be numbers, got q={q!r}, rel_error={rel_error!r}")
    ab, ad, ae = _points(a, dim, "a")
    bb, bd, be = _points(b, dim, "b")
    value, lo, hi = _core.wasserstein_points(ab, ad, ae, bb, bd, be, q, rel_error,
                                             bool(essentials_separately))
    return (value, lo, hi) if bounds else value


def bottleneck(a, b, dim=None, rel_error=0.0, bounds=False):
    """Bottleneck distance (W_inf): the largest displacement of the best matching."""
    return wasserstein(a, b, math.inf, dim, rel_error, False, bounds)


def _diagram_list(frames, name="frames"):
    frames = list(frames)
    for i, f in enumerate(frames):
        if not isinstance(f, Diagram):
            raise ValueError(f"{name}[{i}] is not a Diagram")
    return [f.columns() for f in frames]


def distance_series(frames, dim=0, stride=1, q=2, rel_error=0.0, essentials_separately=False,
                    particles=None):
    """W_q between frame t and frame t + stride for every t (length n - stride): how much the
    force network's topology changes from frame to frame. particles: one count per frame,
    divides each distance by the pair's mean count."""
    return _core.distance_series(_diagram_list(frames), int(dim), int(stride), float(q),
                                 float(rel_error), bool(essentials_separately), particles)


def distance_matrix(frames, dim=0, q=2, rel_error=0.0, essentials_separately=False, threads=0):
    """Symmetric n x n matrix of W_q between every pair of frames (the heat map); zero
    diagonal, each pair computed once, the same values at any thread count
    (threads=0: one per core)."""
    if int(threads) < 0:
        raise ValueError("threads must be >= 0")
    return _core.distance_matrix(_diagram_list(frames), int(dim), float(q), float(rel_error),
                                 bool(essentials_separately), int(threads))
