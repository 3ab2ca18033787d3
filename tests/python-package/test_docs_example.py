"""docs/python.md's example, run as written (in a temporary folder that links the
checkout's data/), with the installed hillmuscle."""

import os
import re

from conftest import REPO


def test_docs_example_runs(tmp_path, capsys):
    text = (REPO / "docs/python.md").read_text()
    section = text[text.index("## Example"):]
    code = re.search(r"```python\n(.*?)```", section, re.S).group(1)
    (tmp_path / "data").symlink_to(REPO / "data")
    cwd = os.getcwd()
    os.chdir(tmp_path)
    try:
        scope = {"__name__": "__docs_example__"}
        exec(compile(code, "docs/python.md", "exec"), scope)
    finally:
        os.chdir(cwd)
    out = capsys.readouterr().out
    assert "18 muscles:" in out and (tmp_path / "fmus/Leg.fmu").is_file()
    peaks = scope["peaks"]
    assert len(peaks) == 18 and (peaks["peak elastic"] > 0).all() and (peaks["peak rigid"] > 0).all()
    assert 0.95 * 289.0 < scope["twitch"].tendonForce.max() < 289.0
