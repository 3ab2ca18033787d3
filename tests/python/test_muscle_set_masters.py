"""The muscle-set FMU (Gait10dof18musc) and HillMuscle with activation dynamics in three
masters: fmpy, ecospy and the project's cosim. One FMU with constant inputs, so every
master must give the same tendon forces (the FMU is the same code; only the master's
bookkeeping differs)."""

from __future__ import annotations

import json
import subprocess
import sys

import fmpy
import numpy as np
import pytest

from conftest import FMU_DIR, VERSIONS, _require
from test_external_masters import _need_module, cosim_binary

STOP, H = 0.2, 1e-3

# (FMU, start values, recorded outputs)
CASES = {
    "Gait10dof18musc": ({"soleus_r.activation": 1.0, "vasti_l.activationDynamics": 2,
                         "vasti_l.excitation": 1.0, "rect_fem_r.tendonModel": 2,
                         "rect_fem_r.activation": 0.5},
                        ["soleus_r.tendonForce", "vasti_l.tendonForce",
                         "vasti_l.muscleActivation", "rect_fem_r.tendonForce"]),
    "HillMuscle": ({"activationDynamics": 2, "excitation": 1.0, "activation": 0.3},
                   ["tendonForce", "muscleActivation"]),
}

ECOS = r"""
import json, sys
from ecospy import EcosLib, EcosSimulation, EcosSimulationStructure
path, starts, outs, stop, h = json.loads(sys.argv[1])
EcosLib.set_log_level("warn")
rows = {n: [] for n in ["time"] + outs}
with EcosSimulationStructure() as ss:
    ss.add_model("m", path)
    ss.add_parameter_set("initial", {f"m::{k}": (int(v) if isinstance(v, int) else float(v))
                                      for k, v in starts.items()})
    with EcosSimulation(structure=ss, step_size=h) as sim:
        if not sim.init(0.0, "initial"):
            raise RuntimeError(EcosLib.get_last_error())
        def record(t):
            rows["time"].append(t)
            for n in outs:
                rows[n].append(sim.get_real(f"m::{n}"))
        record(0.0)
        for k in range(round(stop / h)):
            sim.step()
            record((k + 1) * h)
print(json.dumps(rows))
"""


def fmpy_run(path, starts, outs):
    r = fmpy.simulate_fmu(path, fmi_type="CoSimulation", stop_time=STOP, step_size=H,
                          output_interval=H, start_values=starts, output=outs)
    return {n: np.asarray(r[n]) for n in ["time"] + outs}


# ecospy 0.7.2 has no property for Enumeration variables ("No int property
# m::activationDynamics found"), so tendonModel and activationDynamics cannot be set from
# it: its runs keep those at their start values (none, elastic).
ENUMS = ("tendonModel", "activationDynamics")


@pytest.mark.parametrize("version", VERSIONS)
@pytest.mark.parametrize("model", sorted(CASES))
def test_ecospy_gives_fmpys_forces(model, version):
    _need_module("ecospy")
    path = _require(FMU_DIR / version / f"{model}.fmu")
    starts, outs = CASES[model]
    starts = {k: v for k, v in starts.items() if k.split(".")[-1] not in ENUMS}
    ref = fmpy_run(path, starts, outs)
    p = subprocess.run([sys.executable, "-c", ECOS, json.dumps([path, starts, outs, STOP, H])],
                       capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr[-2000:]
    got = {k: np.asarray(v) for k, v in json.loads(p.stdout.strip().splitlines()[-1]).items()}
    assert len(got["time"]) == len(ref["time"])
    for n in outs:
        assert np.max(np.abs(got[n] - ref[n])) <= 1e-9 * max(1.0, np.max(np.abs(ref[n]))), n
    assert np.max(ref[outs[0]]) > 1.0, "the muscle produced force"


@pytest.mark.parametrize("version", VERSIONS)
@pytest.mark.parametrize("model", sorted(CASES))
def test_cosim_gives_fmpys_forces(model, version, tmp_path):
    path = _require(FMU_DIR / version / f"{model}.fmu")
    starts, outs = CASES[model]
    ref = fmpy_run(path, starts, outs)
    out = tmp_path / "out.csv"
    cmd = [cosim_binary(), "simulate", path, "--stop-time", str(STOP), "--step", str(H),
           "--outputs", ",".join(outs), "--output", str(out), "--no-progress"]
    for k, v in starts.items():
        cmd += ["--set", f"{k}={v}"]
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    got = np.genfromtxt(out, delimiter=",", names=True)
    assert len(got) == len(ref["time"])
    for n in outs:
        col = got[n.replace(".", "")] if n.replace(".", "") in got.dtype.names else got[n]
        assert np.max(np.abs(col - ref[n])) <= 1e-9 * max(1.0, np.max(np.abs(ref[n]))), n
