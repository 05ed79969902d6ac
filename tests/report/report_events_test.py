"""The report's slip statistics and slip-size groups (issue 16), read in headless Chromium.

`forcescape run` over `forcescape demo`'s synthetic slider (300 frames, 64 px, 6 planted
slips) with [events] stats = true and size_groups / size_edges. The store's
/events/stats/{size,duration} are checked against numpy over /events/size, duration and
truncated, and each group's attrs against the event sizes; then the report's DOM as
Chromium renders it (--dump-dom) must show every statistic and every group's row as the
store holds them (the report's 4 significant digits), one plot per grouped series, an
empty group said as such, and a run without events says why its groups are missing.

    report_events_test.py FORCESCAPE WORKDIR

Exit 0 = pass, 1 = a check failed, 77 = skipped (h5py, numpy or chromium missing; a failure
under FORCESCAPE_REQUIRE_ORACLES=1).
"""
import html.parser
import math
import os
import shutil
import subprocess
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from require import missing_oracle  # noqa: E402

exe, work = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
try:
    import h5py
    import numpy as np
except ImportError as e:
    missing_oracle("python3-h5py / python3-numpy (%s)" % e)
chromium = shutil.which("chromium") or shutil.which("chromium-browser")
if chromium is None:
    missing_oracle("chromium not installed (apt-get install chromium)")

failures = 0


def check(ok, msg):
    global failures
    print(("ok   " if ok else "FAIL ") + msg)
    if not ok:
        failures += 1


def run(args):
    r = subprocess.run(args, capture_output=True, text=True, cwd=work, timeout=300)
    if r.returncode != 0:
        print("FAIL %s: exit %d\n%s%s" % (" ".join(args), r.returncode, r.stdout, r.stderr))
        sys.exit(1)
    return r


def fmt(v):  # the report's fmt(): 4 significant digits (ostream precision 4 = %.4g), '–' if undefined
    return "–" if not math.isfinite(v) else "%.4g" % v


class Tables(html.parser.HTMLParser):
    """Rows of every <table id=...> (cell texts), the ids of the plots, all text."""

    def __init__(self):
        super().__init__()
        self.tables, self.svgs, self.text = {}, [], []
        self.table = self.row = self.cell = None

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag == "table":
            self.table = self.tables.setdefault(a.get("id", ""), [])
        elif tag == "tr" and self.table is not None:
            self.row = []
        elif tag in ("td", "th") and self.row is not None:
            self.cell = []
        elif tag == "clippath":  # render_svg names each plot's clip path clip-<plot id>
            self.svgs.append(a.get("id", "")[len("clip-"):])

    def handle_endtag(self, tag):
        if tag in ("td", "th") and self.cell is not None:
            self.row.append("".join(self.cell).strip())
            self.cell = None
        elif tag == "tr" and self.row is not None:
            self.table.append(self.row)
            self.row = None
        elif tag == "table":
            self.table = None

    def handle_data(self, data):
        self.text.append(data)
        if self.cell is not None:
            self.cell.append(data)


def rendered(report):
    prof = os.path.join(work, "profile")
    r = subprocess.run([chromium, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                        "--disable-background-networking", "--disable-component-update", "--disable-sync",
                        "--user-data-dir=" + prof, "--dump-dom", "file://" + os.path.join(work, report)],
                       capture_output=True, text=True, timeout=180)
    check(r.returncode == 0 and "</html>" in r.stdout, "chromium renders %s (DOM %d bytes)" % (report, len(r.stdout)))
    t = Tables()
    t.feed(r.stdout)
    return t


def a(obj, k):
    v = obj.attrs[k]
    return v.decode() if isinstance(v, bytes) else v


shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
run([exe, "demo", "--out", ".", "--frames", "300", "--size", "64", "--quiet"])

BASE = """[run]
name = "events %s"
store = "%s.h5"
report = "%s.html"

[frames]
source = "frames/"
channel = "luminance"
rate = 30.0

[preprocess]
threshold = 40
rescale = "none"

[signals.force]
file = "slider.csv"
time = "time"
column = "force"

[signals.velocity]
file = "slider.csv"
time = "time"
column = "velocity"

[compute]
dims = [0]
measures = ["tp", "count"]

[events]
velocity = "velocity"
before = 10
after = 5
series = ["force", "tp0"]
"""


def run_case(name, extra):
    with open(os.path.join(work, name + ".toml"), "w") as f:
        f.write(BASE % (name, name, name) + extra)
    run([exe, "run", name + ".toml"])
    return h5py.File(os.path.join(work, name + ".h5"), "r"), rendered(name + ".html")


