"""The runnable snippets of docs/external-masters.md ("The muscle in four hosts"), run as
a user would paste them: each Python block in its own interpreter (this venv), the shell
block with bash, from the repository root. Each Python snippet asserts its own physical
check (the tendon force settles at F0 within 2 %); the shell one is checked here against
the FMU's own maxIsometricForce (an unpennated muscle with a rigid tendon at a = 1 and
the slack length LMopt + LTs sits at the force-length optimum: it carries F0)."""

import csv
import os
import re
import subprocess
import sys

import fmpy
import pytest

from conftest import FMU_DIR, _require

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
DOC = os.path.join(ROOT, "docs", "external-masters.md")


def snippets():
    text = open(DOC).read()
    out = {}
    for lang, body in re.findall(r"```(python|sh)\n(.*?)```", text, re.S):
        m = re.match(r"# snippet: (\S+)\n", body)
        if m:
            out[m.group(1)] = (lang, body)
    return out


def test_the_doc_has_the_four_hosts():
    assert sorted(snippets()) == ["cosim", "fmpy-cs", "fmpy-me", "pathsim"]


@pytest.mark.parametrize("name", ["fmpy-cs", "fmpy-me", "pathsim"])
def test_python_snippet_runs(name):
    _require(FMU_DIR / "fmi2" / "HillMuscle.fmu")
    lang, body = snippets()[name]
    r = subprocess.run([sys.executable, "-c", body], cwd=ROOT, capture_output=True,
                       text=True, timeout=300)
    assert r.returncode == 0, r.stdout + r.stderr
    assert "FT(0.5 s)" in r.stdout


def test_cosim_snippet_runs():
    path = _require(FMU_DIR / "fmi2" / "Gait10dof18musc.fmu")
    out = os.path.join(ROOT, "target", "snippet-cosim.csv")
    if os.path.exists(out):
        os.remove(out)
    lang, body = snippets()["cosim"]
    r = subprocess.run(["bash", "-e", "-c", body], cwd=ROOT, capture_output=True, text=True,
                       timeout=900)
    assert r.returncode == 0, r.stdout + r.stderr
    md = fmpy.read_model_description(str(path))
    f0 = {v.name: float(v.start) for v in md.modelVariables
          if v.name.endswith(".maxIsometricForce")}
    last = list(csv.DictReader(open(out)))[-1]
    for side in ("r", "l"):
        ft = float(last[f"hamstrings_{side}.tendonForce"])
        assert abs(ft - f0[f"hamstrings_{side}.maxIsometricForce"]) < 1e-6 * ft, (side, ft)
