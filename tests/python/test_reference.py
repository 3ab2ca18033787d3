"""Checks of the reference itself against docs/model.md (no FMU needed)."""

import math

import numpy as np
import pytest

import reference as R

P = R.Params()


def test_tendon_law():
    m = R.Muscle(P)
    assert m.tendon_force(P.LTs) == 0.0
    assert m.tendon_force(0.9 * P.LTs) == 0.0
    assert m.tendon_force(P.LTs * (1 + P.eps0)) == pytest.approx(P.F0, rel=1e-14)  # FT(LT0) = F0


def test_passive_and_force_length():
    m = R.Muscle(P)
    assert m.passive_force(P.LMopt) == 0.0 and m.passive_force(0.9 * P.LMopt) == 0.0
    lam = 1.2
    s = lam ** 2 - 1
    assert m.passive_force(lam * P.LMopt) == pytest.approx(
        2 * P.C1 * lam / P.LMopt * s * math.exp(P.C2 * s * s), rel=1e-14)
    assert m.fL(P.mu) == 1.0
    # sigma = 0.5 LMopt / sqrt(2 ln 20): fL = 5 % at 0.5 and 1.5 LMopt
    assert m.fL(0.5 * P.LMopt) == pytest.approx(0.05, rel=2e-4)
    assert m.fL(1.5 * P.LMopt) == pytest.approx(0.05, rel=2e-4)


def test_evolution_law_hill_limits():
    """Isometric at tau = tau0; at tau = 0 and fL = a = 1 the muscle shortens at vmax."""
    m = R.Muscle(P)
    L = P.LMopt + P.LTs
    assert m.velocity(P.LMopt, L, 0.0) == 0.0
    assert m.velocity(P.LMopt, L, 1.0) == pytest.approx(-P.vmax, rel=1e-14)


@pytest.mark.parametrize("v", [-1.0, -0.5, -0.1, 0.0, 0.05, 0.2])
def test_rigid_closed_form_inverts_evolution_law(v):
    """The rigid tau at speed v gives dLM/dt = v back through (3.38)."""
    m = R.Muscle(P)
    LM = 1.02 * P.LMopt
    o = m.outputs_rigid(LM + P.LTs, v, 0.7)
    tau = o["tendonForce"] - o["passiveForce"]
    tau0 = P.F0 * m.fL(LM) * 0.7
    if o["tendonForce"] > 0:
        assert m.beta * (tau - tau0) / (tau + m.alpha) == pytest.approx(v, abs=1e-12)


def test_dissipation_inequalities_along_twitch():
    p = P.with_(LTs=0.5 * P.LMopt)
    out = R.simulate(p, R.twitch(p))
    v = out["muscleVelocity"]
    assert np.all(out["activeForce"] * (v + p.vmax) >= -1e-9 * p.F0 * p.vmax)
    assert np.all(out["dampingForce"] * v >= -1e-9 * p.F0 * p.vmax)
    bal = out["tendonForce"] - out["activeForce"] - out["passiveForce"] - out["dampingForce"]
    assert np.max(np.abs(bal)) < 1e-12 * p.F0


@pytest.mark.parametrize("L_rel,a", [(0.0, 0.0), (-0.1, 0.0), (0.1, 0.0), (0.0, 1.0), (0.05, 0.4)])
def test_equilibrium_is_static(L_rel, a):
    m = R.Muscle(P)
    L = P.LMopt + P.LTs + L_rel * P.LMopt
    LM = m.equilibrium(L, a)
    assert abs(m.velocity(LM, L, a)) < 1e-10 * P.vmax
    if a == 0 and L - P.LTs <= P.LMopt:
        assert LM == L - P.LTs


def test_self_consistency():
    """rtol 1e-10 vs 1e-12: the reference's own error is far below the FMU limits."""
    for p, sched in [(P.with_(LTs=0.5 * P.LMopt), R.twitch(P.with_(LTs=0.5 * P.LMopt))),
                     (P, R.sine_zoh(P, 0.5, t_stop=0.3)),
                     (R.random_params(0, P), R.activation_pattern(R.random_params(0, P)))]:
        fine = R.simulate(p, sched)
        coarse = R.simulate(p, sched, rtol=1e-10)
        dFT = np.max(np.abs(fine["tendonForce"] - coarse["tendonForce"])) / p.F0
        dLM = np.max(np.abs(fine["muscleLength"] - coarse["muscleLength"])) / p.LMopt
        assert dFT < 1e-6 and dLM < 1e-8, (dFT, dLM)
        assert fine["min_margin"] > 0.5
