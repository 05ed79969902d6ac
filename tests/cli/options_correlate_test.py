"""Options of xcorr, movcorr, events and epoch checked by their effect (issue 14, item 6:
every option passed by a test), on synthetic series whose answer is computed here,
independently, from the definitions in each command's --help:
  xcorr --level P          white-noise bands z((1+P)/2)/sqrt(n) and the all-lags band
  movcorr --first C        the first window centre; --lag K pairs x_t with y_{t-K}
  events --coarse V        the coarse threshold v_c (and the stick statistics it selects)
  events --min-samples N   events shorter than N samples dropped
  epoch --keep-into-previous, --exclude-into-next, --size-edges, --level, --bootstrap
usage: options_correlate_test.py FORCESCAPE WORK_DIR"""
import csv
import math
import os
import shutil
import subprocess
import sys
from statistics import NormalDist

exe, work = sys.argv[1:3]
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
failures = []


def check(cond, what):
    print(("ok:   " if cond else "FAIL: ") + what)
    if not cond:
        failures.append(what)


def path(name):
    return os.path.join(work, name)


def run(args):
    return subprocess.run([exe] + args, capture_output=True, text=True)


def ok(r, what):
    check(r.returncode == 0, "%s: exit 0 (got %d: %s)" % (what, r.returncode, r.stderr.strip()[:300].replace("\n", " | ")))
    return r.returncode == 0


def write_column(name, header, values):
    with open(path(name), "w") as f:
        f.write(header + "\n" + "".join(repr(float(v)) + "\n" for v in values))
    return path(name)


def rows(text):
    return list(csv.DictReader(text.splitlines()))


def close(a, b, tol=1e-9):
    return abs(a - b) <= tol * max(1.0, abs(a), abs(b))


def pearson(a, b):
    ma, mb = sum(a) / len(a), sum(b) / len(b)
    sab = sum((x - ma) * (y - mb) for x, y in zip(a, b))
    saa = sum((x - ma) ** 2 for x in a)
    sbb = sum((y - mb) ** 2 for y in b)
    return sab / math.sqrt(saa * sbb)


z = NormalDist().inv_cdf

# ---- xcorr --level ------------------------------------------------------------------------
n = 400
x = [math.sin(0.05 * t) + 0.3 * math.sin(1.3 * t + 0.2) for t in range(n)]
y = [math.sin(0.05 * (t - 7)) + 0.2 * math.cos(0.9 * t) for t in range(n)]
X = write_column("x.csv", "x", x)
Y = write_column("y.csv", "y", y)
K = 30
bands = {}
for level in ("0.95", "0.5", "0.999"):
    pk = path("peak_%s.csv" % level)
    r = run(["xcorr", X, Y, "--max-lag", str(K), "--level", level, "--peak", pk])
    if not ok(r, "xcorr --level %s" % level):
        continue
    p = rows(open(pk).read())[0]
    L = float(level)
    want = z((1 + L) / 2) / math.sqrt(n)
    want_all = z(1 - (1 - L) / (2 * (2 * K + 1))) / math.sqrt(n)
    check(p["level"] == level, "xcorr --level %s: the peak row records level %s (%s)" % (level, level, p["level"]))
    check(close(float(p["white_noise_band"]), want),
          "xcorr --level %s: white-noise band z((1+P)/2)/sqrt(n) = %.12g (got %s)" % (level, want, p["white_noise_band"]))
    check(close(float(p["white_noise_band_all_lags"]), want_all),
          "xcorr --level %s: all-lags band z(1-(1-P)/(2(2K+1)))/sqrt(n) = %.12g (got %s)"
          % (level, want_all, p["white_noise_band_all_lags"]))
    check(("+-" + p["white_noise_band"]) in r.stderr, "xcorr --level %s: the band on stderr" % level)
    bands[level] = float(p["white_noise_band"])
if len(bands) == 3:
    check(bands["0.5"] < bands["0.95"] < bands["0.999"], "xcorr --level: the band widens with the level %r" % bands)
r = run(["xcorr", X, Y, "--max-lag", "3", "--level", "1"])
check(r.returncode == 2 and "--level" in r.stderr, "xcorr --level 1 refused as a usage error (%r)" % r.stderr)

