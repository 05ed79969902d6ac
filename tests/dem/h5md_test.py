"""The H5MD reader (docs/dem.md, "H5MD") on files written here to the H5MD 1.1
specification with h5py, against the dump reader on the same frames written as a
LAMMPS dump pair: `measures`, `series dem --w2` and `diagram dem` must print the same
bytes from both. The H5MD side is written the hard way: particle rows shuffled per
frame, a varying number of particles (rows with id -1), contact pairs as particle rows
padded with -1, step as a scalar increment with an offset, species/radius fixed in time.
Then damaged files and missing or malformed groups: exit 1 and one line naming the file
and the HDF5 object.
usage: h5md_test.py FORCESCAPE WORK_DIR   (h5py missing: exit 77, a failure with
FORCESCAPE_REQUIRE_ORACLES=1)"""
import os
import shutil
import subprocess
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from require import missing_oracle  # noqa: E402

try:
    import h5py
    import numpy as np
except ImportError as e:  # pragma: no cover
    missing_oracle("python3-h5py / python3-numpy (%s)" % e)

exe, work = sys.argv[1:3]
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
failures = []


def check(cond, what):
    if not cond:
        failures.append(what)
        print("FAIL:", what)


def run(args):
    return subprocess.run([exe] + args, capture_output=True, text=True)


# ---------------------------------------------------------------- the frames
def make_frames(dim, seed, nframes=4):
    """Particles on a jittered lattice, contacts between overlapping neighbours, forces
    as vectors along/across the centre line; a few particles absent in some frames."""
    rng = np.random.default_rng(seed)
    side = 6
    L = np.array([side * 1.0] * dim)
    frames = []
    for f in range(nframes):
        pts = []
        for idx in np.ndindex(*([side] * dim)):
            pts.append((np.array(idx, float) + 0.5) + rng.normal(0, 0.05, dim))
        pts = np.array(pts)
        n = len(pts)
        ids = np.arange(1, n + 1)
        keep = np.ones(n, bool)
        if f % 2 == 1:
            keep[rng.choice(n, 3, replace=False)] = False  # a varying number of particles
        radius = 0.5 + 0.04 * (ids % 3)
        species = 1 + (ids % 2)
        vel = rng.normal(0, 1, (n, dim))
        mass = 1.0 + 0.1 * (ids % 4)
        contacts = []
        for a in range(n):
            for b in range(a + 1, n):
                if not (keep[a] and keep[b]):
                    continue
                d = pts[a] - pts[b]
                d[0] -= L[0] * np.round(d[0] / L[0])  # periodic in x
                r = np.linalg.norm(d)
                if r < radius[a] + radius[b]:
                    u = d / r
                    fn = u * rng.uniform(0.5, 3.0) * (1 if rng.uniform() < 0.9 else -1)
                    t = np.zeros(dim)
                    t[0], t[1] = -u[1], u[0]
                    ft = t * rng.uniform(-0.5, 0.5)
                    if rng.uniform() < 0.5:  # listed from either side
                        contacts.append((ids[b], ids[a], -fn, -ft))
                    else:
                        contacts.append((ids[a], ids[b], fn, ft))
        frames.append(dict(step=100 + 50 * f, L=L, ids=ids, keep=keep, pts=pts, radius=radius,
                           species=species, vel=vel, mass=mass, contacts=contacts))
    return frames


