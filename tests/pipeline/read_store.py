# Reading a forcescape store with h5py: the lines shown in docs/store.md (run by the tests).
import sys
import h5py

with h5py.File(sys.argv[1], "r") as f:
    n = f["frames"].attrs["frames_done"]                    # frames stored
    t = f["frames/time"][:n]                                # seconds
    tp0 = f["series/tp0"][:n]                               # one value per frame
    force = f["signals/force"][:]                           # resampled onto the frame times
    off = f["diagrams/dim1/offsets"][:]                     # frame k: rows off[k]..off[k+1]-1
    k = 10
    birth = f["diagrams/dim1/birth"][off[k]:off[k + 1]]
    death = f["diagrams/dim1/death"][off[k]:off[k + 1]]
    c = f["correlation/force__tp0"]
    print(f"{n} frames, {t[-1]:.3f} s; tp0 mean {tp0.mean():.6g}; force mean {force.mean():.6g}")
    print(f"frame {k} has {len(birth)} dim-1 points, max lifespan {(birth - death).max():.6g}")
    print(f"peak r(force, tp0) at lag {c.attrs['peak_lag']} frames: r = {c.attrs['peak_r']:.4f}")
    print(f["run/description"][()].decode()[:60])
