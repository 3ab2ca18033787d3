"""FMU state (get/set, serialize/deserialize), interleaved instances, reset."""

import contextlib

import numpy as np
import pytest
from fmpy.fmi1 import FMICallException

import cases
import hillfmu
import reference as R

FMI_ERROR = 3


def _sched(path, name="sine_zoh_a0.5"):
    p, sched, tm, _ = cases.reference_for(name, path)
    return p, sched, tm


def _steps(inst, sched, k0, k1):
    rows = []
    for k in range(k0, k1):
        inst.set(totalLength=sched.L[k], totalLengthRate=sched.Ldot[k], activation=sched.a[k])
        inst.do_step(float(sched.times[k]), float(sched.times[k + 1] - sched.times[k]))
        o = inst.outputs()
        rows.append([o[n] for n in R.OUTPUT_NAMES])
    return np.array(rows)


def _init(inst, sched, params=None):
    L0, Ld0, a0 = sched.init
    inst.initialize(params or {}, dict(totalLength=L0, totalLengthRate=Ld0, activation=a0))


@contextlib.contextmanager
def _stepped(path, k, **kw):
    """An instance on sine_zoh_a0.5, initialised and stepped to step k: (inst, sched)."""
    _, sched, _ = _sched(path)
    with hillfmu.Instance(path, **kw) as inst:
        _init(inst, sched)
        _steps(inst, sched, 0, k)
        yield inst, sched


def _same_bits(a, b):
    return a.shape == b.shape and a.tobytes() == b.tobytes()


@pytest.mark.parametrize("tendon_model", [1, 2])
def test_get_set_state_round_trip(fmu_path, tendon_model):
    p, sched, _ = _sched(fmu_path)
    with hillfmu.Instance(fmu_path) as inst:
        _init(inst, sched, dict(tendonModel=tendon_model))
        _steps(inst, sched, 0, 40)
        s = inst.get_state()
        first = _steps(inst, sched, 40, 80)
        inst.set_state(s)
        again = _steps(inst, sched, 40, 80)
        assert _same_bits(first, again), "outputs after setFMUState differ"
        # the state can be restored more than once, and after a different path
        inst.set_state(s)
        inst.set(activation=0.0)
        inst.do_step(float(sched.times[40]), 0.01)
        inst.set_state(s)
        third = _steps(inst, sched, 40, 80)
        assert _same_bits(first, third)
        inst.free_state(s)


def test_state_restores_outputs_at_once(fmu_path):
    with _stepped(fmu_path, 20) as (inst, sched):
        ref_out = inst.outputs()
        s = inst.get_state()
        _steps(inst, sched, 20, 30)
        inst.set_state(s)
        assert inst.outputs() == ref_out


def test_serialize_round_trip_into_new_instance(fmu_path):
    with _stepped(fmu_path, 40) as (a, sched):
        s = a.get_state()
        data = a.serialize(s)
        assert isinstance(data, bytes) and len(data) > 0
        assert a.serialize(s) == data, "serialisation not deterministic"
        first = _steps(a, sched, 40, 80)
        # same instance
        s2 = a.deserialize(data)
        a.set_state(s2)
        same = _steps(a, sched, 40, 80)
        assert _same_bits(first, same)
    with hillfmu.Instance(fmu_path) as b:  # a fresh instance, initialised differently
        b.initialize(dict(tendonModel=2), dict(totalLength=0.15, activation=0.9))
        b.do_step(0.0, 1e-3)
        s3 = b.deserialize(data)
        b.set_state(s3)
        other = _steps(b, sched, 40, 80)
        assert _same_bits(first, other), "deserialised state in a new instance differs"


def _corruptions(data):
    n = len(data)
    flips = sorted({0, 1, n // 4, n // 2, (3 * n) // 4, n - 2, n - 1})
    out = []
    for i in flips:
        b = bytearray(data)
        b[i] ^= 0x5A
        out.append((f"flip byte {i}/{n}", bytes(b)))
    out += [(f"truncated to {m}/{n}", data[:m]) for m in sorted({n - 1, n // 2, 8, 1})]
    out.append((f"extended {n}+1", data + b"\0"))
    return out


def test_corrupted_state_refused(fmu_path):
    with _stepped(fmu_path, 30, logging_on=True) as (inst, sched):
        data = inst.serialize(inst.get_state())
        before = inst.outputs()
        accepted = []
        for label, bad in _corruptions(data):
            try:
                inst.deserialize(bad)
            except FMICallException as e:
                assert e.status == FMI_ERROR, (label, e.status)
                continue
            accepted.append(label)
        assert not accepted, f"corrupted serialised states were accepted: {accepted}"
        assert inst.outputs() == before
        # the instance still works, and the good buffer still deserialises
        s = inst.deserialize(data)
        inst.set_state(s)
        _steps(inst, sched, 30, 35)


def test_two_instances_interleaved(fmu_path):
    pa, sa, _ = _sched(fmu_path, "sine_zoh_a0.5")
    pb, sb, _ = _sched(fmu_path, "sine_foh_a1")
    n = 200
    with hillfmu.Instance(fmu_path) as a:
        _init(a, sa)
        alone_a = _steps(a, sa, 0, n)
    with hillfmu.Instance(fmu_path) as b:
        _init(b, sb, dict(tendonSlackLength=0.02, maxIsometricForce=400.0))
        alone_b = _steps(b, sb, 0, n)
    a = hillfmu.Instance(fmu_path)
    b = hillfmu.Instance(fmu_path)
    try:
        _init(a, sa)
        _init(b, sb, dict(tendonSlackLength=0.02, maxIsometricForce=400.0))
        ra, rb = [], []
        for k in range(n):
            ra.append(_steps(a, sa, k, k + 1)[0])
            rb.append(_steps(b, sb, k, k + 1)[0])
    finally:
        a.free()
        b.free()
    assert _same_bits(np.array(ra), alone_a), "instance A disturbed by instance B"
    assert _same_bits(np.array(rb), alone_b), "instance B disturbed by instance A"


@pytest.mark.parametrize("params", [{}, {"tendonModel": 2}, {"tendonSlackLength": 0.0615}])
def test_reset_reproduces(fmu_path, params):
    p, sched, _ = _sched(fmu_path)
    with hillfmu.Instance(fmu_path) as inst:
        _init(inst, sched, params)
        first = _steps(inst, sched, 0, 100)
        inst.reset()
        _init(inst, sched, params)
        second = _steps(inst, sched, 0, 100)
        assert _same_bits(first, second), "run after reset differs"
        # reset returns parameters to their start values
        inst.reset()
        _init(inst, sched)
        with hillfmu.Instance(fmu_path) as fresh:
            _init(fresh, sched)
            assert _same_bits(_steps(inst, sched, 0, 20), _steps(fresh, sched, 0, 20))