def write_dumps(frames, dim, atoms, local):
    with open(atoms, "w") as fa, open(local, "w") as fc:
        for fr in frames:
            L = fr["L"]
            bounds = ["pp", "ff", "ff"]
            n = int(fr["keep"].sum())
            fa.write("ITEM: TIMESTEP\n%d\nITEM: NUMBER OF ATOMS\n%d\n" % (fr["step"], n))
            fa.write("ITEM: BOX BOUNDS %s\n" % " ".join(bounds))
            for k in range(3):
                fa.write("%r %r\n" % (0.0, float(L[k]) if k < dim else 0.0))
            fa.write("ITEM: ATOMS id type x y z radius vx vy vz mass\n")
            for k in range(len(fr["ids"])):
                if not fr["keep"][k]:
                    continue
                x = list(fr["pts"][k]) + [0.0] * (3 - dim)
                v = list(fr["vel"][k]) + [0.0] * (3 - dim)
                fa.write("%d %d %r %r %r %r %r %r %r %r\n" % (fr["ids"][k], fr["species"][k], *x,
                                                             fr["radius"][k], *v, fr["mass"][k]))
            fc.write("ITEM: TIMESTEP\n%d\nITEM: NUMBER OF ENTRIES\n%d\n" % (fr["step"], len(fr["contacts"])))
            fc.write("ITEM: BOX BOUNDS %s\n" % " ".join(bounds))
            for k in range(3):
                fc.write("%r %r\n" % (0.0, float(L[k]) if k < dim else 0.0))
            fc.write("ITEM: ENTRIES id1 id2 fnx fny fnz ftx fty ftz\n")
            for a, b, fn, ft in fr["contacts"]:
                fn3 = list(fn) + [0.0] * (3 - dim)
                ft3 = list(ft) + [0.0] * (3 - dim)
                fc.write("%d %d %r %r %r %r %r %r\n" % (a, b, *fn3, *ft3))


def write_h5md(frames, dim, path, seed, mutate=None):
    """H5MD 1.1: /h5md, /particles/grains/{box, position, id, species, radius, velocity,
    mass}, /connectivity/contacts (pairs of rows), /observables/contacts/{fn, ft}."""
    rng = np.random.default_rng(seed)
    n = len(frames[0]["ids"])
    N = n + 2  # two spare rows: the fill value -1 in id
    M = max(len(fr["contacts"]) for fr in frames) + 3
    T = len(frames)
    pos = np.zeros((T, N, dim))
    vel = np.zeros((T, N, dim))
    ids = -np.ones((T, N), np.int64)
    species = np.zeros((T, N), np.int32)
    radius = np.zeros((T, N))
    mass = np.zeros((T, N))
    pairs = -np.ones((T, M, 2), np.int64)
    fnv = np.zeros((T, M, dim))
    ftv = np.zeros((T, M, dim))
    for t, fr in enumerate(frames):
        order = rng.permutation(N)  # particle k -> row order[k]; rows of absent ones stay -1
        row_of = {}
        for k in range(n):
            if not fr["keep"][k]:
                continue
            r = order[k]
            row_of[fr["ids"][k]] = r
            pos[t, r] = fr["pts"][k]
            vel[t, r] = fr["vel"][k]
            ids[t, r] = fr["ids"][k]
            species[t, r] = fr["species"][k]
            radius[t, r] = fr["radius"][k]
            mass[t, r] = fr["mass"][k]
        corder = rng.permutation(M)
        for m, (a, b, fn, ft) in enumerate(fr["contacts"]):
            pairs[t, corder[m]] = (row_of[a], row_of[b])
            fnv[t, corder[m]] = fn
            ftv[t, corder[m]] = ft
    with h5py.File(path, "w") as h:
        g = h.create_group("h5md")
        g.attrs["version"] = np.array([1, 1], np.int32)
        g.create_group("author").attrs["name"] = "forcescape tests"
        c = g.create_group("creator")
        c.attrs["name"], c.attrs["version"] = "h5md_test.py", "1"
        p = h.create_group("particles/grains")
        box = p.create_group("box")
        box.attrs["dimension"] = np.int32(dim)
        box.attrs["boundary"] = ["periodic"] + ["none"] * (dim - 1)  # variable-length strings
        box.create_dataset("edges", data=frames[0]["L"])

        def timed(parent, name, value, scalar_step=True):
            e = parent.create_group(name)
            if scalar_step:  # H5MD 1.1 fixed sampling: increment + offset
                s = e.create_dataset("step", data=np.int64(50))
                s.attrs["offset"] = np.int64(100)
                tt = e.create_dataset("time", data=0.5)
                tt.attrs["offset"] = 1.0
            else:
                e.create_dataset("step", data=np.array([fr["step"] for fr in frames], np.int64))
                e.create_dataset("time", data=np.array([fr["step"] * 0.01 for fr in frames]))
            e.create_dataset("value", data=value)
            return e

        timed(p, "position", pos)
        timed(p, "velocity", vel, scalar_step=False)
        timed(p, "id", ids, scalar_step=False)
        timed(p, "species", species)
        timed(p, "radius", radius)
        timed(p, "mass", mass)
        conn = timed(h.require_group("connectivity"), "contacts", pairs, scalar_step=False)
        conn.attrs["particles_group"] = p.ref
        obs = h.create_group("observables/contacts")
        timed(obs, "fn", fnv)
        timed(obs, "ft", ftv, scalar_step=False)
        if mutate:
            mutate(h)


