"""The experiments' SSP packages (target/ssp/NAME.ssp from `cargo run --release -p
package`) in three external masters -- ecospy, libcosimpy (FMI 2 only) and
fmpy.ssp.simulate_ssp (FMI 2 only) -- against cosim running the same package; and the
packages valid against the SSP 1.0 schemas.  Figures and reasoning: docs/ssp.md.

Coupling schemes.  cosim: the package's scheme (cosim's annotation; Jacobi or
Gauss-Seidel in component order), connected inputs extrapolated with the connection's
rate where the annotation gives one, outputs re-read after the inputs are updated.
ecos and libcosim: fixed-step Jacobi, handing on the outputs read right after each
doStep.  fmpy.ssp: fixed-step Jacobi, its connectors copied after all components have
stepped.  Systems without connections (isometric, sinusoid) leave nothing to the scheme:
every master must give cosim's numbers to rounding.  Coupled systems (isotonic,
curl-dynamic: Gauss-Seidel with rates in cosim) differ by a coupling error that
vanishes with the step; the tolerance is the measured figure with a margin of 1.5.

Not run (a master cannot express the experiment; docs/ssp.md): biceps-curl and
twitch-elastic-rigid in ecos and libcosim (neither sets FMI enumerations: Limb's
motionMode = 2 and HillMuscle's tendonModel = 2 stay at their defaults), and
twitch-elastic-rigid (one FMI 3 FMU) in libcosim and fmpy (FMI 2 only).
"""

from __future__ import annotations

import importlib.util
import json
import os
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest

from conftest import REPO
from test_external_masters import cosim_binary

SSP_DIR = REPO / "target" / "ssp"
RUNNER = Path(__file__).resolve().parent / "external" / "run_ssp.py"
NS = {"ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
      "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
      "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
      "cosim": "https://hillmuscle.github.io/ssp/cosim/1.0"}
SYSTEMS = ("biceps-curl", "isotonic", "isometric", "curl-dynamic", "sinusoid",
           "twitch-elastic-rigid")

# max |dFT| in N over all muscles of the system, per master (docs/ssp.md, table).
# Uncoupled systems: rounding (isometric); the sinusoid's moving lengths, fed with the
# masters' different roundings of time, can move the integrator's step decisions: the
# difference is then far inside the tolerance (1e-6 F0 = 2.9e-4 N per step) but above
# rounding; the test's bound is the measured x 1.5 (docs/ssp.md).  Coupled: the measured coupling difference
# x 1.5.
ROUNDING = 1e-9
TOL = {
    "ecos": {"isotonic": 3.6, "isometric": ROUNDING, "curl-dynamic": 0.17,
             "sinusoid": 7.0e-9},
    "libcosim": {"isotonic": 6.1, "isometric": ROUNDING, "curl-dynamic": 0.23,
                 "sinusoid": 9.4e-9},
    "fmpy": {"biceps-curl": 0.34, "isotonic": 18.6, "isometric": ROUNDING,
             "curl-dynamic": 0.23, "sinusoid": 9.4e-9},
}
CASES = [(m, s) for m in TOL for s in TOL[m]]
MODULES = {"ecos": "ecospy", "libcosim": "libcosimpy", "fmpy": "fmpy"}


def _missing(msg: str):
    if os.environ.get("HILLMUSCLE_REQUIRE_FMU"):
        pytest.fail(msg + " (HILLMUSCLE_REQUIRE_FMU is set)", pytrace=False)
    pytest.skip(msg)


def package(name: str) -> Path:
    p = SSP_DIR / f"{name}.ssp"
    if not p.is_file():
        _missing(f"{p} does not exist: build it with `cargo run --release -p package`")
    return p


class Package:
    """What the test needs from a package, read with lxml (not with cosim)."""

    def __init__(self, path: Path):
        from lxml import etree
        with zipfile.ZipFile(path) as z:
            ssd = etree.fromstring(z.read("SystemStructure.ssd"))
            s = ssd.find("ssd:System/ssd:Annotations/ssc:Annotation/cosim:Settings", NS)
            self.step = float(s.get("step"))
            de = ssd.find("ssd:DefaultExperiment", NS)
            self.stop = float(de.get("stopTime"))
            self.record = [r.get("variable") for r in s.findall("cosim:Record", NS)]
            self.forces = [v for v in self.record if v.endswith(".tendonForce")]
            self.tables = {}
            for t in s.findall("cosim:InputTable", NS):
                self.tables.update(_csv(z.read(t.get("source")).decode()))
            self.f0 = {}
            for c in ssd.findall("ssd:System/ssd:Elements/ssd:Component", NS):
                self.f0[c.get("name")] = _f0(z, c)


