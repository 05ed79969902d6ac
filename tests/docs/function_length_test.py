"""No function over 80 lines in the library and the command line without a reason.

Issue 15's rule, checked on the tree: every C++ function (universal-ctags' span, from the
line with its name to its closing brace) in the source directories below is at most 80
lines, or a comment line starting `// Long function:` and giving the reason sits within
the 6 lines above its first line (a hot loop whose split measured slower, with the
number; a table of one row per key). Tests, benchmarks and fuzz harnesses are not held
to it. The check first proves it can fail: a planted 90-line function must be flagged,
and the same function with the comment must pass. Fails (does not skip) without ctags
under FORCESCAPE_REQUIRE_ORACLES=1.

    function_length_test.py SOURCE_ROOT
"""
import json
import os
import shutil
import subprocess
import sys
import tempfile

here = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(here, "..", "support"))
from require import missing_oracle  # noqa: E402

LIMIT = 80
LOOKBACK = 6
MARKER = "// Long function:"
DIRS = ["common", "topology", "io", "correlate", "imaging", "dem", "datasets_synthetic",
        "pipeline", "plot", "cli", "python/src"]

root = os.path.abspath(sys.argv[1])
ctags = shutil.which("ctags")
if ctags is None:
    missing_oracle("universal-ctags (apt-get install universal-ctags)")
probe = subprocess.run([ctags, "--version"], capture_output=True, text=True)
if "Universal Ctags" not in probe.stdout:
    missing_oracle("universal-ctags (the ctags on PATH is another one: %s)" % probe.stdout.split("\n")[0])


def long_functions(base, dirs):
    """(path, first line, lines, name) of every function over LIMIT lines without the marker."""
    args = [ctags, "--output-format=json", "--c++-kinds=f", "--fields=+ne", "-R", "--languages=C++",
            "-f", "-"] + dirs
    r = subprocess.run(args, capture_output=True, text=True, cwd=base)
    if r.returncode != 0:
        print("FAIL ctags: exit %d\n%s" % (r.returncode, r.stderr))
        sys.exit(1)
    found, lines_of = [], {}
    for row in r.stdout.splitlines():
        tag = json.loads(row)
        if "end" not in tag or tag.get("_type") != "tag":
            continue
        span = tag["end"] - tag["line"] + 1
        if span <= LIMIT:
            continue
        path = tag["path"]
        if path not in lines_of:
            with open(os.path.join(base, path), encoding="utf-8", errors="replace") as f:
                lines_of[path] = f.read().split("\n")
        text = lines_of[path]
        first = tag["line"] - 1  # 0-based index of the line with the name
        above = text[max(0, first - LOOKBACK):first + 1]
        if any(l.strip().startswith(MARKER) and len(l.strip()) > len(MARKER) + 3 for l in above):
            continue
        found.append((path, tag["line"], span, tag["name"]))
    return found


# The check can fail: a planted long function is found, and with its reason it is not.
body = "\n".join("  x += %d;" % i for i in range(LIMIT + 10))
with tempfile.TemporaryDirectory() as tmp:
    os.mkdir(os.path.join(tmp, "src"))
    planted = os.path.join(tmp, "src", "planted.cpp")
    with open(planted, "w") as f:
        f.write("int planted(int x) {\n%s\n  return x;\n}\n" % body)
    if [n for (_, _, _, n) in long_functions(tmp, ["src"])] != ["planted"]:
        print("FAIL the check did not flag a planted %d-line function" % (LIMIT + 13))
        sys.exit(1)
    with open(planted, "w") as f:
        f.write("%s a test of the check\nint planted(int x) {\n%s\n  return x;\n}\n" % (MARKER, body))
    if long_functions(tmp, ["src"]):
        print("FAIL the check flagged a planted long function that gives its reason")
        sys.exit(1)

dirs = [d for d in DIRS if os.path.isdir(os.path.join(root, d))]
missing = sorted(set(DIRS) - set(dirs))
if missing:
    print("FAIL source directories not found under %s: %s" % (root, ", ".join(missing)))
    sys.exit(1)
bad = long_functions(root, dirs)
for path, line, span, name in sorted(bad, key=lambda b: -b[2]):
    print("%s:%d: %s is %d lines (over %d) and gives no reason ('%s ...' within %d lines above it)"
          % (path, line, name, span, LIMIT, MARKER, LOOKBACK))
if bad:
    print("FAIL %d functions over %d lines without a reason" % (len(bad), LIMIT))
    sys.exit(1)
print("ok: no function over %d lines without a reason in %s" % (LIMIT, " ".join(dirs)))
