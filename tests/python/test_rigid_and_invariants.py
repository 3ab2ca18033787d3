"""Rigid mode against the closed form; invariants and constitutive consistency at
every communication point (independent of integration error)."""

import math

import numpy as np
import pytest

import cases
import hillfmu
import reference as R

SCALE = lambda p: dict(tendonForce=p.F0, activeForce=p.F0, passiveForce=p.F0, dampingForce=p.F0,
                       muscleLength=p.LMopt, tendonLength=p.LMopt, muscleVelocity=p.vmax,
                       tendonVelocity=p.vmax)


def test_rigid_closed_form(fmu_path, figures):
    p, sched, tm, ref = cases.reference_for("rigid", fmu_path)
    assert tm == 2
    params = dict(p.fmu_values(), tendonModel=2)
    with hillfmu.Instance(fmu_path) as inst:
        out = hillfmu.run_schedule(inst, sched, params)
    worst = {}
    for n, s in SCALE(p).items():
        worst[n] = float(np.max(np.abs(out[n] - ref[n]))) / s
    version = "fmi2" if "fmi2" in fmu_path else "fmi3"
    figures[f"{version}/rigid/closed_form"] = dict(dFT_over_F0=worst["tendonForce"],
                                                   dLM_over_LMopt=worst["muscleLength"],
                                                   limit=1e-9, all=worst)
    print(f"\nrigid {version}: {worst}")
    bad = {n: e for n, e in worst.items() if not e <= 1e-9}
    assert not bad, f"rigid mode differs from the closed form (relative to scale): {bad}"


def test_rigid_rate_is_direct_feedthrough(fmu_path):
    """In rigid mode the rate input changes tendonForce at once (closed form at that speed)."""
    p = cases.base_params(fmu_path)
    m = R.Muscle(p)
    L = p.LMopt + p.LTs + 0.002
    with hillfmu.Instance(fmu_path) as inst:
        inst.initialize(dict(tendonModel=2), dict(totalLength=L, totalLengthRate=0.0,
                                                  activation=0.8))
        inst.do_step(0.0, 1e-3)
        for rate in (0.0, -0.5, -0.1, 0.05, 0.2, -2.0):
            inst.set(totalLengthRate=rate)
            got = inst.get("tendonForce", "muscleLength", "muscleVelocity")
            exp = m.outputs_rigid(L, rate, 0.8)
            assert got["tendonForce"] == pytest.approx(exp["tendonForce"], abs=1e-9 * p.F0), rate
            assert got["muscleLength"] == pytest.approx(L - p.LTs, abs=1e-12), rate
            assert got["muscleVelocity"] == pytest.approx(rate, abs=1e-12), rate
        # and totalLength, too
        inst.set(totalLengthRate=0.0, totalLength=L - 0.003)
        got = inst.get("tendonForce", "muscleLength")
        exp = m.outputs_rigid(L - 0.003, 0.0, 0.8)
        assert got["tendonForce"] == pytest.approx(exp["tendonForce"], abs=1e-9 * p.F0)
        assert got["muscleLength"] == pytest.approx(L - 0.003 - p.LTs, abs=1e-12)


@pytest.mark.parametrize("name", ["sine_foh_a1", "sine_zoh_a0.5", "twitch", "random1", "random3"])
def test_invariants_every_step(fmu_path, name, figures):
    p, sched, tm, _ = cases.reference_for(name, fmu_path)
    m = R.Muscle(p)
    params = dict(p.fmu_values(), tendonModel=tm, relativeTolerance=1e-8)
    with hillfmu.Instance(fmu_path) as inst:
        out = hillfmu.run_schedule(inst, sched, params)
    N = sched.n_steps
    Lend = np.array([sched.init[0]] + [sched.L_end(k) for k in range(N)])
    Ldot = np.array([sched.init[1]] + list(sched.Ldot))
    a = np.array([sched.init[2]] + list(sched.a))
    bal = np.abs(out["tendonForce"] - out["activeForce"] - out["passiveForce"]
                 - out["dampingForce"])
    geo = np.abs(Lend - out["muscleLength"] - out["tendonLength"])
    assert bal.max() <= 1e-9 * p.F0, f"force balance off by {bal.max():g} N at t = " \
                                     f"{sched.times[int(bal.argmax())]}"
    assert geo.max() <= 1e-13 * Lend.max() + 1e-16, f"L - LM - LT = {geo.max():g} m at t = " \
                                                    f"{sched.times[int(geo.argmax())]}"
    # constitutive laws at the FMU's own state, step by step (docs/model.md section 1)
    worst = dict(FT=0.0, FPE=0.0, v=0.0, vT=0.0, FM=0.0)
    for i in range(N + 1):
        LM = out["muscleLength"][i]
        exp = m.outputs_elastic(LM, LM + out["tendonLength"][i], Ldot[i], a[i])
        worst["FT"] = max(worst["FT"], abs(out["tendonForce"][i] - exp["tendonForce"]) / p.F0)
        worst["FPE"] = max(worst["FPE"], abs(out["passiveForce"][i] - exp["passiveForce"]) / p.F0)
        worst["FM"] = max(worst["FM"], abs(out["activeForce"][i] - exp["activeForce"]) / p.F0)
        worst["v"] = max(worst["v"], abs(out["muscleVelocity"][i] - exp["muscleVelocity"]) / p.vmax)
        worst["vT"] = max(worst["vT"], abs(out["tendonVelocity"][i] - exp["tendonVelocity"]) / p.vmax)
    bad = {k: v for k, v in worst.items() if not v <= 1e-9}
    assert not bad, f"outputs inconsistent with the constitutive laws at the FMU's own LM: {bad}"


def test_total_length_is_direct_feedthrough(fmu_path):
    """Setting totalLength changes tendonForce at once; muscleLength (the state) does not jump."""
    p = cases.base_params(fmu_path)
    m = R.Muscle(p)
    L = p.LMopt + p.LTs
    with hillfmu.Instance(fmu_path) as inst:
        inst.initialize({}, dict(totalLength=L, totalLengthRate=0.0, activation=0.5))
        for k in range(5):
            inst.do_step(k * 1e-3, 1e-3)
        before = inst.get("muscleLength", "tendonForce")
        Lnew = L + 2e-4
        inst.set(totalLength=Lnew)
        after = inst.get("muscleLength", "tendonLength", "tendonForce")
        assert after["muscleLength"] == before["muscleLength"]
        assert after["tendonLength"] == pytest.approx(Lnew - before["muscleLength"], abs=1e-15)
        assert after["tendonForce"] == pytest.approx(m.tendon_force(Lnew - before["muscleLength"]),
                                                     abs=1e-9 * p.F0)
        assert after["tendonForce"] > before["tendonForce"] + 1.0