# ------------------------------------------------ the same bytes as the dump reader
for dim in (2, 3):
    frames = make_frames(dim, seed=dim)
    d = os.path.join(work, "d%d" % dim)
    os.makedirs(d)
    atoms, local, h5 = (os.path.join(d, n) for n in ("a.dump", "c.dump", "run.h5"))
    write_dumps(frames, dim, atoms, local)
    write_h5md(frames, dim, h5, seed=10 + dim)
    cmap = "id1=id1,id2=id2,fnx=fnx,fny=fny,ftx=ftx,fty=fty" + (",fnz=fnz,ftz=ftz" if dim == 3 else "")
    ncont = [len(fr["contacts"]) for fr in frames]
    check(min(ncont) > 10, "dim %d: the frames have contacts (%s)" % (dim, ncont))
    cases = [
        ("measures", ["measures", "dem", "--atoms", atoms, "--contacts", local, "--columns", cmap, "--mu", "0.3"],
         ["measures", "h5md", "--h5md", h5, "--mu", "0.3"]),
        ("measures --columns", ["measures", "dem", "--atoms", atoms, "--contacts", local, "--columns", cmap],
         ["measures", "h5md", "--h5md", h5, "--h5md-group", "grains", "--h5md-contacts", "contacts",
          "--columns", cmap]),
        ("series dem", ["series", "dem", "--atoms", atoms, "--contacts", local, "--columns", cmap, "--w2",
                        "--dims", "0,1", "--out", "-"],
         ["series", "dem", "--h5md", h5, "--w2", "--dims", "0,1", "--out", "-"]),
        ("diagram dem", ["diagram", "dem", "--atoms", atoms, "--contacts", local, "--columns", cmap,
                         "--frame", "1", "--weight", "total"],
         ["diagram", "dem", "--h5md", h5, "--frame", "1", "--weight", "total"]),
        ("detected", ["measures", "dem", "--atoms", atoms, "--detect-contacts", "--kn", "100"],
         ["measures", "h5md", "--h5md", h5, "--detect-contacts", "--kn", "100"]),
    ]
    for name, ref_args, h5_args in cases:
        ref, got = run(ref_args), run(h5_args)
        check(ref.returncode == 0, "dim %d %s: the dump pair reads: %s" % (dim, name, ref.stderr))
        check(got.returncode == 0, "dim %d %s: the H5MD file reads: %s" % (dim, name, got.stderr))
        check(got.stdout == ref.stdout and len(ref.stdout) > 100,
              "dim %d %s: same bytes as from the dump pair (%d vs %d bytes)" % (dim, name, len(got.stdout),
                                                                               len(ref.stdout)))
        rows = ref.stdout.count("\n")
        print("dim %d %s: %d lines, identical" % (dim, name, rows) if got.stdout == ref.stdout else "")

# ------------------------------------------------------- bad files: one clear line
dim = 2
frames = make_frames(dim, seed=7, nframes=3)
bad_dir = os.path.join(work, "bad")
os.makedirs(bad_dir)
good = os.path.join(bad_dir, "good.h5")
write_h5md(frames, dim, good, seed=1)


def bad_case(name, mutate, must_contain, extra=()):
    path = os.path.join(bad_dir, name + ".h5")
    if callable(mutate):
        write_h5md(frames, dim, path, seed=1, mutate=mutate)
    else:
        with open(path, "wb") as f:
            f.write(mutate)
    r = run(["measures", "h5md", "--h5md", path] + list(extra))
    err = r.stderr.strip()
    check(r.returncode == 1, "%s: exit 1 (got %d)" % (name, r.returncode))
    check(len(err.splitlines()) == 1, "%s: one line on stderr, got %r" % (name, err))
    for s in [path] + must_contain:
        check(s in err, "%s: %r in %r" % (name, s, err))
    print("%s: %s" % (name, err))