# ---- movcorr --first, --lag ---------------------------------------------------------------
W, S, C, LAG = 21, 7, 40, 9
ys = [x[t - LAG] if t >= LAG else 0.0 for t in range(n)]   # y_{t} = x_{t-LAG}: pairs x_t with y_{t+LAG}
Ys = write_column("y_shift.csv", "y", ys)
r = run(["movcorr", X, Ys, "--window", str(W), "--step", str(S), "--first", str(C)])
if ok(r, "movcorr --first %d" % C):
    m = rows(r.stdout)
    centres = [int(w["center"]) for w in m]
    check(centres == list(range(C, n, S)), "movcorr --first %d --step %d: centres %d, %d, ... < n (got %s...)"
          % (C, S, C, C + S, centres[:4]))
    w0 = m[0]
    check(int(w0["first"]) == C - W // 2 and int(w0["last"]) == C - W // 2 + W - 1,
          "movcorr --first: the first window covers C - floor(W/2) .. + W - 1 (%s..%s)" % (w0["first"], w0["last"]))
for lag in (-LAG, LAG, 0):
    r = run(["movcorr", X, Ys, "--window", str(W), "--step", str(S), "--first", str(C), "--lag", str(lag)])
    if not ok(r, "movcorr --lag %d" % lag):
        continue
    bad = 0
    for w in rows(r.stdout):
        b = int(w["first"])
        e = int(w["last"])
        yb, ye = b - lag, e - lag
        if yb < 0 or ye >= n or b < 0 or e >= n:
            bad += w["status"] != "off_series" or w["r"] != ""
            continue
        want = pearson(x[b:e + 1], ys[yb:ye + 1])
        bad += w["status"] != "ok" or not close(float(w["r"]), want, 1e-9)
    check(bad == 0, "movcorr --lag %d: every window's r is Pearson of x[b..e] and y[b-K..e-K] (%d differ)" % (lag, bad))
    if lag == -LAG:
        rs = [float(w["r"]) for w in rows(r.stdout) if w["status"] == "ok"]
        check(rs and min(rs) > 1 - 1e-12,
              "movcorr --lag -%d: y = x delayed by %d gives r = 1 in every window" % (LAG, LAG))

# ---- events --coarse, --min-samples -------------------------------------------------------
N = 900
v = [0.2 + 0.05 * math.sin(0.37 * t) + 0.03 * math.sin(1.71 * t + 0.5) for t in range(N)]
planted = [(100, 12, 6.0), (220, 2, 5.0), (400, 10, 2.0), (430, 8, 7.0), (600, 15, 4.0), (760, 6, 9.0)]
for s, ln, peak in planted:
    for k in range(ln):
        v[s + k] = peak * math.sin(math.pi * (k + 0.5) / ln) + 0.5
V = write_column("v.csv", "velocity", v)


def oracle_events(v, coarse=None, min_samples=1):
    vc = sum(v) / len(v) if coarse is None else coarse
    stick = [a for a in v if a <= vc]
    m = sum(stick) / len(stick)
    sd = math.sqrt(sum((a - m) ** 2 for a in stick) / (len(stick) - 1))
    vs = m + sd
    out, i = [], 0
    while i < len(v):
        if not v[i] > vs:
            i += 1
            continue
        s, passed = i, False
        while i < len(v) and v[i] > vs:
            passed = passed or v[i] > vc
            i += 1
        end = i if i < len(v) else len(v) - 1
        if passed and end - s >= min_samples:
            out.append((s, end))
    return vc, vs, out


def events(extra):  # --raw: the two thresholds alone, which oracle_events computes
    r = run(["events", V, "--raw"] + extra)
    if not ok(r, "events %s" % " ".join(extra)):
        return None, r
    return [(int(e["start"]), int(e["end"])) for e in rows(r.stdout)], r


base, _ = events([])
vc0, vs0, want0 = oracle_events(v)
check(base == want0, "events (defaults): the two-stage threshold's events %s (got %s)" % (want0, base))
check(base is not None and len(base) == 6, "events (defaults): the 6 planted slips found")
got, r = events(["--coarse", "3"])
vc, vs, want = oracle_events(v, coarse=3.0)
check(got == want, "events --coarse 3: events of v_c = 3 %s (got %s)" % (want, got))
check(got is not None and len(got) == 5 and (400, 410) not in got and not any(s == 400 for s, _ in got),
      "events --coarse 3: the slip peaking at 2.5 no longer passes v_c (%s)" % got)
check("coarse threshold 3," in r.stderr and "start threshold %s" % repr(vs)[:6] in r.stderr,
      "events --coarse 3: thresholds on stderr (v_c 3, v_s %.6g): %r" % (vs, r.stderr.strip()))
