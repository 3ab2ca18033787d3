"""FMI 2 input/output derivatives; FMI 3 output derivatives where declared."""

import numpy as np
import pytest
from fmpy.fmi1 import FMICallException

import cases
import hillfmu
import reference as R


def _run_with_input_derivative(inst, sched):
    vr_L = inst.vr["totalLength"]
    rows = []
    for k in range(sched.n_steps):
        inst.set(totalLength=sched.L[k], totalLengthRate=0.0, activation=sched.a[k])
        inst.fmu.setRealInputDerivatives([vr_L], [1], [float(sched.Ldot[k])])
        inst.do_step(float(sched.times[k]), float(sched.times[k + 1] - sched.times[k]))
        o = inst.outputs()
        rows.append([o[n] for n in R.OUTPUT_NAMES])
    return np.array(rows)


def _run_with_rate(inst, sched):
    rows = []
    for k in range(sched.n_steps):
        inst.set(totalLength=sched.L[k], totalLengthRate=sched.Ldot[k], activation=sched.a[k])
        inst.do_step(float(sched.times[k]), float(sched.times[k + 1] - sched.times[k]))
        o = inst.outputs()
        rows.append([o[n] for n in R.OUTPUT_NAMES])
    return np.array(rows)


@pytest.mark.parametrize("tendon_model", [1, 2])
def test_fmi2_input_derivative_equals_rate_input(fmi2_path, tendon_model):
    md = hillfmu.model_description(fmi2_path)
    assert md.coSimulation.canInterpolateInputs, \
        "FMI 2 FMU does not declare canInterpolateInputs (docs/model.md: rigid mode takes dL/dt " \
        "from input derivatives where a master gives only totalLength)"
    p, sched, _, _ = cases.reference_for("sine_foh_a1", fmi2_path)
    n = 200
    sub = R.Schedule(sched.times[:n + 1], sched.L[:n], sched.Ldot[:n], sched.a[:n])
    L0, Ld0, a0 = sub.init
    with hillfmu.Instance(fmi2_path) as a:
        a.initialize(dict(tendonModel=tendon_model),
                     dict(totalLength=L0, totalLengthRate=Ld0, activation=a0))
        with_rate = _run_with_rate(a, sub)
    with hillfmu.Instance(fmi2_path) as b:
        b.initialize(dict(tendonModel=tendon_model),
                     dict(totalLength=L0, totalLengthRate=Ld0, activation=a0))
        with_der = _run_with_input_derivative(b, sub)
    scale = np.array([p.F0, p.LMopt, p.LMopt, p.vmax, p.vmax, p.F0, p.F0, p.F0])
    err = np.max(np.abs(with_der - with_rate) / scale, axis=0)
    assert np.all(err <= 1e-12), dict(zip(R.OUTPUT_NAMES, err))


def _output_derivative_steps(path, check):
    """50 steps of sine_foh_a1; after each, check(inst, p, k) (skipped when the FMU
    declares no output derivatives)."""
    md = hillfmu.model_description(path)
    if md.coSimulation.maxOutputDerivativeOrder < 1:
        pytest.skip("FMU declares maxOutputDerivativeOrder 0")
    p, sched, _, _ = cases.reference_for("sine_foh_a1", path)
    with hillfmu.Instance(path) as inst:
        L0, Ld0, a0 = sched.init
        inst.initialize({}, dict(totalLength=L0, totalLengthRate=Ld0, activation=a0))
        for k in range(50):
            inst.set(totalLength=sched.L[k], totalLengthRate=sched.Ldot[k], activation=sched.a[k])
            inst.do_step(float(sched.times[k]), float(sched.times[k + 1] - sched.times[k]))
            check(inst, p, k)


def test_fmi2_output_derivative_of_muscle_length(fmi2_path):
    def check(inst, p, k):
        vr = [inst.vr["muscleLength"], inst.vr["tendonLength"]]
        dLM, dLT = inst.fmu.getRealOutputDerivatives(vr, [1, 1])
        v = inst.get("muscleVelocity", "tendonVelocity")
        assert dLM == pytest.approx(v["muscleVelocity"], abs=1e-12 * p.vmax), k
        assert dLT == pytest.approx(v["tendonVelocity"], abs=1e-12 * p.vmax), k

    _output_derivative_steps(fmi2_path, check)


def test_fmi3_output_derivative_of_muscle_length(fmi3_path):
    def check(inst, p, k):
        (dLM,) = inst.fmu.getOutputDerivatives([inst.vr["muscleLength"]], [1])
        v = inst.get("muscleVelocity")["muscleVelocity"]
        assert dLM == pytest.approx(v, abs=1e-12 * p.vmax), k

    _output_derivative_steps(fmi3_path, check)


def test_fmi2_input_derivative_unknown_or_order_refused(fmi2_path):
    md = hillfmu.model_description(fmi2_path)
    if not md.coSimulation.canInterpolateInputs:
        pytest.skip("canInterpolateInputs not declared")
    with hillfmu.Instance(fmi2_path, logging_on=True) as inst:
        inst.initialize()
        with pytest.raises(FMICallException) as e:  # not an input
            inst.fmu.setRealInputDerivatives([inst.vr["tendonForce"]], [1], [1.0])
        assert e.value.status == 3
        with pytest.raises(FMICallException) as e:  # order 0 is not a derivative
            inst.fmu.setRealInputDerivatives([inst.vr["totalLength"]], [0], [1.0])
        assert e.value.status == 3
        with pytest.raises(FMICallException) as e:
            inst.fmu.setRealInputDerivatives([inst.vr["totalLength"]], [1], [float("nan")])
        assert e.value.status == 3
        inst.do_step(0.0, 1e-3)
