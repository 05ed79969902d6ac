"""Time series against force-network measures: lag correlation (R's ccf), moving windows,
slip events, epoch averages and predictive power (docs/correlate.md)."""
from types import SimpleNamespace

import numpy as np

from . import _core

__all__ = ["xcorr", "moving_correlation", "slip_events", "epoch_average", "predictive_power",
           "roc_auc", "derivative"]


def _series(x, name):
    a = np.asarray(x, dtype=np.float64)
    if a.ndim != 1:
        raise ValueError(f"{name} must be a 1-D series, got shape {a.shape}")
    return a


def xcorr(x, y, max_lag, method="auto", nan="refuse", level=0.95, rate=None, surrogates=0,
          surrogate="phase", block=0, seed=1):
    """Lag cross-correlation r_xy(k), k = -max_lag..max_lag, exactly R's ccf(x, y):
    a peak at k > 0 means y leads x by k samples. nan="skip" skips missing values as R's
    na.action = na.pass. rate (Hz) adds lag_seconds.

    Returns a namespace with lag, r (arrays), n, peak_lag, peak_r, white_noise_band (the
    white-noise band at `level`), white_noise_band_all_lags (Bonferroni over all lags),
    method: the names of correlate/correlation_table.hpp, as xcorr --peak and a run's store.

    surrogates=M > 0 adds the honest test for autocorrelated signals (slider force, TP):
    surrogate_p (M surrogates of y, "phase" randomised or "block" shuffled with blocks of
    `block` samples, keep y's autocorrelation) and surrogate_band (the `level` quantile of
    their max |r|)."""
    if int(surrogates) < 0:
        raise ValueError("surrogates must be >= 0")
    d = _core.xcorr(_series(x, "x"), _series(y, "y"), int(max_lag), str(method), str(nan), float(level),
                    int(surrogates), str(surrogate), int(block), int(seed))
    if rate is not None:
        d["lag_seconds"] = d["lag"] / float(rate)
        d["peak_lag_seconds"] = d["peak_lag"] / float(rate)
    return SimpleNamespace(**d)


def moving_correlation(x, y, window, step=1, first_center=0, lag=0):
    """Pearson's r over windows of `window` samples every `step` samples (reported at the
    window's centre); windows that leave the series, hold NaN or a constant stretch get
    r = NaN and their status ("off_series", "missing_values", "constant"; else "ok")."""
    d = _core.moving_correlation(_series(x, "x"), _series(y, "y"), int(window), int(step),
                                 int(first_center), int(lag))
    d["status"] = np.array(d["status"])
    return SimpleNamespace(**d)


def slip_events(velocity, coarse_threshold=None, min_samples=1, time=None, rate=1.0, position=None,
                merge_fraction=0.5, min_size_fraction=0.1, raw=False):
    """Slip events of a wall/slider velocity (thesis Ch. 4, docs/correlate.md "Slip events"):
    stick = v <= coarse threshold (default: the mean velocity = the drive speed), start
    threshold = mean + std of v over stick samples; a candidate is a run above it that
    passes the coarse threshold. A slip unloads the drive: candidates are merged when the
    drive regains less than `merge_fraction` of the smaller excess travel
    (size - coarse * duration) between them, and a slip's excess travel must be > 0 and at
    least `min_size_fraction` of the largest; raw=True keeps every candidate.
    time: sample times (else `rate` Hz); position: for the slip size (else the integral of v).

    Returns a namespace of arrays start, end (exclusive), peak, peak_velocity, duration,
    size, excess, truncated, the thresholds and the counts candidates, merged,
    not_unloading, too_small."""
    d = _core.slip_events(_series(velocity, "velocity"), coarse_threshold, int(min_samples),
                          None if time is None else _series(time, "time"), float(rate),
                          None if position is None else _series(position, "position"),
                          float(merge_fraction), float(min_size_fraction), bool(raw))
    return SimpleNamespace(**d)


def _spans(events, starts, ends):
    if events is not None:
        return np.asarray(events.start), np.asarray(events.end)
    if starts is None or ends is None:
        raise ValueError("give events= (from slip_events) or starts= and ends=")
    return np.asarray(starts), np.asarray(ends)


def epoch_average(series, events=None, before=0, after=0, starts=None, ends=None,
                  exclude_into_previous=True, exclude_into_next=False, selected=None):
    """Superposed-epoch average of a series around slip starts: mean, std (n - 1) and sem at
    offsets -before..after; events whose window leaves the series, runs into the previous
    slip or holds NaN are left out (`excluded`: (event, reason))."""
    s, e = _spans(events, starts, ends)
    d = _core.epoch_average(_series(series, "series"), s, e, int(before), int(after),
                            bool(exclude_into_previous), bool(exclude_into_next), selected)
    return SimpleNamespace(**d)


def predictive_power(measure, events=None, horizon=1, starts=None, ends=None, level=0.95,
                     bootstrap=0, block=0, seed=1):
    """Does the measure anticipate slips? ROC AUC of the measure at stick samples for "a slip
    starts within the next `horizon` samples", with DeLong's interval and optionally a
    block-bootstrap interval (honest for autocorrelated measures)."""
    s, e = _spans(events, starts, ends)
    return SimpleNamespace(**_core.predictive_power(_series(measure, "measure"), s, e, int(horizon),
                                                    float(level), int(bootstrap), int(block), int(seed)))


def roc_auc(scores, labels, level=0.95):
    """ROC AUC (Mann-Whitney, ties 1/2) with DeLong's standard error and interval."""
    return SimpleNamespace(**_core.roc_auc(_series(scores, "scores"), np.asarray(labels), float(level)))


def derivative(series, dt=1.0):
    """Central-difference derivative (numpy.gradient's rule) with sample spacing dt."""
    return _core.derivative(_series(series, "series"), float(dt))
