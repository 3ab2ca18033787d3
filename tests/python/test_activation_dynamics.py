"""Activation dynamics (docs/model.md section 1, "Activation dynamics"; section 3).

Two parts:

* the reference itself (no FMU): closed forms of the first-order activation law,
  its linearisation near a = 0, which time constant a step uses, the coupling to the
  muscle, and its own integration error;
* the FMU against the reference with `activationDynamics = 2` (both tendon models,
  both FMI versions, relativeTolerance 1e-10 and default), and `activationDynamics = 1`
  ignoring `excitation` bit for bit.

Until the FMU declares the variables of activation dynamics, the FMU tests fail with
a message naming the missing variables (the reference tests run regardless)."""

import math

import numpy as np
import pytest
from scipy.optimize import brentq

import cases
import hillfmu
import reference as R

ACTIVATION_VARIABLES = ("activationDynamics", "excitation", "activationTimeConstant",
                        "deactivationTimeConstant", "muscleActivation")

# Limits, as in test_accuracy.py, for max |dFT|/F0 and max |dLM|/LMopt, and the same
# numbers for max |d muscleActivation|: a is dimensionless and enters the force as
# tau0 = F0 fL a, so an activation error da is an error of up to da F0 in the isometric
# force (in rigid mode dFT = F0 fL beta/(beta - v) da, with beta/(beta - v) ~ 1 here);
# a looser activation limit would admit a force error beyond the force limit, a
# tighter one would ask more of a than of the force it produces.
TOLERANCES = {"rtol1e-10": (1e-10, 1e-5), "default": (None, 1e-3)}
TENDON = {"elastic": 1, "rigid": 2}

P = R.Params()  # reference-only tests: the reference's defaults
# the FMU's shipped defaults (docs/model.md section 2), for the scenario self-checks
FMU_DEFAULTS = R.Params(C1=2.01937, C2=0.531673)


# --- the reference itself ------------------------------------------------------------------

def _steps(h, t_stop, u, u0, L=None, p=P):
    """A constant-length schedule with constant excitation u from excitation u0 at rest."""
    t = R.grid(t_stop, h)
    n = len(t) - 1
    L = p.LMopt + p.LTs if L is None else L
    return R.Schedule(t, np.full(n, L), np.zeros(n), np.zeros(n), u=np.full(n, u), init_u=u0)


def _t_activation(a, a0, u, tau_act):
    """Time to go from a0 to a < u with u > a (exact): integral of
    tau_act (0.5 + 1.5 a) / (u - a) da."""
    return tau_act * (-1.5 * (a - a0) - (0.5 + 1.5 * u) * math.log((u - a) / (u - a0)))


def _t_deactivation(a, a0, u, tau_deact):
    """Time to go from a0 to a > u with u < a (exact): integral of
    tau_deact / ((0.5 + 1.5 a) (u - a)) da."""
    return tau_deact / (0.5 + 1.5 * u) * math.log(
        (0.5 + 1.5 * a) * (a0 - u) / ((0.5 + 1.5 * a0) * (a - u)))


def _a_exact(t, a0, u, p):
    if u > a0:
        f = lambda a: _t_activation(a, a0, u, p.tau_act) - t
        lo, hi = a0, u - (u - a0) * 1e-15
    else:
        f = lambda a: _t_deactivation(a, a0, u, p.tau_deact) - t
        lo, hi = a0, u + (a0 - u) * 1e-15
    if f(hi) <= 0.0:  # within 1e-15 |u - a0| of u
        return hi
    return brentq(f, min(lo, hi), max(lo, hi), xtol=1e-17, rtol=4 * np.finfo(float).eps)


@pytest.mark.parametrize("a0,u", [(0.0, 1.0), (0.2, 0.7), (1.0, 0.0), (0.9, 0.3), (0.0, 0.05)])
@pytest.mark.parametrize("tm", [1, 2])
def test_reference_activation_closed_form(a0, u, tm):
    """Constant excitation: a(t) is the exact solution of da/dt = (u - a)/tau(a, u)
    (separable; implicit closed forms above), approaches u monotonically, and is the
    same with either tendon model (the activation law does not see the muscle)."""
    sched = _steps(1e-3, 0.2, u, a0)
    out = R.simulate(P, sched, tendon_model=tm, activation_dynamics=2)
    a = out["muscleActivation"]
    assert a[0] == a0
    exact = np.array([a0] + [_a_exact(t, a0, u, P) for t in sched.times[1:]])
    err = np.max(np.abs(a - exact))
    assert err < 1e-10, err
    d = np.diff(a)
    assert np.all(d * np.sign(u - a0) >= -1e-15), "not monotone"
    assert np.all((a - u) * np.sign(a0 - u) >= -1e-15), "overshoots u"
    # after 0.2 s the activation is close to u (slowest: tau_deact / 0.5 = 80 ms)
    assert abs(a[-1] - u) < 0.1 * abs(a0 - u)


