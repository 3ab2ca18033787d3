"""muscleLength after exitInitializationMode is the static equilibrium (docs/model.md section 3)."""

import pytest

import cases
import hillfmu
import reference as R

# (label, parameter overrides, L relative to LMopt + LTs (in LMopt), activation)
INIT_CASES = [
    ("inactive_just_taut_at_LMopt", {}, 0.0, 0.0),
    ("inactive_just_taut_short", {}, -0.1, 0.0),
    ("inactive_both_stretched", {}, +0.1, 0.0),
    ("active_0.5", {}, 0.0, 0.5),
    ("active_1", {}, 0.0, 1.0),
    ("active_long", {}, +0.05, 1.0),
    ("active_short", {}, -0.1, 0.3),
    ("twitch_tendon_inactive", {"tendonSlackLength": 0.0615}, 0.0, 0.0),
    ("twitch_tendon_active", {"tendonSlackLength": 0.0615}, 0.0, 1.0),
    ("stiff_passive_stretched", {"passiveC1": 20.0, "passiveC2": 3.0}, +0.15, 0.0),
    ("stiff_passive_active", {"passiveC1": 20.0, "passiveC2": 3.0}, +0.1, 0.7),
]


@pytest.mark.parametrize("label,over,dL,a", INIT_CASES, ids=[c[0] for c in INIT_CASES])
def test_initial_equilibrium(fmu_path, label, over, dL, a):
    md = hillfmu.model_description(fmu_path)
    p = R.Params.from_model_description(md, over)
    m = R.Muscle(p)
    L = p.LMopt + p.LTs + dL * p.LMopt
    LM_ref = m.equilibrium(L, a)
    with hillfmu.Instance(fmu_path) as inst:
        inst.initialize(dict(over, relativeTolerance=1e-10),
                        dict(totalLength=L, totalLengthRate=0.0, activation=a))
        got = inst.outputs()
    assert got["muscleLength"] == pytest.approx(LM_ref, abs=1e-9 * p.LMopt), \
        f"{label}: FMU LM = {got['muscleLength']!r}, equilibrium {LM_ref!r}"
    assert abs(got["muscleVelocity"]) <= 1e-6 * p.vmax, got["muscleVelocity"]
    assert got["tendonLength"] == pytest.approx(L - LM_ref, abs=1e-9 * p.LMopt)
    assert got["tendonForce"] == pytest.approx(m.tendon_force(L - LM_ref), abs=1e-6 * p.F0)
    if a == 0.0 and L - p.LTs <= p.LMopt:
        # the non-unique case: the tendon just taut
        assert got["muscleLength"] == pytest.approx(L - p.LTs, abs=1e-12)
        assert got["tendonForce"] == pytest.approx(0.0, abs=1e-9 * p.F0)


def test_initial_equilibrium_rigid(fmu_path):
    p = cases.base_params(fmu_path)
    L = p.LMopt + p.LTs + 0.004
    with hillfmu.Instance(fmu_path) as inst:
        inst.initialize(dict(tendonModel=2), dict(totalLength=L, totalLengthRate=-0.05,
                                                  activation=0.6))
        got = inst.outputs()
    exp = R.Muscle(p).outputs_rigid(L, -0.05, 0.6)
    assert got["muscleLength"] == pytest.approx(L - p.LTs, abs=1e-12)
    assert got["tendonLength"] == pytest.approx(p.LTs, abs=1e-12)
    assert got["tendonForce"] == pytest.approx(exp["tendonForce"], abs=1e-9 * p.F0)
