"""Deliver 2's other half: preprocessing, readers as iterators, time-series tools, DEM
frames, run() and open_store(), and their errors."""
import os
import textwrap

import numpy as np
import pytest

import forcescape as fs
from conftest import need_data, need_module


# ---- preprocessing and images ----------------------------------------------------------
def test_preprocess_matches_opencv(cv2, real_frame):
    g = real_frame
    out = fs.preprocess(g, threshold=None, rescale="none", close_radius=2)
    k = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (5, 5))
    np.testing.assert_array_equal(out, cv2.erode(cv2.dilate(g, k), k))
    t = fs.preprocess(g, threshold=90, rescale="none", close_radius=0)
    np.testing.assert_array_equal(t, np.where(g < 90, 0, g))
    p, info = fs.preprocess(g, threshold="p95", rescale="frame", close_radius=0, info=True)
    assert info["threshold"] == pytest.approx(np.percentile(g, 95), abs=1)
    assert p.dtype == np.uint8 and p.max() == 255
    d = fs.preprocess(g, threshold=None, rescale="none", close_radius=0, downscale=2)
    assert d.shape == (g.shape[0] // 2, g.shape[1] // 2)
    r = fs.preprocess(g, threshold=None, rescale="none", close_radius=0, roi=(10, 20, 100, 50))
    np.testing.assert_array_equal(r, g[20:70, 10:110])
    g2 = fs.gradient_squared(g)
    sx = cv2.Sobel(g.astype(np.float32), cv2.CV_32F, 1, 0, ksize=3) / 8
    sy = cv2.Sobel(g.astype(np.float32), cv2.CV_32F, 0, 1, ksize=3) / 8
    np.testing.assert_allclose(g2, sx * sx + sy * sy, rtol=1e-5, atol=1e-5)
    assert fs.preprocess(g, gradient=True).dtype == np.float32


def test_preprocess_errors():
    g = np.zeros((20, 20), np.uint8)
    with pytest.raises(ValueError, match="2D grey image"):
        fs.preprocess(np.zeros((4, 4, 3), np.uint8))
    with pytest.raises(ValueError, match="uint8 or uint16"):
        fs.preprocess(np.zeros((4, 4)))
    with pytest.raises(ValueError, match="close_radius"):
        fs.preprocess(g, close_radius=-1)
    with pytest.raises(ValueError, match="downscale"):
        fs.preprocess(g, downscale=0)
    with pytest.raises(ValueError):
        fs.preprocess(g, threshold="p200")
    with pytest.raises(ValueError):
        fs.preprocess(g, rescale="sometimes")
    with pytest.raises(ValueError):
        fs.preprocess(g, roi=(15, 15, 10, 10))


def test_read_frames_iterates_the_real_sequence(cv2):
    folder = need_data("photoelastic/pegs2_step09")
    frames = list(fs.read_frames(folder, channel="green", names=True, progress=False))
    assert [n for n, _ in frames] == [f"Step09-000{k}.jpg" for k in (1, 2, 3, 4)]
    for name, f in frames:
        want = cv2.imread(str(folder / name), cv2.IMREAD_COLOR)[:, :, 1]
        np.testing.assert_array_equal(f, want)
    one = fs.read_image(folder / "Step09-0001.jpg", channel="green")
    np.testing.assert_array_equal(one, frames[0][1])
    ds = [fs.cubical_persistence(f) for _, f in frames]
    w = fs.distance_series(ds, dim=1)
    assert w.shape == (3,) and (w > 0).all()


def test_file_errors_are_oserrors(tmp_path):
    missing = tmp_path / "nope.png"
    with pytest.raises(FileNotFoundError) as e:
        fs.read_image(missing)
    assert e.value.filename == str(missing)
    with pytest.raises(FileNotFoundError):
        list(fs.read_frames(tmp_path / "nofolder"))
    with pytest.raises(FileNotFoundError, match="no file matches"):
        list(fs.read_frames(str(tmp_path / "*.png")))
    with pytest.raises(FileNotFoundError):
        list(fs.read_dem(missing))
    with pytest.raises(FileNotFoundError):
        fs.open_store(tmp_path / "none.h5")
    with pytest.raises(FileNotFoundError):
        fs.run(tmp_path / "none.toml")
    bad = tmp_path / "bad.png"
    bad.write_bytes(b"not an image")
    with pytest.raises(fs.InputError, match="bad.png"):
        fs.read_image(bad)
    assert issubclass(fs.InputError, ValueError)
    if os.geteuid() != 0:
        locked = tmp_path / "locked.png"
        locked.write_bytes(b"x")
        locked.chmod(0)
        with pytest.raises(PermissionError):
            fs.read_image(locked)
    with pytest.raises(IsADirectoryError):
        fs.read_image(tmp_path)


# ---- time series -----------------------------------------------------------------------
def ccf(x, y, k):
    """R's ccf(x, y) at lag k, written out."""
    n = len(x)
    mx, my = x.mean(), y.mean()
    sx, sy = np.sqrt(((x - mx) ** 2).sum() / n), np.sqrt(((y - my) ** 2).sum() / n)
    if k >= 0:
        c = ((x[k:] - mx) * (y[: n - k] - my)).sum() / n
    else:
        c = ((x[: n + k] - mx) * (y[-k:] - my)).sum() / n
    return c / (sx * sy)


def test_xcorr_is_rs_ccf_and_finds_the_delay():
    rng = np.random.default_rng(0)
    z = np.cumsum(rng.standard_normal(2100)) * 0.1 + rng.standard_normal(2100)
    x, y = z[37:], z[:-37]  # y_t = x_{t-37}: x leads, peak at -37
    c = fs.xcorr(x, y, max_lag=60, rate=10.0)
    assert c.peak_lag == -37 and c.peak_lag_seconds == pytest.approx(-3.7)
    for k in (-60, -37, 0, 5, 60):
        assert c.r[c.lag == k][0] == pytest.approx(ccf(x, y, k), abs=1e-12)
    for m in ("direct", "fft"):
        np.testing.assert_allclose(fs.xcorr(x, y, 60, method=m).r, c.r, atol=1e-13)
    assert c.white_noise_band == pytest.approx(1.959963984540054 / np.sqrt(len(x)))
    with pytest.raises(ValueError, match="method"):
        fs.xcorr(x, y, 5, method="magic")
    s = fs.xcorr(x, y, 60, surrogates=19, surrogate="block", block=50)
    assert s.surrogates == 19 and s.surrogate_p == pytest.approx(1 / 20)  # the planted delay is real
    rng2 = np.random.default_rng(5)
    indep = fs.xcorr(x, np.cumsum(rng2.standard_normal(len(x))), 60, surrogates=19)
    assert indep.surrogate_p > 1 / 20 and indep.surrogate_band > 0
    with pytest.raises(ValueError, match="surrogate must be"):
        fs.xcorr(x, y, 5, surrogates=3, surrogate="magic")
    with pytest.raises(ValueError):
        fs.xcorr(x, y[:-1], 5)
    xn = x.copy()
    xn[4] = np.nan
    with pytest.raises(fs.InputError):
        fs.xcorr(xn, y, 5)
    assert np.isfinite(fs.xcorr(xn, y, 5, nan="skip").r).all()
    with pytest.raises(ValueError, match="undefined"):
        fs.xcorr(np.ones(50), y[:50], 5)


def test_moving_correlation_is_pearson():
    rng = np.random.default_rng(1)
    x, y = rng.standard_normal(300), rng.standard_normal(300)
    m = fs.moving_correlation(x, y, window=50, step=10)
    for c, b, e, r, s in zip(m.center, m.begin, m.end, m.r, m.status):
        if s == "ok":
            assert r == pytest.approx(np.corrcoef(x[b:e], y[b:e])[0, 1], abs=1e-12)
        else:
            assert s == "off_series" and np.isnan(r)
    with pytest.raises(ValueError):
        fs.moving_correlation(x, y, window=1)


def stick_slip(n_events=6, period=200, rng=None):
    t = np.arange(n_events * period)
    v = 0.02 + 0.005 * (-1.0) ** t  # stick: the sample before each (even) start is low
    starts = []
    for k in range(n_events):
        s = k * period + 120
        v[s: s + 15] = 1.0
        starts.append(s)
    return v, np.array(starts)


def test_slip_events_epoch_average_and_prediction():
    v, starts = stick_slip()
    ev = fs.slip_events(v, rate=100.0)
    np.testing.assert_array_equal(ev.start, starts)
    np.testing.assert_array_equal(ev.end, starts + 15)
    assert ev.duration == pytest.approx(np.full(6, 0.15))
    # a measure that ramps up before each slip
    m = np.zeros_like(v)
    for s in starts:
        m[s - 20: s] = np.linspace(0, 1, 20)
    ep = fs.epoch_average(m, ev, before=30, after=10)
    assert ep.offset[0] == -30 and len(ep.mean) == 41
    np.testing.assert_allclose(ep.mean[10:30], np.linspace(0, 1, 20), atol=1e-12)
    assert ep.excluded == [] and list(ep.used) == list(range(6))
    p = fs.predictive_power(m, ev, horizon=20)
    assert p.auc > 0.9
    r = fs.roc_auc([0.1, 0.9, 0.8, 0.2], [0, 1, 1, 0])
    assert r.auc == 1.0
    np.testing.assert_allclose(fs.derivative(np.arange(10.0) ** 2, 1.0), np.gradient(np.arange(10.0) ** 2))
    with pytest.raises(ValueError):
        fs.epoch_average(m)
    with pytest.raises(ValueError, match="horizon"):
        fs.predictive_power(m, ev, horizon=0)
    with pytest.raises(fs.InputError):
        fs.slip_events(np.array([1.0, np.nan, 2.0]))


# ---- DEM ---------------------------------------------------------------------------------
def test_dem_frames_and_persistence():
    folder = need_data("dem/A_mu0")
    cols = "id1=1,id2=2,fnx=7,fny=8,fnz=9,ftx=10,fty=11,ftz=12"
    frames = fs.read_dem(folder / "A_mu0_particles.dump", folder / "A_mu0_contacts.dump",
                         columns=cols, progress=False)
    first = next(frames)
    assert first.timestep > 0 and first.x.shape == (len(first.id), 3)
    assert len(first.id1) == len(first.fn) > 0
    u, v, w, contact = first.graph()
    np.testing.assert_array_equal(w, first.fn[contact])
    d = fs.dem_persistence(first, dims=(0, 1))
    ref = fs.flag_persistence(u, v, w)
    np.testing.assert_array_equal(d.birth, ref.birth)
    np.testing.assert_array_equal(first.fn[d.birth_cell], d.birth)
    import csv
    with open(folder / "A_mu0_measures_ref.csv") as f:
        ref_rows = {int(r["timestep"]): r for r in csv.DictReader(f)}
    m = first.measures()
    r = ref_rows[first.timestep]
    assert m["n_particles"] == int(r["n_particles"]) and m["n_contacts"] == int(r["n_contacts"])
    assert m["mean_fn"] == pytest.approx(float(r["mean_fn"]), rel=1e-8)
    assert m["coordination"] == pytest.approx(float(r["coordination"]), rel=1e-12)
    assert m["n_rattlers"] == int(r["n_rattlers_lt2"])
    assert first.measures(rattler_contacts=4)["n_rattlers"] == int(r["n_rattlers_lt4"])
    with pytest.raises(ValueError, match="mu"):
        first.measures(mu=-1)
    rest = list(frames)
    assert all(f.timestep > first.timestep for f in rest)
    with pytest.raises(fs.InputError):
        list(fs.read_dem(folder / "A_mu0_contacts.dump", folder / "A_mu0_contacts.dump", columns=cols))


# ---- run() and open_store() ------------------------------------------------------------
def test_run_and_open_store(tmp_path, cv2):
    need_module("h5py", "python3-h5py")
    rng = np.random.default_rng(4)
    (tmp_path / "frames").mkdir()
    imgs = []
    for k in range(6):
        img = rng.integers(0, 256, (48, 64), dtype=np.uint8)
        cv2.imwrite(str(tmp_path / "frames" / f"f{k}.png"), img)
        imgs.append(img)
    desc = tmp_path / "run.toml"
    desc.write_text(textwrap.dedent("""\
        [run]
        name = "python test"
        store = "out/run.h5"
        [frames]
        source = "frames/"
        rate = 10.0
        [preprocess]
        threshold = "none"
        rescale = "none"
        close_radius = 0
        [compute]
        dims = [0, 1]
        w2 = [1]
        """))
    plan = fs.run(desc, dry_run=True)
    assert "6" in plan
    with fs.run(desc, threads=2, progress=False) as s:
        assert s.summary.frames_computed == 6 and s.complete
        assert s.n == 6 and s.dims == (0, 1)
        np.testing.assert_allclose(s.time, np.arange(6) / 10.0)
        for k in range(6):
            want = fs.cubical_persistence(imgs[k])
            got = s.diagram(k)
            np.testing.assert_array_equal(got.birth, want.birth)
            np.testing.assert_array_equal(got.death, want.death)
            np.testing.assert_array_equal(got.birth_cell, want.birth_cell)
            assert s.series["tp1"][k] == pytest.approx(want.total_persistence(1))
        w2 = s.series["w2_1"]
        assert np.isnan(w2[0])
        assert w2[3] == pytest.approx(fs.wasserstein(s.diagram(2), s.diagram(3), dim=1))
        assert "python test" in s.description
    again = fs.run(desc, progress=False)  # complete: nothing to compute
    assert again.summary.frames_computed == 0
    again.close()
    with pytest.raises(ValueError):
        fs.run()
    bad = tmp_path / "bad.toml"
    bad.write_text("[run]\nstore = 3\n")
    with pytest.raises(fs.InputError, match="bad.toml"):
        fs.run(bad)
    notstore = tmp_path / "x.h5"
    notstore.write_bytes(b"plain text")
    with pytest.raises(OSError, match="x.h5"):
        fs.open_store(notstore)


def test_slip_events_merge_unloading_and_raw():
    # a slip with a 3-sample pause in it, a bump at the drive speed, one big slip
    v = np.full(3000, 0.02)
    for at, ln, h in ((500, 100, 1.0), (603, 100, 1.0), (1500, 60, 0.05), (2200, 120, 1.0)):
        k = np.arange(ln)
        v[at:at + ln] += h * np.sin(np.pi * (k + 0.5) / ln)
    raw = fs.slip_events(v, coarse_threshold=0.06, rate=100.0, raw=True)
    ev = fs.slip_events(v, coarse_threshold=0.06, rate=100.0)
    assert raw.candidates == 4 and len(raw.start) == 4
    assert len(ev.start) == 2 and ev.merged == 1 and ev.not_unloading == 1
    assert ev.start[0] == raw.start[0] and ev.end[0] == raw.end[1]
    assert np.all(ev.excess > 0.5)
    with pytest.raises(ValueError):
        fs.slip_events(v, min_size_fraction=2)