@pytest.mark.parametrize("u", [1e-3, 1e-4])
def test_reference_linear_limit_near_zero(u):
    """Near a = 0, tau is constant to first order (tau_act/2 activating, 2 tau_deact
    deactivating): a(t) = u (1 - exp(-2 t/tau_act)) and a0 exp(-t/(2 tau_deact)), with
    a relative deviation O(a) (|d tau / tau| <= 3 a)."""
    up = R.simulate(P, _steps(1e-4, 0.03, u, 0.0), tendon_model=2, activation_dynamics=2)
    t = up["time"]
    lin = u * (1.0 - np.exp(-t / (0.5 * P.tau_act)))
    rel = np.max(np.abs(up["muscleActivation"] - lin)) / u
    assert rel < 3 * u, rel
    assert rel > 0.01 * u  # the nonlinearity is there, just small
    down = R.simulate(P, _steps(1e-4, 0.1, 0.0, u), tendon_model=2, activation_dynamics=2)
    t = down["time"]
    lin = u * np.exp(-t / (2.0 * P.tau_deact))
    rel = np.max(np.abs(down["muscleActivation"] - lin)) / u
    assert rel < 3 * u, rel


def test_reference_step_down_uses_tau_deact():
    """A step down of the excitation uses only tau_deact, a step up only tau_act."""
    down = _steps(1e-3, 0.2, 0.1, 0.9)
    base = R.simulate(P, down, tendon_model=2, activation_dynamics=2)["muscleActivation"]
    other_act = R.simulate(P.with_(tau_act=0.001), down, tendon_model=2,
                           activation_dynamics=2)["muscleActivation"]
    other_deact = R.simulate(P.with_(tau_deact=0.02), down, tendon_model=2,
                             activation_dynamics=2)["muscleActivation"]
    assert np.array_equal(base, other_act)
    assert np.max(np.abs(base - other_deact)) > 0.05
    # initial slope: da/dt = (u - a0)(0.5 + 1.5 a0)/tau_deact
    fine = R.simulate(P, _steps(1e-6, 1e-5, 0.1, 0.9), tendon_model=2, activation_dynamics=2)
    slope = (fine["muscleActivation"][1] - 0.9) / 1e-6
    assert slope == pytest.approx((0.1 - 0.9) * (0.5 + 1.5 * 0.9) / P.tau_deact, rel=1e-4)
    up = _steps(1e-3, 0.1, 0.9, 0.1)
    base = R.simulate(P, up, tendon_model=2, activation_dynamics=2)["muscleActivation"]
    other_deact = R.simulate(P.with_(tau_deact=0.02), up, tendon_model=2,
                             activation_dynamics=2)["muscleActivation"]
    assert np.array_equal(base, other_deact)


def test_reference_constant_excitation_reaches_equilibrium():
    """Elastic tendon, constant L, excitation 0 -> 0.6: a -> 0.6 and LM -> the static
    equilibrium at a = 0.6; the force follows the activation with a lag."""
    p = P.with_(LTs=0.5 * P.LMopt)
    L = p.LMopt + p.LTs
    out = R.simulate(p, _steps(1e-3, 0.5, 0.6, 0.0, L=L, p=p), activation_dynamics=2)
    m = R.Muscle(p)
    assert out["muscleActivation"][-1] == pytest.approx(0.6, abs=1e-9)
    assert out["muscleLength"][-1] == pytest.approx(m.equilibrium(L, 0.6), abs=1e-9 * p.LMopt)
    FT = out["tendonForce"]
    assert FT[0] == 0.0 and np.all(np.diff(FT) >= -1e-9 * p.F0)