def delete(p):
    return lambda h: h.__delitem__(p)


def replace(p, data):
    def f(h):
        del h[p]
        h[p] = data
    return f


good_bytes = open(good, "rb").read()
bad_case("text", b"ITEM: TIMESTEP\n0\n", ["not an HDF5 file"])
bad_case("truncated", good_bytes[: len(good_bytes) // 2], ["HDF5 file"])
bad_case("no_h5md", delete("h5md"), ["no /h5md group"])
bad_case("version2", lambda h: h["h5md"].attrs.__setitem__("version", np.array([2, 0])), ["/h5md: version 2.0"])
bad_case("no_box", delete("particles/grains/box"), ["/particles/grains: no box group"])
bad_case("no_edges", delete("particles/grains/box/edges"), ["/particles/grains/box: no edges"])
bad_case("boundary", lambda h: h["particles/grains/box"].attrs.__setitem__("boundary", ["periodic", "wrap"]),
         ["/particles/grains/box: boundary 'wrap'"])
bad_case("no_position", delete("particles/grains/position"), ["/particles/grains: no position element"])
bad_case("position_shape", replace("particles/grains/position/value", np.zeros((3, 38, 3))),
         ["/particles/grains/position/value: shape [3][38][3]", "box's dimension 2"])
bad_case("no_step", delete("particles/grains/position/step"),
         ["/particles/grains/position: time-dependent group without 'step'"])
bad_case("steps_down", replace("particles/grains/id/step", np.array([100, 300, 200], np.int64)),
         ["/particles/grains/id/step: step 200 (sample 2) after step 300"])
bad_case("id_shape", replace("particles/grains/id/value", -np.ones((3, 5), np.int64)),
         ["/particles/grains/id/value: shape [3][5]", "[38], N from position"])
bad_case("no_contacts", delete("connectivity/contacts"), ["no /connectivity/contacts", "--h5md-contacts"])
bad_case("pairs_float", replace("connectivity/contacts/value", np.zeros((3, 4, 2))),
         ["/connectivity/contacts/value: not an integer dataset"])


def pair_out_of_range(h):
    v = h["connectivity/contacts/value"][...]
    v[1, 0] = (0, 99)
    h["connectivity/contacts/value"][...] = v


bad_case("pair_range", pair_out_of_range, ["step 150: /connectivity/contacts/value: pair 0 names particle row 99"])


def pair_on_empty_row(h):
    v = h["connectivity/contacts/value"][...]
    ids = h["particles/grains/id/value"][1]
    empty = int(np.where(ids == -1)[0][0])
    v[1, 0] = (0, empty) if ids[0] != -1 else (empty, empty)
    h["connectivity/contacts/value"][...] = v


bad_case("pair_empty_row", pair_on_empty_row, ["step 150: /connectivity/contacts/value: pair 0", "(id -1)"])
bad_case("obs_rows", replace("observables/contacts/fn/value", np.zeros((3, 2, 2))),
         ["/observables/contacts/fn/value: shape [3][2][2]"])
bad_case("no_force", delete("observables/contacts/fn"), ["no contact force among the contact quantities (ftx, fty)"])
bad_case("two_groups", lambda h: h.copy("particles/grains", "particles/walls"),
         ["/particles has 2 groups (grains, walls)", "--h5md-group"])
bad_case("group_name", lambda h: None, ["no particles group /particles/sand"], extra=["--h5md-group", "sand"])


def huge_position(h):  # 16 GB declared in chunks never written: a file of a few KB
    del h["particles/grains/position/value"]
    h["particles/grains/position"].create_dataset("value", shape=(3, 10 ** 9, 2), chunks=(1, 4096, 2), dtype="f8")


bad_case("huge", huge_position, ["/particles/grains/position/value: shape [3][1000000000][2]",
                                 "above the memory budget"], extra=["--memory-budget", "1G"])


# Regression H1 (docs/fuzzing.md; fuzz/regressions/h5md/): an object header whose
# continuation message declares 0x40000000c8 bytes made libhdf5 1.10.8 ask malloc for
# 256 GB before reading them (its loads of continuation chunks are not checked against the
# file's end); the reader now checks every header's chunks against the file first.
h1 = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "fuzz", "regressions", "h5md",
                  "H1-hdf5-object-header-huge-malloc.h5")
bad_case("H1_hdf5_object_header_huge_malloc", open(h1, "rb").read(),
         ["/particles/all/box: damaged object header (a continuation chunk at byte 4696 declares "
          "274877907144 bytes, past the end of the file's 21336)"])


# Regressions H2-H11 (docs/fuzzing.md): a damaged number type (bit fields outside its
# bytes) made libhdf5's conversion to double read past its buffer (SIGBUS), in an
# attribute and in a dataset; a step of 1.8e20 was cast to an integer (undefined).
for name, must in [("H3-hdf5-conversion-damaged-attribute-number-type",
                    "/particles/all/box: attribute 'dimension': a damaged number type"),
                   ("H3-hdf5-conversion-damaged-dataset-number-type", "/particles/all/box/edges: not a numeric dataset"),
                   ("H3-oom-damaged-dataset-number-type", "/particles/all/box/edges: not a numeric dataset"),
                   # (H4's step type is damaged too: the type check refuses it before the cast)
                   ("H4-step-1.8e20-float-cast-overflow", "/particles/all/id/step: a damaged number type"),
                   ("H3-oom-damaged-step-number-type", "/connectivity/contacts/step: a damaged number type"),
                   # H5: an attribute message whose name/type/space run past it (libhdf5 read past its buffer)
                   ("H5-hdf5-attribute-message-sizes-overflow",
                    "/h5md: damaged object header (an attribute message of 64 bytes declares a name, type and space of 1301)"),
                   # H11: the root group's local heap declaring 8.5e18 bytes (libhdf5
                   # allocated it at the first link lookup, before any header was checked)
                   ("H11-hdf5-root-local-heap-huge-malloc",
                    "/: damaged object header (its group's local heap at byte 46661632 declares "
                    "8502796096475496536 bytes, past the end of the file's 20048)"),
                   # H10: a group's B-tree node whose child is the undefined address
                   # (libhdf5 loaded the symbol node from it, under H5Gget_info)
                   ("H10-hdf5-group-btree-undefined-child-segv",
                    "/particles: damaged object header (its group's symbol node at byte 18446744073709551615 is damaged)"),
                   # H9: a group's symbol table pointing past the file (the undefined
                   # address): libhdf5 loaded its heap from there and copied to address 0
                   ("H9-hdf5-symbol-table-undefined-heap-segv",
                    "/particles/all/position: damaged object header (its group's symbol table points to byte "
                    "18446462598732850608, past the end of the file's 20048)"),
                   # H8: an attribute whose dataspace declares more values than its
                   # message holds (libhdf5 copied them from past the message's buffer)
                   ("H8-hdf5-attribute-values-past-message",
                    "/h5md: damaged object header (an attribute message of 64 bytes declares 8 values of 4 bytes, "
                    "which it cannot hold)"),
                   # H6: a group's local heap declaring 1 TB (libhdf5 allocated it)
                   ("H6-hdf5-local-heap-huge-malloc", "/particles/all/position: damaged object header (its group's local heap"),
                   # H2: libhdf5 trusted the global heap under the vlen 'boundary' strings
                   # (an out-of-bounds copy; a hang on a zero-size heap object)
                   # (its box group's symbol node is damaged too, and refused first since H10)
                   ("H2-hdf5-global-heap-vlen-string-memcpy-overlap",
                    "/particles/all/box: damaged object header (its group's symbol node at byte 9264 is damaged)"),
                   ("H2-hdf5-global-heap-vlen-string-timeout",
                    "/particles/all/box: attribute 'boundary': a global heap object runs past its collection"),
                   # H12: the vlen 'boundary' strings' base type declaring characters of
                   # 0xE3000201 bytes (libhdf5's conversion asked malloc for 30.5 GB)
                   ("H12-hdf5-vlen-string-base-size-huge-malloc",
                    "/particles/all/box: attribute 'boundary': a variable-length string whose characters are not 1 byte each"),
                   # H7: a contiguous dataset storing less than its dataspace declares
                   # (libhdf5's contiguous read went to address 0)
                   ("H7-hdf5-contiguous-read-segv",
                    "/particles/all/radius: declares 6 values of 8 bytes but stores 0 bytes")]:
    reg = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "fuzz", "regressions", "h5md", name + ".h5")
    bad_case(name.replace("-", "_").replace(".", "_"), open(reg, "rb").read(), [must])