got, r = events(["--min-samples", "5"])
_, _, want = oracle_events(v, min_samples=5)
check(got == want and len(got) == 5, "events --min-samples 5: the 2-sample slip dropped %s (got %s)" % (want, got))
check(got is not None and not any(s == 220 for s, _ in got), "events --min-samples 5: no event at 220")
got, _ = events(["--min-samples", "13"])
_, _, want = oracle_events(v, min_samples=13)
check(got == want and all(e - s >= 13 for s, e in got) and len(got) < 5,
      "events --min-samples 13: only slips of 13+ samples %s (got %s)" % (want, got))

# Without --raw (issue 16.4) the slips at 400 and 430 are one: the drive regains almost
# nothing in the 20 samples between them.
r = run(["events", V])
got = [(int(e["start"]), int(e["end"])) for e in rows(r.stdout)] if r.returncode == 0 else None
check(got == sorted([e for e in want0 if e[0] not in (400, 430)] + [(400, 438)]),
      "events (defaults): the slips at 400 and 430 merged into (400, 438) (got %s)" % got)

# ---- epoch ----------------------------------------------------------------------------------
EV = path("events.csv")
r = run(["events", V, "--raw", "--out", EV])
ok(r, "events --out")
ev = [(int(e["start"]), int(e["end"]), float(e["size"])) for e in csv.DictReader(open(EV))]
series = [math.sin(0.021 * t) * 3 + 0.01 * t + (0.8 if any(s - 6 <= t < s for s, _, _ in ev) else 0.0)
          for t in range(N)]
SER = write_column("series.csv", "m", series)
A, B = 25, 32


def oracle_epoch(keep_prev=False, excl_next=False, select=None):
    used, excluded = [], []
    for i, (s, e, _) in enumerate(ev):
        if select is not None and i not in select:
            continue
        if s < A:
            excluded.append((i, "off_start"))
        elif s + B >= N:
            excluded.append((i, "off_end"))
        elif not keep_prev and i > 0 and ev[i - 1][1] > s - A:
            excluded.append((i, "into_previous"))
        elif excl_next and i + 1 < len(ev) and ev[i + 1][0] <= s + B:
            excluded.append((i, "into_next"))
        else:
            used.append(s)
    means = [sum(series[s + o] for s in used) / len(used) if used else None for o in range(-A, B + 1)]
    return used, excluded, means


def epoch(extra, what):
    exf = path("excluded.csv")
    r = run(["epoch", SER, "--events", EV, "--before", str(A), "--after", str(B), "--excluded", exf] + extra)
    if not ok(r, what):
        return None, None, r
    ex = [(int(e["event"]), e["reason"]) for e in csv.DictReader(open(exf))]
    return rows(r.stdout), ex, r


def same_epoch(got, ex, want, what, group="0"):
    used, excluded, means = want
    g = [row for row in got if row["group"] == group]
    check(len(g) == A + B + 1 and all(int(row["n"]) == len(used) for row in g),
          "%s: group %s averages %d events over %d offsets" % (what, group, len(used), A + B + 1))
    bad = sum(not close(float(row["mean"]), m, 1e-12) for row, m in zip(g, means))
    check(bad == 0, "%s: group %s means are the event-aligned averages (%d differ)" % (what, group, bad))
    if ex is not None:
        check(ex == excluded, "%s: excluded %s (got %s)" % (what, excluded, ex))


# planted slips 400 (ends ~410) and 430: the window of 430 (-25) runs back into the previous
# slip, the window of 400 (+32) reaches the next start
got, ex, _ = epoch([], "epoch (defaults)")
want = oracle_epoch()
if got:
    same_epoch(got, ex, want, "epoch (defaults)")
    check(any(reason == "into_previous" for _, reason in ex), "epoch (defaults): an into_previous exclusion exists")
got, ex, _ = epoch(["--keep-into-previous"], "epoch --keep-into-previous")
wantk = oracle_epoch(keep_prev=True)
if got:
    same_epoch(got, ex, wantk, "epoch --keep-into-previous")
    check(len(wantk[0]) == len(want[0]) + 1, "epoch --keep-into-previous: one more event averaged (%d vs %d)"
          % (len(wantk[0]), len(want[0])))
got, ex, _ = epoch(["--exclude-into-next"], "epoch --exclude-into-next")
wantn = oracle_epoch(excl_next=True)
if got:
    same_epoch(got, ex, wantn, "epoch --exclude-into-next")
    check(any(reason == "into_next" for _, reason in ex) and len(wantn[0]) < len(want[0]),
          "epoch --exclude-into-next: the slip before 430 dropped as into_next (%s)" % ex)
