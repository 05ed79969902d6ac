"""docs/python.md's worked example runs as written, on the real frame, and prints what the
page says it prints (its "Output" block, line for line)."""
import pathlib
import re
import subprocess
import sys

from conftest import ROOT, SHARED, need_data, need_module


def test_worked_example_runs_and_prints_what_the_docs_say(tmp_path):
    need_module("matplotlib", "python3-matplotlib")
    need_data("photoelastic/pegs2_step09/Step09-0001.jpg")
    text = (ROOT / "docs" / "python.md").read_text()
    section = text[text.index("## A worked example"):text.index("## The API")]
    code = re.search(r"```python\n(.*?)```", section, re.S).group(1)
    want = re.search(r"Output \(.*?\):\n\n```\n(.*?)```", section, re.S).group(1)
    code = code.replace('"../shared/data', '"' + str(SHARED))
    r = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True,
                       timeout=600)
    assert r.returncode == 0, r.stderr[-2000:]
    assert r.stdout.splitlines() == want.splitlines()
    for png in ("step09-diagram.png", "step09-tp.png"):
        assert (tmp_path / png).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", png