# The attribute parser (dem/plugin/h5md_plugin.cpp, parse_attribute) reads a message as
# libhdf5 1.10.8 decodes it: a dataspace's dims where its rank puts them, whatever size the
# message declares for the space. /h5md's version attribute (a version 1 message, as h5py
# writes it) with its space's declared size cut to 8 bytes, so that the values' offset
# moves onto the dims, and its one dimension 2 -> 16: libhdf5 would copy 64 bytes of values
# from a place in the message that holds fewer. (H8's first check skipped such a space:
# its dims did not lie inside its declared size; the reader then failed later, on the
# values libhdf5 had copied.)
def space_dims_past_declared_size(data):
    le = lambda at, n: int.from_bytes(data[at:at + n], "little")
    pad = lambda n: (n + 7) // 8 * 8
    at = data.find(b"version\x00")
    while at >= 0:
        m = at - 8  # a version 1 message: 8 bytes of header, then the name
        type_at = m + 8 + pad(8)
        if data[m] == 1 and le(m + 2, 2) == 8 and data[type_at] & 0x0F == 0:  # the integer one: /h5md's
            break
        at = data.find(b"version\x00", at + 1)
    check(at >= 0, "space_dims_past_declared_size: /h5md's version attribute found as a version 1 message")
    if at < 0:
        return None, ""
    size = le(m - 8 + 2, 2)  # the message's size, in its (version 1) object header
    space_at = type_at + pad(le(m + 4, 2))
    check(data[space_at] == 1 and data[space_at + 1] == 1, "space_dims_past_declared_size: a version 1 space of rank 1")
    out = bytearray(data)
    out[m + 6:m + 8] = (8).to_bytes(2, "little")                   # the space's size: 8 bytes, no dims
    out[space_at + 8:space_at + 16] = (16).to_bytes(8, "little")   # 2 -> 16 values
    values_at = space_at + 8 - m
    elem = le(type_at + 4, 4)
    check(16 * elem > size - values_at, "space_dims_past_declared_size: the message cannot hold 16 values")
    return bytes(out), ("/h5md: damaged object header (an attribute message of %d bytes declares 16 values of %d "
                        "bytes, which it cannot hold)" % (size, elem))