@pytest.mark.parametrize("tm", [1, 2])
def test_reference_steady_activation_is_mode_one(tm):
    """Excitation held at its initial value: a stays exactly u and the run is mode 1
    with a = u (the joint (LM, a) integration reduces to the LM one)."""
    p = FMU_DEFAULTS
    s = R.sine_foh(p, 0.4, t_stop=0.3)
    s2 = R.Schedule(s.times, s.L, s.Ldot, np.zeros(s.n_steps), u=np.full(s.n_steps, 0.4),
                    init_u=0.4)
    one = R.simulate(p, s, tendon_model=tm)
    two = R.simulate(p, s2, tendon_model=tm, activation_dynamics=2)
    assert np.all(two["muscleActivation"] == 0.4)
    for n in R.OUTPUT_NAMES:
        scale = p.F0 if "Force" in n else (p.vmax if "Velocity" in n else p.LMopt)
        assert np.max(np.abs(one[n] - two[n])) <= 1e-9 * scale, n


def test_reference_mode_one_ignores_excitation():
    p = P.with_(LTs=0.5 * P.LMopt)
    s = R.twitch(p)
    with_u = R.Schedule(s.times, s.L, s.Ldot, s.a, u=np.linspace(0, 1, s.n_steps), init_u=0.7)
    for tm in (1, 2):
        a, b = R.simulate(p, s, tendon_model=tm), R.simulate(p, with_u, tendon_model=tm)
        for n in R.OUTPUT_NAMES + ("muscleActivation",):
            assert np.array_equal(a[n], b[n]), n
        assert np.array_equal(a["muscleActivation"][1:], s.a)


@pytest.mark.parametrize("name", ["ad_twitch", "ad_sine_steps", "ad_random0"])
@pytest.mark.parametrize("tm", [1, 2])
def test_reference_self_consistency(name, tm):
    """rtol 1e-10 vs 1e-12 (atol on a 1e-12 vs 1e-14): the reference's own error is far
    below the FMU limits."""
    p, sched = cases.activation_case_from(name, FMU_DEFAULTS)
    fine = R.simulate(p, sched, tendon_model=tm, activation_dynamics=2)
    coarse = R.simulate(p, sched, tendon_model=tm, activation_dynamics=2, rtol=1e-10,
                        atol=1e-12 * p.LMopt, atol_a=1e-12)
    dFT = np.max(np.abs(fine["tendonForce"] - coarse["tendonForce"])) / p.F0
    dLM = np.max(np.abs(fine["muscleLength"] - coarse["muscleLength"])) / p.LMopt
    da = np.max(np.abs(fine["muscleActivation"] - coarse["muscleActivation"]))
    print(f"\nreference self-consistency {name} tendonModel={tm}: "
          f"dFT/F0 {dFT:.2e} dLM/LMopt {dLM:.2e} da {da:.2e} margin {fine['min_margin']:.4f}")
    assert dFT < 1e-6 and dLM < 1e-8 and da < 1e-8, (dFT, dLM, da)
    assert fine["min_margin"] > 0.5
    if tm == 2:
        v = sched.Ldot
        assert np.max(v) < 0.25 * (p.k * p.vmax)  # far from the pole at beta


# --- the FMU against the reference -------------------------------------------------------------

def require_activation_variables(path):
    md = hillfmu.model_description(path)
    names = {v.name for v in md.modelVariables}
    missing = [n for n in ACTIVATION_VARIABLES if n not in names]
    if missing:
        pytest.fail(f"{path} has no variable(s) {', '.join(missing)}: this FMU does not "
                    "implement activation dynamics (docs/model.md section 1, "
                    "'Activation dynamics', and section 3); rebuild it with "
                    "`cargo run --release -p package` once it does", pytrace=False)


def run_excitation(inst, sched, params, excitation=True, activation=None,
                   names=R.OUTPUT_NAMES + ("muscleActivation",)):
    """Like hillfmu.run_schedule, also setting `excitation` (schedule's u) at
    initialisation and at every communication point (unless excitation is False).
    `activation`, if given, replaces the schedule's activation input values
    (array of N + 1: index 0 at initialisation, k + 1 at step k)."""
    N = sched.n_steps
    out = {n: np.empty(N + 1) for n in names}
    L0, Ld0, a0 = sched.init
    act = np.concatenate([[a0], sched.a]) if activation is None else activation
    inputs = dict(totalLength=L0, totalLengthRate=Ld0, activation=act[0])
    if excitation is not False:
        inputs["excitation"] = sched.init_u
    inst.initialize(params, inputs)
    vals = inst.get(*names)
    for n in names:
        out[n][0] = vals[n]
    t = sched.times
    for k in range(N):
        step = dict(totalLength=sched.L[k], totalLengthRate=sched.Ldot[k], activation=act[k + 1])
        if excitation is not False:
            step["excitation"] = sched.u[k]
        inst.set(**step)
        inst.do_step(float(t[k]), float(t[k + 1] - t[k]))
        vals = inst.get(*names)
        for n in names:
            out[n][k + 1] = vals[n]
    out["time"] = t.copy()
    return out


