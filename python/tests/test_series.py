"""series_images: the streamed per-frame series, against `forcescape series images` on the
same frames (every column, exact) and each frame's diagram against gudhi."""
import math

import numpy as np
import pytest

import forcescape as fs
from conftest import csv_rows, gudhi, gudhi_cubical, multiset, need_data, same_number  # noqa: F401


def compare(results, rows, w2):
    assert len(results) == len(rows) > 0
    for r, c in zip(results, rows):
        got = r.row()
        for k, v in c.items():
            if k == "file":
                assert got["file"] == v
                continue
            if k.startswith("w2_") and c["frame"] == 0:
                assert got[k] is None and math.isnan(v)
                continue
            g = math.nan if got[k] is None else float(got[k])
            assert same_number(g, v), f"frame {c['frame']} {k}: {g!r} != CLI {v!r}"
        if w2:
            assert "w2_0" in c


@pytest.mark.parametrize("opts", [
    {},
    {"threshold": "p60", "close_radius": 0, "downscale": 2},
    {"rescale": "global", "gradient": True, "dims": (0,)},
])
def test_series_images_is_the_clis(cli, tmp_path, opts, cv2):
    frames = need_data("photoelastic/pegs2_step09")
    glob = str(frames / "Step09-*.jpg")
    args = ["series", "images", glob, "--out", tmp_path / "s.csv", "--previews", "0", "--w2",
            "--channel", "green"]
    if "threshold" in opts:
        args += ["--threshold", opts["threshold"]]
    if "close_radius" in opts:
        args += ["--close-radius", opts["close_radius"]]
    if "downscale" in opts:
        args += ["--downscale", opts["downscale"]]
    if "rescale" in opts:
        args += ["--rescale", opts["rescale"]]
    if opts.get("gradient"):
        args += ["--gradient"]
    if "dims" in opts:
        args += ["--dims", ",".join(map(str, opts["dims"]))]
    cli(*args)
    results = list(fs.series_images(glob, w2=True, channel="green", progress=False, **opts))
    compare(results, csv_rows(tmp_path / "s.csv"), w2=True)
    assert all(isinstance(r.diagram, fs.Diagram) for r in results)


def test_series_diagrams_are_gudhis(gudhi, cv2):
    frames = need_data("photoelastic/pegs2_step09")
    results = list(fs.series_images(frames, channel="green", downscale=4, max_frames=2, progress=False))
    assert [r.frame for r in results] == [0, 1]
    for r, img in zip(results, fs.read_frames(frames, channel="green", progress=False)):
        f = fs.preprocess(img, downscale=4)
        assert (r.height, r.width) == f.shape
        assert multiset(r.diagram.persistence()) == multiset(gudhi_cubical(gudhi, f).persistence())
        assert r.tp0 == r.diagram.total_persistence(0) and r.n1 == r.diagram.count(1)
        assert r.w2_0 is None
    # diagrams=False keeps the measures only
    slim = list(fs.series_images(frames, channel="green", downscale=4, max_frames=2, diagrams=False,
                                 progress=False))
    assert [s.diagram for s in slim] == [None, None] and [s.tp1 for s in slim] == [r.tp1 for r in results]


def test_series_errors(tmp_path):
    with pytest.raises(OSError, match="nowhere"):
        next(fs.series_images(tmp_path / "nowhere"))
    (tmp_path / "a.png").write_bytes(b"not a png")
    with pytest.raises(ValueError, match="dims"):
        next(fs.series_images(tmp_path, dims=(2,)))
    with pytest.raises(ValueError, match="rescale_range"):
        next(fs.series_images(tmp_path, rescale_range=(0, 10)))