shrunk, must = space_dims_past_declared_size(good_bytes)
if shrunk:
    bad_case("H8_space_dims_past_declared_size", shrunk, [must])


def step_missing(h):  # the contacts lack the last frame's step
    del h["observables/contacts/ft/step"]
    h["observables/contacts/ft/step"] = np.array([100, 150, 210], np.int64)


bad_case("unmatched", step_missing, ["step 200: /observables/contacts/ft has no sample at this step",
                                     "--skip-unmatched"])
r = run(["measures", "h5md", "--h5md", os.path.join(bad_dir, "unmatched.h5"), "--skip-unmatched"])
check(r.returncode == 0 and r.stdout.count("\n") == 3,
      "unmatched --skip-unmatched: header + 2 frames (%d, %r)" % (r.returncode, r.stderr))

# Usage errors: options of the other kind.
for args, msg in [(["series", "dem", "--h5md", good, "--atoms", "a.dump", "--out", "-"], "drop --atoms"),
                  (["diagram", "dem", "--atoms", "a", "--contacts", "c", "--columns", "id1=1,id2=2,fn=3",
                    "--frame", "0", "--h5md-group", "g"], "--h5md-group applies to an H5MD file"),
                  (["measures", "h5md", "--h5md", good, "--detect-contacts", "--h5md-contacts", "c"],
                   "drop --h5md-contacts")]:
    r = run(args)
    check(r.returncode == 2 and msg in r.stderr and len(r.stderr.strip().splitlines()) == 1,
          "%s: usage error %r (%d, %r)" % (" ".join(args[:2]), msg, r.returncode, r.stderr))

