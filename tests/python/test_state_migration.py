"""FMU states of older versions still load: version 1 (before activation dynamics and the
thesis options; written by commit 2fb21bf) and version 3 (before forceVelocityLaw and
pennation; commit 8f4444a), each with that FMU's own continuation of the run
(fixtures/make_state_v1.py). The current FMU, loading the old state, gets the thesis'
force-velocity law and no pennation and continues as the old FMU did, within the
integrator's tolerance: not to the bit, since the laws' `exp` is the project's own since
issue 18 (within 1 ulp of libm's; docs/batched.md; 2.6e-14 relative then) and the
tolerance became one in force at issue 18's fifth stop (LM's error budget divided by the
tendon's slope at F0, docs/solver.md): 1.5e-9 of the largest tendon force seen, 8.2e-9 of
the largest fibre speed, at the states' relativeTolerance 1e-8."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import pytest
from fmpy.fmi1 import FMICallException

import hillfmu
from fixtures.make_state_v1 import OUTS, inputs

FIX = Path(__file__).resolve().parent / "fixtures"


def version_of(path: str) -> str:
    return "fmi2" if "/fmi2/" in path else "fmi3"


@pytest.mark.parametrize("tag", ["v1", "v3"])
def test_old_state_continues_as_the_old_fmu_did(fmu_path, tag):
    fmi_version = version_of(fmu_path)
    blob = (FIX / f"state_{tag}_{fmi_version}.bin").read_bytes()
    with open(FIX / f"state_{tag}_{fmi_version}_continuation.csv") as f:
        expected = [{k: float(v) for k, v in row.items()} for row in csv.DictReader(f)]
    with hillfmu.Instance(fmu_path) as m:
        # a configuration the old state must replace: law 2 with pennation
        m.initialize(params={"forceVelocityLaw": 2, "pennationAngleAtOptimal": 0.2})
        m.set_state(m.deserialize(blob))
        # older states carry neither: they load with law 1 and no pennation
        assert m.get("forceVelocityLaw")["forceVelocityLaw"] == 1
        assert m.get("pennationAngleAtOptimal")["pennationAngleAtOptimal"] == 0.0
        assert m.get("pennationAngle")["pennationAngle"] == 0.0
        # the v1 state's parameters came with it
        assert m.get("tendonSlackLength")["tendonSlackLength"] == 0.0615
        assert m.get("activationDynamics")["activationDynamics"] == 1
        rtol = m.get("relativeTolerance")["relativeTolerance"]
        assert rtol == 1e-8
        scale, diff = {}, {}
        for j, k in enumerate(range(100, 200)):
            L, Ld = inputs(k)
            m.set(totalLength=L, totalLengthRate=Ld)
            m.do_step(k * 1e-3, 1e-3)
            got = m.get(*OUTS)
            for o in OUTS:
                x, y = got[o], expected[j][o]
                assert np.isfinite(x), (k, o, x)
                scale[o] = max(scale.get(o, 0.0), abs(y))
                diff[o] = max(diff.get(o, 0.0), abs(x - y))
        # each output within 10 relativeTolerance of its largest value in the run (at most
        # 8.2e-9 seen, the fibre speed), the integrator's budget for a different step sequence
        for o in OUTS:
            assert diff[o] <= 10 * rtol * scale[o], (o, diff[o], scale[o])


def test_a_corrupted_old_state_is_refused(fmu_path):
    fmi_version = version_of(fmu_path)
    blob = bytearray((FIX / f"state_v1_{fmi_version}.bin").read_bytes())
    blob[40] ^= 0xFF  # inside the payload: the CRC no longer matches
    with hillfmu.Instance(fmu_path) as m:
        m.initialize()
        with pytest.raises(FMICallException):
            m.deserialize(bytes(blob))
