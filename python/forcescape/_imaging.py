"""The photoelastic preprocessing and the frame readers, on numpy images."""
import numpy as np

from . import _core
from ._files import check_frames, check_readable
from ._progress import Progress

__all__ = ["preprocess", "gradient_squared", "read_image", "read_frames", "series_images"]


def preprocess(image, threshold=90, rescale="frame", close_radius=2, roi=None, mask=None,
               downscale=1, gradient=False, info=False):
    """The thesis' cleaning of a photoelastic frame (Cheng 2021, Ch. 3), each step optional,
    equal to `forcescape preprocess`:

    ROI crop -> mask -> background threshold -> min-max rescale to 0..255 -> closing (grey
    dilation then erosion, elliptical (2R+1)^2 element) -> mask again -> downscale (block
    means) -> optionally G^2, the squared brightness gradient, as the filtration.

    image : 2D uint8 or uint16 array (one channel: for PeGS frames the green one).
    threshold : pixels darker than it become 0 (background): a number in the image's units,
        "p95" / "95%" for a percentile of the frame, or None.
    rescale : "frame" (each frame to 0..255), "none", or (lo, hi): one range for a sequence.
    close_radius : R of the closing, 0 for none.  roi : (x, y, width, height).
    mask : uint8 image of the ROI's (or frame's) size; zero pixels are dropped.
    downscale : integer factor.  gradient : return G^2 (float32) of the result.
    info : also return {"threshold": the absolute threshold used, "range": (lo, hi) after it}.
    """
    img = np.asarray(image)
    out, thr, lo, hi = _core.preprocess(img, threshold, rescale, int(close_radius), roi,
                                        None if mask is None else np.asarray(mask), int(downscale))
    if gradient:
        out = _core.gradient_squared(out)
    return (out, {"threshold": thr, "range": (lo, hi)}) if info else out


def gradient_squared(image):
    """G^2 = (dI/dx)^2 + (dI/dy)^2 with 3x3 Sobel derivatives / 8 (a unit ramp gives 1),
    reflect-101 borders, as float32: the squared-gradient field photoelastic force
    measurements use (PeGS)."""
    return _core.gradient_squared(np.asarray(image))


def read_image(path, channel="luminance"):
    """One image file as a 2D uint8/uint16 array. channel: "luminance", "red", "green",
    "blue" or a mix such as "green-red/2". OSError when the file cannot be opened."""
    return _core.read_image(check_readable(path), str(channel))


def read_frames(frames, channel="luminance", names=False, progress=None):
    """Iterate over a frame sequence as 2D numpy arrays: a folder of numbered images
    (natural order, "f2" before "f10"), a quoted glob ("run/*.png"), a multi-page TIFF or a
    video. names=True yields (file name, frame). A progress bar is drawn on stderr when it is
    a terminal (progress=False: never). Ctrl-C stops between frames."""
    src = _core.FrameSource(check_frames(frames), str(channel))
    n = src.size()
    bar = Progress(n, "frames", progress)
    try:
        i = 0
        while True:
            f = src.read(i)
            if f is None:
                break
            bar.step()
            yield (src.name(i), f) if names else f
            i += 1
    finally:
        bar.close()


class FrameResult:
    """One frame of series_images: frame (0-based position), file, diagram (the Diagram of
    the frame's filtration, None with diagrams=False), tp0/tp1 (total persistence,
    essential classes included), n0/n1 (generator counts), mean_lifespan0/1 (NaN when n is
    0), w2_0/w2_1 (W2 to the previous frame; None on the first frame or without w2=True),
    width, height (of the filtration, after ROI and downscale). Dimensions not computed
    are NaN / None. .row() gives the `forcescape series images` CSV row as a dict."""

    __slots__ = ("frame", "file", "diagram", "tp0", "tp1", "n0", "n1", "mean_lifespan0",
                 "mean_lifespan1", "w2_0", "w2_1", "width", "height")

    def __init__(self, **kw):
        for k in self.__slots__:
            setattr(self, k, kw.get(k))

    def row(self):
        return {k: getattr(self, k) for k in self.__slots__ if k != "diagram"}

    def __repr__(self):
        return (f"FrameResult(frame={self.frame}, file={self.file!r}, tp0={self.tp0}, tp1={self.tp1}, "
                f"n0={self.n0}, n1={self.n1}, {self.width}x{self.height})")


