"""forcescape: topology of granular force networks, from numpy.

Persistence diagrams of photoelastic brightness fields (cubical persistence of 2D images
and 3D volumes) and of weighted contact networks (flag-complex persistence), distances
between diagrams, the photoelastic preprocessing, frame and DEM readers, and the time-series
tools (lag correlation, moving correlation, slip events, epoch averages, predictive power).

Everything is superlevel by default: bright pixels and strong contacts enter first, a
class is born at a high value and dies at a lower one (birth >= death). See docs/python.md.
"""
from . import _core
from ._topology import (Diagram, cubical_persistence, flag_persistence, wasserstein,
                        bottleneck, distance_series, distance_matrix)
from ._core import InputError
from ._imaging import preprocess, gradient_squared, read_image, read_frames, series_images, FrameResult
from ._correlate import (xcorr, moving_correlation, slip_events, epoch_average, predictive_power,
                         roc_auc, derivative)
from ._dem import read_dem, read_dem_csv, read_pegs2, dem_persistence, dem_measures
from ._store import open_store, run, Store

__version__ = _core.__version__

__all__ = ["Diagram", "cubical_persistence", "flag_persistence", "wasserstein", "bottleneck",
           "distance_series", "distance_matrix", "InputError", "__version__",
           "preprocess", "gradient_squared", "read_image", "read_frames", "series_images", "FrameResult",
           "xcorr", "moving_correlation", "slip_events", "epoch_average", "predictive_power",
           "roc_auc", "derivative", "read_dem", "read_dem_csv", "read_pegs2", "dem_persistence", "dem_measures", "open_store", "run", "Store"]

