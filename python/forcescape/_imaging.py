"""The photoelastic preprocessing and the frame readers, on numpy images."""
import numpy as np

from . import _core
from ._files import check_frames, check_readable
from ._progress import Progress

__all__ = ["preprocess", "gradient_squared", "read_image", "read_frames"]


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