# --size-edges: groups [E0, E1), [E1, E2] by the events' size column
sizes = sorted(s for _, _, s in ev)
E = [sizes[0], (sizes[2] + sizes[3]) / 2, sizes[-1]]
edges = ",".join(repr(e) for e in E)
got, ex, r = epoch(["--size-edges", edges, "--keep-into-previous"], "epoch --size-edges")
if got:
    same_epoch(got, None, wantk, "epoch --size-edges", "0")
    for k in (0, 1):
        sel = {i for i, (_, _, s) in enumerate(ev)
               if (E[k] <= s < E[k + 1]) or (k == 1 and s == E[2])}
        same_epoch(got, None, oracle_epoch(keep_prev=True, select=sel), "epoch --size-edges %s" % edges, str(k + 1))
    check(set(row["group"] for row in got) == {"0", "1", "2"}, "epoch --size-edges: groups 0, 1, 2")
    check("group 1 [" in r.stderr and "group 2 [" in r.stderr, "epoch --size-edges: groups named on stderr")

# --level and --bootstrap on the AUC rows: DeLong interval auc -+ z((1+P)/2) se (clipped to
# [0, 1]); the bootstrap interval = the (1-P)/2, (1+P)/2 quantiles of the replicates.
auc = {}
for level in ("0.95", "0.5"):
    for boot in ("0", "200"):
        out = path("auc_%s_%s.csv" % (level, boot))
        r = run(["epoch", SER, "--events", EV, "--before", str(A), "--after", str(B), "--auc-horizon", "10",
                 "--auc-out", out, "--level", level, "--bootstrap", boot, "--seed", "3"])
        if ok(r, "epoch --level %s --bootstrap %s" % (level, boot)):
            auc[(level, boot)] = rows(open(out).read())[0]
if len(auc) == 4:
    for level in ("0.95", "0.5"):
        a = auc[(level, "0")]
        zz = z((1 + float(level)) / 2)
        av, se = float(a["auc"]), float(a["std_error"])
        check(close(float(a["ci_low"]), max(0.0, av - zz * se)) and close(float(a["ci_high"]), min(1.0, av + zz * se)),
              "epoch --level %s: DeLong interval auc -+ %.6g se = [%s, %s]" % (level, zz, a["ci_low"], a["ci_high"]))
        check(a["boot_low"] == "" and a["boot_high"] == "", "epoch --level %s without --bootstrap: no bootstrap interval" % level)
        b = auc[(level, "200")]
        check(b["boot_low"] != "" and float(b["boot_low"]) <= float(b["boot_high"]),
              "epoch --bootstrap 200 --level %s: a bootstrap interval [%s, %s]" % (level, b["boot_low"], b["boot_high"]))
        check(b["auc"] == a["auc"] and b["ci_low"] == a["ci_low"], "epoch --bootstrap: the AUC and DeLong interval unchanged")
    w95 = float(auc[("0.95", "0")]["ci_high"]) - float(auc[("0.95", "0")]["ci_low"])
    w50 = float(auc[("0.5", "0")]["ci_high"]) - float(auc[("0.5", "0")]["ci_low"])
    check(w50 < w95, "epoch --level 0.5: a narrower band than 0.95 (%.6g < %.6g)" % (w50, w95))
    b95, b50 = auc[("0.95", "200")], auc[("0.5", "200")]
    check(float(b95["boot_low"]) <= float(b50["boot_low"]) <= float(b50["boot_high"]) <= float(b95["boot_high"])
          and (float(b50["boot_high"]) - float(b50["boot_low"])) < (float(b95["boot_high"]) - float(b95["boot_low"])),
          "epoch --bootstrap: the 50% bootstrap interval lies inside the 95% one (same seed, same replicates)")
    out = path("auc_seed.csv")
    r = run(["epoch", SER, "--events", EV, "--before", str(A), "--after", str(B), "--auc-horizon", "10",
             "--auc-out", out, "--bootstrap", "200", "--seed", "3"])
    if ok(r, "epoch --bootstrap again"):
        c = rows(open(out).read())[0]
        check(c["boot_low"] == b95["boot_low"] and c["boot_high"] == b95["boot_high"],
              "epoch --bootstrap: same seed, same interval")
r = run(["epoch", SER, "--events", EV, "--before", "3", "--after", "3", "--level", "0"])
check(r.returncode == 2 and "--level" in r.stderr, "epoch --level 0 refused as a usage error (%r)" % r.stderr)

print("%d failures" % len(failures))
sys.exit(1 if failures else 0)