def check_stats(st, dom, name):
    ev = st["events"]
    size, duration = ev["size"][:], ev["duration"][:]
    keep = ev["truncated"][:] == 0
    rows = dom.tables.get("event-stats")
    check(rows is not None and len(rows) == 3, "%s: the report has the slip statistics table (%s rows)" %
          (name, None if rows is None else len(rows)))
    if rows is None:
        return
    check(rows[0] == ["quantity", "slips", "mean", "std", "min", "median", "max"], "%s: header %s" % (name, rows[0]))
    for row, q, v in ((rows[1], "size", size[keep]), (rows[2], "duration", duration[keep])):
        g = ev["stats/" + q]
        n = len(v)
        want = {"count": n, "mean": v.mean() if n else math.nan, "std": v.std(ddof=1) if n > 1 else math.nan,
                "min": v.min() if n else math.nan, "median": float(np.median(v)) if n else math.nan,
                "max": v.max() if n else math.nan}
        same = all((math.isnan(want[k]) and math.isnan(g.attrs[k])) or
                   abs(g.attrs[k] - want[k]) <= 1e-12 * max(1.0, abs(want[k])) for k in want)
        check(same, "%s: /events/stats/%s = numpy over the %d untruncated slips (%s)" %
              (name, q, n, ", ".join("%s %s" % (k, fmt(want[k])) for k in want)))
        shown = [str(int(g.attrs["count"]))] + [fmt(g.attrs[k]) for k in ("mean", "std", "min", "median", "max")]
        check(row[0].startswith(q) and row[1:] == shown,
              "%s: the report's %s row %s = the store's %s" % (name, q, row, shown))


def check_groups(st, dom, name, empty_expected):
    ev = st["events"]
    sizes = ev["size"][:]
    rows = dom.tables.get("size-groups")
    check(rows is not None, "%s: the report has the size-groups table" % name)
    if rows is None:
        return
    body = rows[1:]
    want = []
    for series in ("force", "tp0"):
        g = ev["aligned/" + series]
        k = 1
        while "group%d" % k in g:
            gk = g["group%d" % k]
            lo, hi = gk.attrs["size_low"], gk.attrs["size_high"]
            last = "group%d" % (k + 1) not in g
            inside = int(np.sum((sizes >= lo) & ((sizes <= hi) if last else (sizes < hi))))
            check(int(gk.attrs["events"]) == inside, "%s: %s group %d [%s, %s%s holds %d slips (store %d)" % (
                name, series, k, fmt(lo), fmt(hi), "]" if last else ")", inside, gk.attrs["events"]))
            cells = [series, str(k), "[%s, %s%s" % (fmt(lo), fmt(hi), "]" if last else ")"), str(int(gk.attrs["events"])),
                     str(int(gk.attrs["used"]))]
            if "mean" in gk:
                off, mean = gk["offset"][:], gk["mean"][:]
                cells += [str(int(gk.attrs["excluded"])), fmt(mean[0]), fmt(float(mean[off == 0][0])), fmt(mean[-1])]
            else:
                cells += ["–", "no slip of this size"]
            want.append(cells)
            k += 1
    check(body == want, "%s: the report's %d group rows = the store's %d" % (name, len(body), len(want)))
    if body != want:
        for b, w in zip(body, want):
            if b != w:
                print("     shown %s\n     store %s" % (b, w))
    check(sum("no slip of this size" in r for r in body) == empty_expected,
          "%s: %d empty group(s) said as such" % (name, empty_expected))
    plots = [i for i in dom.svgs if i.startswith("evg-")]
    check(sorted(plots) == ["evg-force", "evg-tp0"], "%s: one by-size plot per grouped series %s" % (name, plots))
    text = "".join(dom.text)
    legends = ["group %s (%s)" % (w[1], w[4]) for w in want if len(w) == 9]
    check(all(text.count(l) == 2 for l in legends), "%s: each plot's legend names its non-empty groups %s" % (name, legends))


# 1. stats and two equal-count groups.
st, dom = run_case("groups", "stats = true\nsize_groups = 2\n")
check(int(st["events"].attrs["count"]) >= 4, "groups: %d slips detected" % st["events"].attrs["count"])
check_stats(st, dom, "groups")
check_groups(st, dom, "groups", 0)
st.close()

# 2. size edges with an empty first group; no stats: no statistics table.
st, dom = run_case("edges", "size_edges = [0, 0.001, 1000]\n")
check("event-stats" not in dom.tables, "edges: no statistics table without events.stats")
check_groups(st, dom, "edges", 2)
st.close()

# 3. no slip at all (a coarse threshold above every velocity): statistics of 0 slips,
# the groups' error said in the report.
st, dom = run_case("none", "coarse = 1000\nstats = true\nsize_groups = 2\n")
check(int(st["events"].attrs["count"]) == 0, "none: no slip detected")
check_stats(st, dom, "none")
err = a(st["events/aligned/force"], "size_groups_error") if "size_groups_error" in st["events/aligned/force"].attrs else ""
text = " ".join("".join(dom.text).split())
check(err != "" and ("Size groups of force not computed: " + " ".join(err.split())) in text,
      "none: the report says why the groups are missing (%s)" % err)
check("size-groups" not in dom.tables, "none: no size-groups table")
st.close()

# 4. the demo's own store (no stats, no groups): neither section.
dom = rendered("report.html")
check("event-stats" not in dom.tables and "size-groups" not in dom.tables,
      "demo: neither section in a report without stats or groups")

sys.exit(1 if failures else 0)