# ------------------------------------------ run descriptions: [dem] format = "h5md"
d = os.path.join(work, "d2")
common = """[compute]
dims = [0, 1]
measures = ["tp", "count"]
classical = true
dynamic = true
w2 = [0, 1]
"""
runs = {
    "dump": '[run]\nname = "r"\nstore = "dump.store"\n[dem]\natoms = "a.dump"\ncontacts = "c.dump"\n'
            'columns = "id1=id1,id2=id2,fnx=fnx,fny=fny,ftx=ftx,fty=fty"\nmu = 0.3\n' + common,
    "h5md": '[run]\nname = "r"\nstore = "h5md.store"\n[dem]\nformat = "h5md"\nfile = "run.h5"\n'
            'h5md_group = "grains"\nmu = 0.3\n' + common,
}
exports = {}
for name, text in runs.items():
    desc = os.path.join(d, name + ".toml")
    open(desc, "w").write(text)
    r = run(["run", desc])
    check(r.returncode == 0, "run %s: exit 0 (%s)" % (name, r.stderr.strip()[-300:]))
    out = os.path.join(d, "export_" + name)
    r = run(["export", os.path.join(d, name + ".store"), "--out", out])
    check(r.returncode == 0, "export %s: exit 0 (%s)" % (name, r.stderr.strip()))
    exports[name] = {f: open(os.path.join(out, f)).read() for f in ("series.csv", "diagrams.csv")
                     if os.path.exists(os.path.join(out, f))}
for f in ("series.csv", "diagrams.csv"):
    a, b = exports["dump"].get(f), exports["h5md"].get(f)
    check(a is not None and a == b and a.count("\n") > 4,
          "run: %s of the H5MD run equals the dump run's (%s vs %s bytes)" % (f, a and len(a), b and len(b)))
    if a is not None and a == b:
        print("run: %s identical (%d lines)" % (f, a.count("\n")))
check("broken_ratio" in exports["dump"].get("series.csv", ""), "run: the dynamic measures are in the series")

bad_runs = [
    ('format = "h5md"\nfile = "run.h5"\ncontacts = "c.dump"', "dem.contacts: an H5MD file holds its contacts", 7),
    ('atoms = "a.dump"\ncontacts = "c.dump"\ncolumns = "id1=1,id2=2,fn=3"\nh5md_group = "g"',
     'dem.h5md_group applies to format = "h5md"', 8),
    ('format = "h5md"\nparticles = "run.h5"', "[dem] needs file = \"...\" (the H5MD file)", 4),
    ('format = "h5md"\nfile = "run.h5"\nh5md_group = "sand"', "no particles group /particles/sand", None),
    ('format = "h5md"\nfile = "run.h5"\ndetect_contacts = true\ncolumns = "id1=1,id2=2,fn=3"',
     "dem.detect_contacts replaces the file's contacts; drop dem.columns", 8),
]
for k, (dem_text, msg, line) in enumerate(bad_runs):
    desc = os.path.join(d, "bad%d.toml" % k)
    open(desc, "w").write('[run]\nname = "r"\nstore = "bad.store"\n[dem]\n' + dem_text + "\n" + common)
    r = run(["run", desc, "--dry-run"])
    err = r.stderr.strip()
    where = desc + (":%d:" % line if line else ":")
    check(r.returncode != 0 and len(err.splitlines()) == 1 and msg in err and (line is None or where in err),
          "bad run %d: one line %r%s, got %d %r" % (k, msg, " at " + where if line else "", r.returncode, err))

if failures:
    print("%d failure(s)" % len(failures))
    sys.exit(1)
print("h5md: all checks passed")