def _csv(text: str) -> dict:
    lines = [ln for ln in text.splitlines() if ln.strip() and not ln.startswith("#")]
    names = [h.strip().strip('"') for h in lines[0].split(",")]
    data = np.array([[float(x) for x in ln.split(",")] for ln in lines[1:]])
    return {("time" if j == 0 else n): data[:, j].tolist() for j, n in enumerate(names)}


def _f0(z: zipfile.ZipFile, comp) -> float | None:
    """maximumIsometricForce: the component's parameter set, else the FMU's start."""
    from lxml import etree
    for b in comp.findall("ssd:ParameterBindings/ssd:ParameterBinding", NS):
        ps = etree.fromstring(z.read(b.get("source")))
        for p in ps.findall("ssv:Parameters/ssv:Parameter", NS):
            if p.get("name") == "maxIsometricForce":
                return float(p[0].get("value"))
    import io
    with zipfile.ZipFile(io.BytesIO(z.read(comp.get("source")))) as fmu:
        md = etree.fromstring(fmu.read("modelDescription.xml"))
    for v in md.iter("ScalarVariable"):
        if v.get("name") == "maxIsometricForce":
            return float(v[0].get("start"))
    return None


_CACHE: dict = {}


def run_cosim(name: str, tmp: Path) -> dict:
    if name not in _CACHE:
        out = tmp / f"{name}_cosim.csv"
        r = subprocess.run([cosim_binary(), "run", str(package(name)), "--output", str(out),
                            "--no-progress"], capture_output=True, text=True, timeout=300)
        assert r.returncode == 0, r.stderr
        c = np.genfromtxt(out, delimiter=",", names=True, deletechars="")
        _CACHE[name] = {n: np.asarray(c[n]) for n in c.dtype.names}
    return _CACHE[name]


def run_master(master: str, name: str, pk: Package, tmp: Path) -> dict:
    tables, outputs = tmp / f"{name}_tables.json", tmp / f"{name}_outputs.json"
    tables.write_text(json.dumps(pk.tables))
    outputs.write_text(json.dumps(pk.forces))
    out = tmp / f"{name}_{master}.json"
    r = subprocess.run([sys.executable, str(RUNNER), master, str(package(name)), repr(pk.step),
                        repr(pk.stop), str(tables), str(outputs), str(out)],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, f"{master} on {name}: {r.stdout[-1500:]}\n{r.stderr[-1500:]}"
    return {k: np.asarray(v) for k, v in json.loads(out.read_text()).items()}


@pytest.fixture(scope="module")
def tmp(tmp_path_factory):
    return tmp_path_factory.mktemp("ssp")


@pytest.mark.parametrize("master,name", CASES)
def test_master_gives_cosims_tendon_forces(master, name, tmp, figures):
    if importlib.util.find_spec(MODULES[master]) is None:
        _missing(f"python package {MODULES[master]} is not installed")
    pk = Package(package(name))
    assert pk.forces, f"{name}: no tendonForce recorded"
    c = run_cosim(name, tmp)
    m = run_master(master, name, pk, tmp)
    n = len(m["time"])
    # the master's rows are the ends of the steps: cosim's rows 1..n
    assert n == round(pk.stop / pk.step) and len(c["time"]) == n + 1, (n, len(c["time"]))
    assert np.max(np.abs(m["time"] - c["time"][1:])) < 1e-9
    worst, rel = 0.0, 0.0
    for f in pk.forces:
        d = float(np.max(np.abs(m[f] - c[f][1:])))
        f0 = pk.f0[f.split(".")[0]]
        worst, rel = max(worst, d), max(rel, d / f0)
        assert np.max(np.abs(c[f])) > 1.0, f"{name}: {f} stays at zero"
    figures[f"ssp/{master}/{name}"] = {"max_dFT_N": worst, "max_dFT_over_F0": rel}
    assert worst <= TOL[master][name], (
        f"{master} vs cosim on {name}: max |dFT| = {worst:.4g} N > {TOL[master][name]}")


@pytest.mark.parametrize("name", SYSTEMS)
def test_package_is_valid_ssp_1_0(name):
    from fmpy.ssp.ssd import read_ssd
    # validates SystemStructure.ssd and every .ssv it binds against fmpy's SSP 1.0 schemas
    ssd = read_ssd(str(package(name)), validate=True)
    assert ssd.version == "1.0" and ssd.system.elements
