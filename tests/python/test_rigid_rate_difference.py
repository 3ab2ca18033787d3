"""A master that sets only totalLength (docs/fmi.md, "Masters that give only
totalLength"): dL/dt is the backward difference of totalLength between the last two
communication points, in rigid mode for the force and in elastic mode to extrapolate L
inside the step; once totalLengthRate is set, the given rate wins. fmpy's plain
`simulate_fmu` with only totalLength in its input lands within 1 % F0 of the run with
the exact rate."""

import math

import pytest

import reference as R
from hillfmu import Instance, model_description


def _params(path):
    return R.Params.from_model_description(model_description(path))


@pytest.mark.parametrize("h", [1e-3, 1e-2])
def test_rigid_rate_from_backward_difference(fmu_path, h):
    p = _params(fmu_path)
    ref = R.Muscle(p)
    L0 = p.LMopt + p.LTs
    amp, w = 0.02 * p.LMopt, 2 * math.pi
    with Instance(fmu_path) as inst:
        inst.enter_init()
        inst.set(tendonModel=2, activation=1.0, totalLength=L0)
        inst.exit_init()
        L_prev, t = L0, 0.0
        worst = 0.0
        for k in range(1, int(round(0.5 / h))):
            inst.do_step(t, h)
            t = k * h
            L = L0 + amp * math.sin(w * t)
            inst.set(totalLength=L)
            expected = ref.outputs_rigid(L, (L - L_prev) / h, 1.0)
            got = inst.get("tendonForce", "muscleVelocity", "muscleLength")
            assert got["muscleVelocity"] == pytest.approx((L - L_prev) / h, rel=1e-12, abs=1e-15)
            assert got["muscleLength"] == pytest.approx(L - p.LTs, rel=0, abs=1e-15)
            worst = max(worst, abs(got["tendonForce"] - expected["tendonForce"]) / p.F0)
            L_prev = L
        assert worst <= 1e-12, f"rigid FT with difference rate: max |dFT|/F0 = {worst:.3e}"


def test_given_rate_overrides_difference(fmu_path):
    p = _params(fmu_path)
    L0 = p.LMopt + p.LTs
    with Instance(fmu_path) as inst:
        inst.enter_init()
        inst.set(tendonModel=2, activation=1.0, totalLength=L0)
        inst.exit_init()
        inst.do_step(0.0, 1e-3)
        inst.set(totalLength=L0 + 1e-4)  # difference rate would be 0.1 m/s
        assert inst.get("muscleVelocity")["muscleVelocity"] == pytest.approx(0.1, rel=1e-9)
        inst.set(totalLengthRate=-0.05)
        assert inst.get("muscleVelocity")["muscleVelocity"] == -0.05


@pytest.mark.parametrize("tendon", [1, 2])
@pytest.mark.parametrize("law", [1, 2])
def test_fmpy_plain_route_without_rate_is_within_one_percent(fmu_path, tendon, law):
    import fmpy
    import numpy as np
    p = _params(fmu_path)
    h, T = 1e-3, 1.0
    t = np.arange(0.0, T + h / 2, h)
    L0, A, w = p.LMopt + p.LTs, 0.05 * p.LMopt, 2 * math.pi
    L = L0 - A * np.cos(w * t)
    Ld = A * w * np.sin(w * t)
    start = {"activation": 1.0, "tendonModel": tendon, "forceVelocityLaw": law,
             "relativeTolerance": 1e-8, "totalLength": L0 - A}

    def run(signals):
        sig = np.array(list(zip(t, *signals.values())),
                       dtype=[("time", float)] + [(k, float) for k in signals])
        r = fmpy.simulate_fmu(fmu_path, fmi_type="CoSimulation", stop_time=T,
                              output_interval=h, start_values=start, input=sig,
                              output=["tendonForce"])
        return r["tendonForce"]

    exact = run({"totalLength": L, "totalLengthRate": Ld})
    plain = run({"totalLength": L})
    err = np.max(np.abs(exact - plain)) / p.F0
    # measured: 2.6e-4 (law 1) / 3.1e-4 (law 2) elastic, 5.0e-4 / 9.7e-4 rigid; before
    # the estimate the elastic run held L inside the step: 6.2 % / 6.7 % F0
    assert err <= 0.01, f"max |dFT|/F0 = {err:.3e}"
    assert np.max(np.abs(exact)) > 0.5 * p.F0, "the muscle carried force"


def test_rate_estimate_is_logged_once_and_a_given_rate_ends_it(fmu_path):
    p = _params(fmu_path)
    L0 = p.LMopt + p.LTs
    with Instance(fmu_path, logging_on=True) as inst:
        inst.enter_init()
        inst.set(activation=1.0, totalLength=L0)
        inst.exit_init()
        for k in range(5):
            inst.do_step(k * 1e-3, 1e-3)
            inst.set(totalLength=L0 + 1e-4 * (k + 1))
        notes = [m for m in inst.messages if "totalLengthRate has not been set" in m[2]]
        assert len(notes) == 1, inst.messages
        # the estimate is 0.1 m/s now; a given rate of 0 replaces it: the step holds L
        # (with the estimate L would end 1e-4 m longer)
        inst.set(totalLengthRate=0.0)
        inst.do_step(5e-3, 1e-3)
        assert inst.get("totalLength")["totalLength"] == pytest.approx(L0 + 5e-4, abs=1e-15), \
            "the given rate (0) is used, not the estimate"