def _version(path):
    return "fmi2" if "fmi2" in path else "fmi3"


@pytest.mark.parametrize("tol", list(TOLERANCES))
@pytest.mark.parametrize("tendon", list(TENDON))
@pytest.mark.parametrize("name", cases.ACTIVATION_CASES)
def test_activation_dynamics_against_reference(fmu_path, name, tendon, tol, figures):
    require_activation_variables(fmu_path)
    tm = TENDON[tendon]
    p, sched, ref = cases.activation_reference_for(name, fmu_path, tm)
    rtol, limit = TOLERANCES[tol]
    params = dict(p.fmu_values(), **p.activation_values(), tendonModel=tm,
                  activationDynamics=R.ACTIVATION_FIRST_ORDER)
    if rtol is not None:
        params["relativeTolerance"] = rtol
    with hillfmu.Instance(fmu_path) as inst:
        out = run_excitation(inst, sched, params)
    for n in R.OUTPUT_NAMES + ("muscleActivation",):
        assert np.all(np.isfinite(out[n])), f"{n} not finite"
    dFT, dLM = hillfmu.max_errors(out, ref, p)
    da = float(np.max(np.abs(out["muscleActivation"] - ref["muscleActivation"])))
    key = f"{_version(fmu_path)}/{name}_{tendon}/{tol}"
    figures[key] = dict(dFT_over_F0=dFT, dLM_over_LMopt=dLM, da=da, limit=limit,
                        steps=sched.n_steps, h=float(sched.times[1] - sched.times[0]))
    print(f"\n{key}: max|dFT|/F0 = {dFT:.3e}, max|dLM|/LMopt = {dLM:.3e}, "
          f"max|da| = {da:.3e} (limit {limit:g})")
    assert out["muscleActivation"][0] == sched.init_u, "a(0) is not the steady state a = u"
    i = int(np.argmax(np.abs(out["tendonForce"] - ref["tendonForce"])))
    j = int(np.argmax(np.abs(out["muscleActivation"] - ref["muscleActivation"])))
    assert dFT <= limit and dLM <= limit and da <= limit, (
        f"{key}: max|dFT|/F0 = {dFT:.3e} (worst at t = {sched.times[i]:.6g}: FMU "
        f"{out['tendonForce'][i]!r} N, reference {ref['tendonForce'][i]!r} N), "
        f"max|dLM|/LMopt = {dLM:.3e}, max|da| = {da:.3e} (worst at t = {sched.times[j]:.6g}: "
        f"FMU {out['muscleActivation'][j]!r}, reference {ref['muscleActivation'][j]!r}); "
        f"limit {limit:g}")


@pytest.mark.parametrize("tendon", list(TENDON))
def test_twitch_shape(fmu_path, tendon):
    """The excitation twitch does something physiological: the activation peaks at
    the end of the pulse below 1 and the force after it, both decay afterwards."""
    require_activation_variables(fmu_path)
    tm = TENDON[tendon]
    p, sched, ref = cases.activation_reference_for("ad_twitch", fmu_path, tm)
    params = dict(p.fmu_values(), **p.activation_values(), tendonModel=tm,
                  activationDynamics=2, relativeTolerance=1e-10)
    with hillfmu.Instance(fmu_path) as inst:
        out = run_excitation(inst, sched, params)
    a, FT, t = out["muscleActivation"], out["tendonForce"], out["time"]
    assert a[0] == 0.0 and np.all(a[t <= 0.1 + 1e-9] == 0.0)
    assert abs(t[int(np.argmax(a))] - 0.13) < 1e-9 and 0.8 < a.max() < 0.95
    assert t[int(np.argmax(FT))] >= 0.13 - 1e-9 and FT.max() > 0.3 * p.F0
    assert a[-1] < 0.05 and FT[-1] < 0.05 * p.F0


@pytest.mark.parametrize("tendon", list(TENDON))
def test_mode_two_ignores_activation_input(fmu_path, tendon):
    """activationDynamics = 2: the activation input changes nothing, bit for bit."""
    require_activation_variables(fmu_path)
    tm = TENDON[tendon]
    p, sched = cases.activation_case("ad_sine_steps", fmu_path)
    params = dict(p.fmu_values(), **p.activation_values(), tendonModel=tm, activationDynamics=2)
    rng = np.random.default_rng(7)
    runs = []
    for act in (np.zeros(sched.n_steps + 1), rng.uniform(0, 1, sched.n_steps + 1)):
        with hillfmu.Instance(fmu_path) as inst:
            runs.append(run_excitation(inst, sched, params, activation=act))
    for n in R.OUTPUT_NAMES + ("muscleActivation",):
        assert runs[0][n].tobytes() == runs[1][n].tobytes(), n