def series_images(frames, threshold=90, rescale="frame", rescale_range=None, close_radius=2,
                  roi=None, mask=None, downscale=1, gradient=False, dims=(0, 1), connectivity=8,
                  w2=False, channel="luminance", diagrams=True, max_frames=None, progress=None):
    """The streamed series of a photoelastic sequence, one FrameResult per frame, in frame
    order, as `forcescape series images` computes its rows (same options and defaults, same
    numbers): each frame is read, preprocessed (preprocess()), its superlevel cubical
    persistence computed, and its measures taken; w2=True adds W2 (q = 2, exact) of each
    dimension to the previous frame. One frame is held at a time (two with w2).

    frames : a folder of numbered frames, a quoted glob, a multi-page TIFF or a video (as
        read_frames).
    rescale : "frame" (default), "none", or "global": one range for the whole sequence,
        `rescale_range=(lo, hi)` or, without it, found by a first pass over the frames (the
        range after the threshold, over the frames of the first frame's size).
    gradient : the filtration is G^2 of the processed frame.  diagrams=False drops each
        frame's Diagram once its measures are taken.  max_frames : only the first N.
    Errors as read_frames and preprocess (OSError, InputError, ValueError); Ctrl-C stops
    the computation (KeyboardInterrupt)."""
    import math
    from ._topology import cubical_persistence, wasserstein
    if rescale == "global":
        if rescale_range is None:
            lo, hi, size = math.inf, -math.inf, None
            for k, img in enumerate(read_frames(frames, channel=channel, progress=progress)):
                if max_frames is not None and k >= max_frames:
                    break
                if size is None:
                    size = img.shape
                if img.shape != size:
                    continue
                _, info = preprocess(img, threshold=threshold, rescale="none", close_radius=0, roi=roi,
                                     mask=mask, info=True)
                r = info["range"]
                if r[0] <= r[1]:
                    lo, hi = min(lo, r[0]), max(hi, r[1])
            rescale_range = (lo, hi) if lo <= hi else (0, 0)
        rescale = tuple(rescale_range)
    elif rescale_range is not None:
        raise ValueError("rescale_range is for rescale='global'")
    dims = tuple(dims)
    for d in dims:
        if d not in (0, 1):
            raise ValueError(f"dims: {d} is not a dimension of an image series (0 and/or 1)")
    prev = None
    for k, (name, img) in enumerate(read_frames(frames, channel=channel, names=True, progress=progress)):
        if max_frames is not None and k >= max_frames:
            break
        f = preprocess(img, threshold=threshold, rescale=rescale, close_radius=close_radius, roi=roi,
                       mask=mask, downscale=downscale, gradient=gradient)
        dg = cubical_persistence(f, dims=dims, connectivity=connectivity, floor=0.0)
        res = FrameResult(frame=k, file=name, width=f.shape[1], height=f.shape[0])
        for d in (0, 1):
            if d not in dims:
                setattr(res, f"tp{d}", math.nan)
                setattr(res, f"mean_lifespan{d}", math.nan)
                continue
            n = dg.count(d)
            tp = dg.total_persistence(d)
            setattr(res, f"tp{d}", tp)
            setattr(res, f"n{d}", n)
            setattr(res, f"mean_lifespan{d}", tp / n if n else math.nan)
            if w2 and prev is not None:
                setattr(res, f"w2_{d}", wasserstein(prev, dg, q=2, dim=d))
        res.diagram = dg if diagrams else None
        prev = dg if w2 else None
        yield res
