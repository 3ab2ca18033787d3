"""Static checks of both FMUs: fmpy's validator, fmutool -check, the declared interface."""

import os
import subprocess
import sys
from pathlib import Path

import pytest
from fmpy.validation import validate_fmu

import hillfmu

BIN = Path(sys.executable).parent

# docs/model.md section 3: the fixed names masters and scripts rely on
INTERFACE = {
    "totalLength": "input", "totalLengthRate": "input", "activation": "input",
    "excitation": "input",
    "tendonForce": "output", "muscleLength": "output", "tendonLength": "output",
    "muscleActivation": "output",
    "muscleVelocity": "local", "tendonVelocity": "local", "activeForce": "local",
    "passiveForce": "local", "dampingForce": "local",
    "tendonModel": "parameter", "relativeTolerance": "parameter",
    "maxIsometricForce": "parameter", "optimalMuscleLength": "parameter",
    "tendonSlackLength": "parameter", "tendonStrainAtMaxForce": "parameter",
    "tendonShapeFactor": "parameter", "maxContractionVelocity": "parameter",
    "hillCurvature": "parameter", "forceLengthCenter": "parameter",
    "forceLengthWidth": "parameter", "passiveC1": "parameter", "passiveC2": "parameter",
    "activationDynamics": "parameter", "activationTimeConstant": "parameter",
    "deactivationTimeConstant": "parameter",
    "initialization": "parameter", "initialTendonForce": "parameter",
    "rigidTendonLength": "parameter", "clutchLaw": "parameter",
}


def test_fmpy_validate_api(fmu_path):
    problems = validate_fmu(fmu_path)
    assert problems == [], "fmpy.validation.validate_fmu found:\n" + "\n".join(problems)


def test_fmpy_validate_cli(fmu_path):
    r = subprocess.run([str(BIN / "fmpy"), "validate", fmu_path], capture_output=True, text=True,
                       timeout=120)
    out = r.stdout + r.stderr
    assert r.returncode == 0, out
    assert "No problems found" in out, out


def test_fmutool_check(fmu_path):
    r = subprocess.run([str(BIN / "fmutool"), "-input", fmu_path, "-check"], capture_output=True,
                       text=True, timeout=300, env={**os.environ, "NO_COLOR": "1"})
    out = r.stdout + r.stderr
    errors = [l for l in out.splitlines() if "ERROR" in l or "FATAL" in l or "CRITICAL" in l]
    assert r.returncode == 0, f"fmutool -check exit {r.returncode}:\n{out}"
    assert not errors, "fmutool -check reported:\n" + "\n".join(errors)
    assert "compliant" in out, out


def test_interface(fmu_path):
    md = hillfmu.model_description(fmu_path)
    assert md.coSimulation is not None, "no Co-Simulation interface"
    assert md.coSimulation.modelIdentifier == "HillMuscle"
    assert md.fmiVersion.startswith("2" if "fmi2" in fmu_path else "3")
    by_name = {v.name: v for v in md.modelVariables}
    for name, causality in INTERFACE.items():
        assert name in by_name, f"variable {name} missing"
        assert by_name[name].causality == causality, (name, by_name[name].causality)
    assert md.coSimulation.canGetAndSetFMUstate
    assert md.coSimulation.canSerializeFMUstate
    # tendonForce depends directly on totalLength (docs/model.md section 3)
    outputs = {u.variable.name: u for u in md.outputs}
    assert set(outputs) == {"tendonForce", "muscleLength", "tendonLength", "muscleActivation",
                            "pennationAngle"}
    deps = outputs["tendonForce"].dependencies
    assert deps is not None, "tendonForce declares no dependencies"
    assert "totalLength" in {d.name for d in deps}, [d.name for d in deps]


def test_start_values_match_contract(fmu_path):
    """docs/model.md section 2 defaults (C1, C2 are the project's choice)."""
    md = hillfmu.model_description(fmu_path)
    by_name = {v.name: v for v in md.modelVariables}
    expected = dict(maxIsometricForce=289.0, optimalMuscleLength=0.123, tendonSlackLength=0.01845,
                    tendonStrainAtMaxForce=0.053, tendonShapeFactor=3.0,
                    maxContractionVelocity=1.23, hillCurvature=0.25, forceLengthCenter=0.123,
                    forceLengthWidth=0.025125, totalLength=0.14145, totalLengthRate=0.0,
                    activation=0.0)
    for name, value in expected.items():
        assert float(by_name[name].start) == pytest.approx(value, rel=1e-12), name
    assert int(by_name["tendonModel"].start) == 1