@pytest.mark.parametrize("tendon", list(TENDON))
def test_mode_one_ignores_excitation(fmu_path, tendon):
    """activationDynamics = 1 (the default, or set explicitly): setting excitation
    changes nothing, bit for bit, and muscleActivation is the activation input."""
    require_activation_variables(fmu_path)
    tm = TENDON[tendon]
    p = cases.base_params(fmu_path).with_(LTs=0.5 * cases.base_params(fmu_path).LMopt)
    s = R.twitch(p)
    rng = np.random.default_rng(11)
    sched = R.Schedule(s.times, s.L, s.Ldot, s.a, u=rng.uniform(0, 1, s.n_steps), init_u=0.9)
    runs = []
    for explicit, excitation in ((False, False), (True, True), (False, True)):
        params = dict(p.fmu_values(), tendonModel=tm)
        if explicit:
            params["activationDynamics"] = 1
        with hillfmu.Instance(fmu_path) as inst:
            runs.append(run_excitation(inst, sched, params, excitation=excitation))
    for r in runs[1:]:
        for n in R.OUTPUT_NAMES + ("muscleActivation",):
            assert runs[0][n].tobytes() == r[n].tobytes(), n
    assert np.array_equal(runs[0]["muscleActivation"], np.concatenate([[0.0], s.a]))
    # and it is the model without activation dynamics (the mode-1 reference)
    ref = R.simulate(p, s, tendon_model=tm)
    dFT, dLM = hillfmu.max_errors(runs[0], ref, p)
    assert dFT <= 1e-3 and dLM <= 1e-3, (dFT, dLM)


@pytest.mark.parametrize("u0", [0.0, 0.2, 1.0])
def test_initialisation_steady_state(fmu_path, u0):
    """At ExitInitializationMode a = u and LM is the static equilibrium at that a;
    with the excitation held at u the activation does not move."""
    require_activation_variables(fmu_path)
    p = cases.base_params(fmu_path)
    L = p.LMopt + p.LTs
    with hillfmu.Instance(fmu_path) as inst:
        inst.initialize(dict(activationDynamics=2, relativeTolerance=1e-10),
                        dict(totalLength=L, totalLengthRate=0.0, activation=0.0, excitation=u0))
        got = inst.get("muscleActivation", "muscleLength")
        assert got["muscleActivation"] == u0
        assert got["muscleLength"] == pytest.approx(R.Muscle(p).equilibrium(L, u0),
                                                    abs=1e-9 * p.LMopt)
        inst.do_step(0.0, 1e-2)
        got = inst.get("muscleActivation", "muscleLength")
        assert abs(got["muscleActivation"] - u0) <= 1e-12
        assert got["muscleLength"] == pytest.approx(R.Muscle(p).equilibrium(L, u0),
                                                    abs=1e-9 * p.LMopt)


def test_muscle_activation_feedthrough(fmu_path):
    """Mode 1: muscleActivation is the activation input, changed at once when it is set.
    Mode 2: a is a state, so setting excitation (or activation) changes muscleActivation
    only through a step."""
    require_activation_variables(fmu_path)
    p = cases.base_params(fmu_path)
    L = p.LMopt + p.LTs
    with hillfmu.Instance(fmu_path) as inst:
        inst.initialize(None, dict(totalLength=L, activation=0.3, excitation=0.8))
        assert inst.get("muscleActivation")["muscleActivation"] == 0.3
        inst.do_step(0.0, 1e-3)
        inst.set(activation=0.7)
        assert inst.get("muscleActivation")["muscleActivation"] == 0.7
    with hillfmu.Instance(fmu_path) as inst:
        inst.initialize(dict(activationDynamics=2),
                        dict(totalLength=L, activation=0.3, excitation=0.8))
        assert inst.get("muscleActivation")["muscleActivation"] == 0.8
        inst.do_step(0.0, 1e-3)
        inst.set(excitation=0.1, activation=0.5)
        assert inst.get("muscleActivation")["muscleActivation"] == 0.8
        inst.do_step(1e-3, 1e-3)
        a = inst.get("muscleActivation")["muscleActivation"]
        assert a == pytest.approx(_a_exact(1e-3, 0.8, 0.1, p), abs=1e-6)
