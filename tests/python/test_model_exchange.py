"""Model Exchange: the FMU as an ODE integrated by the importer (fmpy's CVode and forward
Euler), against the independent reference (tests/python/reference.py) and against the
Co-Simulation interface of the same FMU; refused Model Exchange call sequences; the
Model Exchange FMU state.

Inputs. fmpy's Model Exchange loop sets the inputs at its communication points and at
input events only (its CVode right-hand side does not re-apply them), so the inputs are
given as tables the importer reproduces exactly whatever it does in between: staircases
(a jump at every point where a value changes, held in between) and, for the rigid
tendon, a piecewise-linear totalLength whose rate totalLengthRate is the staircase of
its slopes (consistent inputs: dL/dt = totalLengthRate). The reference integrates the
same piecewise-constant problem.

Sampling. fmpy records at a communication point after the input event there, i.e. with
the inputs of the step that starts at that point; the reference and the Co-Simulation
run are read the same way (CS: outputs read after setting the step's inputs, before
doStep; the outputs depend on the inputs directly, docs/model.md section 3).

Tolerances (checked against the measured figures printed by the tests):
- CVode (BDF, rtol 1e-8): its local error test is rtol |y| + atol with atol = rtol x
  the states' nominals (fmpy; the FMU's nominal of LM is LT0 - LTs), so the local error
  of LM is held near rtol (|LM| + nominal) ~ 1.2e-9 m, which the tendon turns into
  force through dFT/dLT (up to ~1e6 N/m here). The global error of a BDF run restarted
  at every input event measured 5 to 15 such local tolerances (and falls ~100x at
  rtol 1e-10), so the limit is 100 x that local tolerance: on FT times max dFT/dLM
  along the reference solution (plus the activation's share, rigid tendon with
  activation dynamics: FT depends on the state a directly), on LM, and on the
  activation (rtol (|a| + 1)).
- forward Euler at 0.1 ms: first order; for this stable stiff system (|lambda h| < 0.3)
  the modified equation y' + (h/2) y'' = f gives a global error ~ (h/2) max|dFT/dt|
  (dFT/dt from the reference along its own solution); the limit is twice that,
  h max|dFT/dt|, and twice again with activation dynamics, where the activation
  state's own Euler error (h/2)|da/dt| feeds the muscle (a cascade of two states).
  Measured: 0.4 to 0.9 of h max|dFT/dt|. test_euler_is_first_order checks that
  halving h halves the error (the disagreement is the integrator's, not the model's).
- ME vs CS (CS at rtol 1e-10, 1 ms): the ME limits above (the CS error is ~1e-8 F0).
"""

from __future__ import annotations

import math
from ctypes import byref, c_double, c_int, c_bool, c_void_p, c_size_t, POINTER
from dataclasses import dataclass
from typing import Dict, Optional

import numpy as np
import pytest
import fmpy
from fmpy.fmi1 import FMICallException
from fmpy.validation import validate_fmu

import cases
import hillfmu
import hillme
import reference as R

INPUTS = ("totalLength", "totalLengthRate", "activation", "excitation")
H = 1e-3  # the grid of the schedules: communication points, ZOH of the inputs
CVODE_RTOL = 1e-8
EULER_H = 1e-4
CVODE_SAFETY = 100  # global error / local tolerance allowed (module docstring)


@pytest.fixture
def me_path(fmu_path):
    return hillme.require_me(fmu_path)


def _version(path):
    return "fmi2" if "fmi2" in path else "fmi3"


# --- the cases ---------------------------------------------------------------------------

@dataclass
class MECase:
    name: str
    p: R.Params
    tendon: int  # 1 elastic, 2 rigid
    dynamics: int  # 1 none, 2 firstOrder
    times: np.ndarray  # N+1 grid points
    L: np.ndarray  # N: totalLength at t_k (staircase: held; linear: L(t_k))
    Ldot: np.ndarray  # N
    a: np.ndarray  # N
    u: np.ndarray  # N
    linear_L: bool = False  # L piecewise linear with slope Ldot (rigid), else a staircase

    @property
    def n(self):
        return len(self.times) - 1

    def point_inputs(self, k):
        """The inputs in force at grid point k after its input event (k = N: the last)."""
        j = min(k, self.n - 1)
        if k < self.n:
            L = self.L[k]
        else:
            L = self.L[j] + (self.Ldot[j] * (self.times[k] - self.times[j]) if self.linear_L
                             else 0.0)
        return dict(totalLength=float(L), totalLengthRate=float(self.Ldot[j]),
                    activation=float(self.a[j]), excitation=float(self.u[j]))

    def params(self) -> Dict[str, float]:
        d = dict(self.p.fmu_values(), **self.p.activation_values())
        d.update(tendonModel=self.tendon, activationDynamics=self.dynamics)
        return d

    def table(self) -> np.ndarray:
        """fmpy input table: rows at every point where an input jumps or kinks (twice:
        the value before and after), linear interpolation in between."""
        arrs = dict(totalLength=self.L, totalLengthRate=self.Ldot, activation=self.a,
                    excitation=self.u)
        rows = [(float(self.times[0]), *[float(arrs[n][0]) for n in INPUTS])]
        for k in range(1, self.n):
            right = [float(arrs[n][k]) for n in INPUTS]
            left = [float(arrs[n][k - 1]) for n in INPUTS]
            if self.linear_L:
                left[0] = right[0]  # L continuous: its value at t_k
            changed = [l != r for l, r in zip(left, right)]
            if any(changed[1:]) or (not self.linear_L and changed[0]):
                t = float(self.times[k])
                if left != right:
                    rows.append((t, *left))
                rows.append((t, *right))
        last = self.point_inputs(self.n)
        rows.append((float(self.times[-1]), *[last[n] for n in INPUTS]))
        dt = [("time", np.float64)] + [(n, np.float64) for n in INPUTS]
        return np.array(rows, dtype=dt)

    def schedule(self) -> R.Schedule:
        Ldot = self.Ldot if self.linear_L else np.zeros(self.n)
        return R.Schedule(self.times, self.L, Ldot, self.a, u=self.u)


def _zoh_sine(p, t, amp, freq, L0):
    return L0 + amp * p.LMopt * np.sin(2 * math.pi * freq * t)


def _levels(t, steps):
    """Piecewise-constant levels [(t_start, value), ...] on the grid points t (the
    edges decided on the integer step so that float noise cannot move them)."""
    out = np.zeros(len(t))
    k = np.arange(len(t))
    for t0, v in steps:
        out[k * H >= t0 - H * 1e-6] = v
    return out


def build_case(name: str, path: str) -> MECase:
    p0 = cases.base_params(path)
    if name in ("twitch", "ad_twitch"):
        p = p0.with_(LTs=0.5 * p0.LMopt)  # docs/model.md section 4
        t = R.grid(0.3, H)
        tk = t[:-1]
        pulse = _levels(tk, [(0.1, 1.0), (0.13, 0.0)])
        L = np.full(len(tk), p.LMopt + p.LTs)
        zero = np.zeros(len(tk))
        if name == "twitch":
            return MECase(name, p, 1, 1, t, L, zero, pulse, zero.copy())
        return MECase(name, p, 1, 2, t, L, zero, zero.copy(), pulse)
    if name == "sine":
        t = R.grid(0.5, H)
        tk = t[:-1]
        L = _zoh_sine(p0, tk, 0.05, 1.0, p0.LMopt + p0.LTs)
        return MECase(name, p0, 1, 1, t, L, np.zeros(len(tk)), np.ones(len(tk)),
                      np.zeros(len(tk)))
    if name.startswith("random") or name.startswith("ad_random"):
        seed = int(name.rsplit("random", 1)[1])
        p = R.random_params(seed, p0)
        t = R.grid(0.4, H)
        tk = t[:-1]
        L = _zoh_sine(p, tk, 0.02, 3.0, 0.97 * p.LMopt + p.LTs)
        lev = _levels(tk, [(0.05, 1.0), (0.15, 0.3), (0.25, 0.6), (0.35, 0.1)])
        zero = np.zeros(len(tk))
        if name.startswith("random"):
            return MECase(name, p, 1, 1, t, L, zero, lev, zero.copy())
        return MECase(name, p, 1, 2, t, L, zero, zero.copy(), lev)
    if name in ("rigid", "ad_rigid"):
        t = R.grid(0.3, H)
        tk = t[:-1]
        v1, v2, t_kink = -0.1, 0.08, 0.15  # m/s, well below the pole 0.9 beta = 0.277 m/s
        L0 = p0.LMopt + p0.LTs + 0.01
        Ldot = np.where(tk < t_kink - 1e-9, v1, v2)
        L = np.where(tk < t_kink - 1e-9, L0 + v1 * tk, L0 + v1 * t_kink + v2 * (tk - t_kink))
        if name == "rigid":
            a = _levels(tk, [(0.0, 0.5), (0.1, 1.0), (0.2, 0.2)])
            return MECase(name, p0, 2, 1, t, L, Ldot, a, np.zeros(len(tk)), linear_L=True)
        u = _levels(tk, [(0.0, 0.2), (0.05, 1.0), (0.17, 0.3)])
        return MECase(name, p0, 2, 2, t, L, Ldot, np.zeros(len(tk)), u, linear_L=True)
    raise KeyError(name)


ME_CASES = ["twitch", "sine", "random2", "ad_twitch", "ad_random3", "rigid", "ad_rigid"]

_ref_cache: Dict = {}


def reference(c: MECase) -> Dict[str, np.ndarray]:
    """Reference values at the grid points, sampled after the input events:
    tendonForce, muscleLength, muscleActivation, and |dFT/dt| along the solution."""
    key = (c.name, c.p)
    if key in _ref_cache:
        return _ref_cache[key]
    m = R.Muscle(c.p)
    sched = c.schedule()
    need_sim = c.tendon == 1 or c.dynamics == R.ACTIVATION_FIRST_ORDER
    sim = R.simulate(c.p, sched, tendon_model=c.tendon, activation_dynamics=c.dynamics) \
        if need_sim else None
    n = c.n
    ft, lm, act, rate, kT = (np.empty(n + 1) for _ in range(5))
    ka = np.zeros(n + 1)  # dFT/da where a is a state (rigid, firstOrder): FT feels its error
    for k in range(n + 1):
        inp = c.point_inputs(k)
        LM = float(sim["muscleLength"][k]) if c.tendon == 1 else inp["totalLength"] - c.p.LTs
        aS = float(sim["muscleActivation"][k]) if c.dynamics == 2 else 0.0
        v = R.me_values(m, (LM, aS), inp, c.tendon, c.dynamics)
        ft[k], lm[k], act[k] = v["tendonForce"], v["muscleLength"], v["muscleActivation"]
        # dFT/dt along the solution: elastic kT (dL/dt - dLM/dt) with dL/dt = 0 between
        # the steps of a staircase; rigid dFT/dLM Ldot + dFT/da da/dt
        if c.tendon == 1:
            rate[k] = abs(R.tendon_stiffness(m, inp["totalLength"] - LM) * v["muscleVelocity"])
            kT[k] = R.tendon_stiffness(m, inp["totalLength"] - LM)
        else:
            d = R.rigid_force_partials(m, LM, inp["totalLengthRate"], v["muscleActivation"])
            rate[k] = abs(d["LM"] * inp["totalLengthRate"] + d["a"] * v["activationRate"])
            kT[k] = abs(d["LM"])
            ka[k] = abs(d["a"]) if c.dynamics == 2 else 0.0
    out = dict(tendonForce=ft, muscleLength=lm, muscleActivation=act, dFTdt=rate,
               dFTdLM=kT, dFTda=ka)
    _ref_cache[key] = out
    return out


def simulate_me(path: str, c: MECase, solver: str, step: Optional[float] = None):
    out = ["tendonForce", "muscleLength", "tendonLength", "muscleActivation"]
    kw = dict(fmi_type="ModelExchange", start_time=0.0, stop_time=float(c.times[-1]),
              start_values=c.params(), input=c.table(), output=out, solver=solver)
    if solver == "CVode":
        kw.update(relative_tolerance=CVODE_RTOL, output_interval=H)
    else:
        kw.update(step_size=step, output_interval=step)
    hillme.live_fmi2_logger()  # fmpy's default FMI 2 callbacks (hillme.live_fmi2_logger)
    return fmpy.simulate_fmu(hillfmu.unzipdir(path), **kw)


def on_grid(res, c: MECase, name: str) -> np.ndarray:
    """The recorded values at the grid points; at an input event fmpy records twice
    (before and after it): the last sample, after the event."""
    t = res["time"]
    idx = np.searchsorted(t, c.times + 1e-9) - 1
    assert np.allclose(t[idx], c.times, rtol=0, atol=1e-9), "grid point not recorded"
    return np.asarray(res[name])[idx]


def cs_post_event(path: str, c: MECase) -> Dict[str, np.ndarray]:
    """The CS interface of the same FMU on the same schedule (rtol 1e-10), read at each
    point after the step's inputs are set."""
    names = ("tendonForce", "muscleLength", "muscleActivation")
    res = {n: np.empty(c.n + 1) for n in names}
    params = dict(c.params(), relativeTolerance=1e-10)
    with hillfmu.Instance(path) as inst:
        inst.initialize(params, c.point_inputs(0))
        for k in range(c.n + 1):
            if k < c.n:
                inst.set(**c.point_inputs(k))
            vals = inst.get(*names)
            for n in names:
                res[n][k] = vals[n]
            if k < c.n:
                inst.do_step(float(c.times[k]), float(c.times[k + 1] - c.times[k]))
    return res


def _errors(got: Dict[str, np.ndarray], want: Dict[str, np.ndarray], p: R.Params):
    dFT = float(np.max(np.abs(got["tendonForce"] - want["tendonForce"])))
    dLM = float(np.max(np.abs(got["muscleLength"] - want["muscleLength"])))
    da = float(np.max(np.abs(got["muscleActivation"] - want["muscleActivation"])))
    return dFT, dLM, da


# --- interface -------------------------------------------------------------------------

def test_model_description_declares_model_exchange(me_path):
    attrs = hillme.interface_attributes(me_path)
    me, cs = attrs["ModelExchange"], attrs["CoSimulation"]
    assert me["modelIdentifier"] == cs["modelIdentifier"] == "HillMuscle"
    md = hillfmu.model_description(me_path)
    assert md.numberOfContinuousStates == 2
    assert md.numberOfEventIndicators in (0, None)
    # the states, in order, and their derivatives
    derivs = [d.variable for d in md.derivatives]
    assert [d.name for d in derivs] == list(R.ME_DERIVATIVES)
    assert [d.derivative.name for d in derivs] == list(R.ME_STATES)
    by = {v.name: v for v in md.modelVariables}
    assert by["muscleLength"].valueReference == 11 and by["activationState"].valueReference == 25
    assert by["muscleVelocity"].valueReference == 20 and by["activationRate"].valueReference == 26
    assert validate_fmu(me_path) == []
    with hillme.MEInstance(me_path) as inst:
        if inst.version == 3:  # FMI 3 asks the instance as well
            assert inst.fmu.getNumberOfContinuousStates() == 2
            assert inst.fmu.getNumberOfEventIndicators() == 0


# --- accuracy --------------------------------------------------------------------------

@pytest.mark.parametrize("name", ME_CASES)
def test_cvode_against_reference_and_cs(me_path, name, figures):
    c = build_case(name, me_path)
    ref = reference(c)
    res = simulate_me(me_path, c, "CVode")
    got = {n: on_grid(res, c, n) for n in ("tendonForce", "muscleLength", "muscleActivation")}
    for n, v in got.items():
        assert np.all(np.isfinite(v)), n
    dFT, dLM, da = _errors(got, ref, c.p)
    with hillme.MEInstance(me_path) as probe:
        probe.initialize(c.params(), c.point_inputs(0))
        nominal = probe.nominals()
    tol_lm = CVODE_RTOL * (float(np.max(ref["muscleLength"])) + nominal[0])
    tol_a = CVODE_RTOL * (1.0 + nominal[1])
    lim_ft = CVODE_SAFETY * (tol_lm * float(ref["dFTdLM"].max())
                             + tol_a * float(ref["dFTda"].max()))
    lim_lm = CVODE_SAFETY * tol_lm
    lim_a = CVODE_SAFETY * tol_a
    cs = cs_post_event(me_path, c)
    cFT, cLM, ca = _errors(got, cs, c.p)
    sFT, _, _ = _errors(cs, ref, c.p)
    key = f"{_version(me_path)}/ME-CVode/{name}"
    figures[key] = dict(dFT_N=dFT, dFT_over_F0=dFT / c.p.F0, dLM_over_LMopt=dLM / c.p.LMopt,
                        d_activation=da, ME_vs_CS_dFT_N=cFT, ME_vs_CS_dFT_over_F0=cFT / c.p.F0,
                        CS_vs_ref_dFT_over_F0=sFT / c.p.F0, limit=lim_ft / c.p.F0)
    print(f"\n{key}: ME-vs-ref max|dFT| = {dFT:.3e} N = {dFT / c.p.F0:.2e} F0, "
          f"|dLM| = {dLM / c.p.LMopt:.2e} LMopt, |da| = {da:.2e}; ME-vs-CS max|dFT| = "
          f"{cFT:.3e} N = {cFT / c.p.F0:.2e} F0; CS-vs-ref {sFT / c.p.F0:.2e} F0; "
          f"limit {lim_ft:.2e} N")
    assert ref["tendonForce"].max() > 0.05 * c.p.F0, "the case produces force"
    assert dFT <= lim_ft and dLM <= lim_lm and da <= lim_a, key
    assert cFT <= lim_ft and cLM <= lim_lm and ca <= lim_a, key


@pytest.mark.parametrize("name", ME_CASES)
def test_euler_against_reference(me_path, name, figures):
    c = build_case(name, me_path)
    ref = reference(c)
    res = simulate_me(me_path, c, "Euler", EULER_H)
    got = {n: on_grid(res, c, n) for n in ("tendonForce", "muscleLength", "muscleActivation")}
    dFT, dLM, da = _errors(got, ref, c.p)
    rate = float(ref["dFTdt"].max())
    limit = EULER_H * rate * (2.0 if c.dynamics == 2 else 1.0)
    if c.tendon == 2 and c.dynamics == 1:
        # rigid, no activation dynamics: dLM/dt = totalLengthRate is constant between
        # the kinks, which Euler integrates exactly (round-off only)
        limit = 1e-9 * c.p.F0
    key = f"{_version(me_path)}/ME-Euler-0.1ms/{name}"
    figures[key] = dict(dFT_N=dFT, dFT_over_F0=dFT / c.p.F0, dLM_over_LMopt=dLM / c.p.LMopt,
                        limit_N=limit, max_dFTdt=rate, limit=limit / c.p.F0)
    print(f"\n{key}: max|dFT| = {dFT:.3e} N = {dFT / c.p.F0:.2e} F0 (limit h max|dFT/dt| = "
          f"{limit:.3e} N), |dLM| = {dLM / c.p.LMopt:.2e} LMopt, |da| = {da:.2e}")
    assert np.all(np.isfinite(got["tendonForce"]))
    assert dFT <= limit, key


def test_euler_is_first_order(me_path, figures):
    """Halving the Euler step halves the error: the disagreement is the integrator's."""
    c = build_case("twitch", me_path)
    ref = reference(c)
    errs = []
    for h in (2e-4, 1e-4):
        res = simulate_me(me_path, c, "Euler", h)
        errs.append(float(np.max(np.abs(on_grid(res, c, "tendonForce") - ref["tendonForce"]))))
    ratio = errs[0] / errs[1]
    figures[f"{_version(me_path)}/ME-Euler-order/twitch"] = dict(err_0p2ms_N=errs[0],
                                                                 err_0p1ms_N=errs[1], ratio=ratio)
    print(f"\nEuler twitch: max|dFT| {errs[0]:.3e} N at 0.2 ms, {errs[1]:.3e} N at 0.1 ms, "
          f"ratio {ratio:.3f}")
    assert 1.7 <= ratio <= 2.3, ratio


# --- low-level ME: the semantics at one point --------------------------------------------

def _me_init(path, params=None, inputs=None, logging_on=True):
    inst = hillme.MEInstance(path, logging_on=logging_on)
    inst.initialize(params or {}, inputs or {})
    return inst


def _snapshot(inst):
    names = list(R.ME_UNKNOWNS) + list(INPUTS)
    return (hillme.bits(inst.states()), hillme.bits(inst.derivatives()),
            hillme.bits([inst.get(n)[n] for n in names]))


@pytest.mark.parametrize("tendon", [1, 2])
@pytest.mark.parametrize("dynamics", [1, 2])
def test_derivatives_are_the_laws(me_path, tendon, dynamics):
    """At arbitrary states and inputs the derivatives and outputs are the reference's laws."""
    p = cases.base_params(me_path)
    m = R.Muscle(p)
    rng = np.random.default_rng(7)
    with _me_init(me_path, dict(tendonModel=tendon, activationDynamics=dynamics)) as inst:
        assert inst.nx == 2
        for _ in range(20):
            LM = p.LMopt * rng.uniform(0.7, 1.3)
            x = (LM, rng.uniform(0.05, 0.95))
            inp = dict(totalLength=LM + p.LTs * (1 + rng.uniform(0.1, 1.0) * p.eps0),
                       totalLengthRate=rng.uniform(-0.5, 0.2), activation=rng.uniform(0.05, 1),
                       excitation=rng.uniform(0, 1))
            inst.set_time(0.01)
            inst.set_states(x)
            inst.set(**inp)
            want = R.me_values(m, x, inp, tendon, dynamics)
            dx = inst.derivatives()
            got = inst.get(*R.ME_UNKNOWNS)
            assert np.allclose(inst.states(), x, rtol=0, atol=0)
            assert dx[0] == pytest.approx(want["muscleVelocity"], rel=1e-10, abs=1e-12)
            assert dx[1] == pytest.approx(want["activationRate"], rel=1e-10, abs=1e-12)
            for n in R.ME_UNKNOWNS:
                assert got[n] == pytest.approx(want[n], rel=1e-10, abs=1e-9 * p.F0 if
                                               n == "tendonForce" else 1e-12), (n, x, inp)


@pytest.mark.parametrize("tendon", [1, 2])
@pytest.mark.parametrize("dynamics", [1, 2])
def test_initialisation_as_cs(me_path, tendon, dynamics):
    """Initial states = the CS initialisation (static equilibrium; a = u; rigid LM = L - LTs)."""
    p = cases.base_params(me_path)
    inputs = dict(totalLength=p.LMopt + p.LTs + 0.005, totalLengthRate=0.0, activation=0.6,
                  excitation=0.4)
    params = dict(tendonModel=tendon, activationDynamics=dynamics)
    with _me_init(me_path, params, inputs) as inst:
        x = inst.states()
        dx = inst.derivatives()
    with hillfmu.Instance(me_path) as cs:
        cs.initialize(params, inputs)
        lm = cs.get("muscleLength")["muscleLength"]
        act = cs.get("muscleActivation")["muscleActivation"]
    assert x[0] == lm
    if dynamics == 2:
        assert x[1] == act == inputs["excitation"]
        assert dx[1] == 0.0
    if tendon == 1:
        a = inputs["excitation"] if dynamics == 2 else inputs["activation"]
        assert lm == pytest.approx(R.Muscle(p).equilibrium(inputs["totalLength"], a), abs=1e-12)
        assert abs(dx[0]) < 1e-9
    else:
        assert lm == pytest.approx(inputs["totalLength"] - p.LTs, abs=1e-15)


# --- refused ME call sequences ----------------------------------------------------------

def _expect_error(call, what):
    with pytest.raises(FMICallException) as e:
        call()
    assert e.value.status == hillme.FMI_ERROR, f"{what}: status {e.value.status}"


def _error_text(inst):
    return "\n".join(m for (st, _c, m) in inst.messages if st >= hillme.FMI_ERROR)


def _assert_logged(inst, *alternatives):
    text = _error_text(inst)
    assert any(a.lower() in text.lower() for a in alternatives), \
        f"no Error message naming any of {alternatives}; messages:\n{text or '(none)'}"


def _running(path, logging_on=True):
    """An ME instance in Continuous-Time Mode at t = 0.02 with states and inputs set."""
    p = cases.base_params(path)
    inst = _me_init(path, dict(activationDynamics=2), dict(totalLength=p.LMopt + p.LTs,
                                                           excitation=0.5), logging_on)
    inst.set_time(0.02)
    inst.set_states([p.LMopt * 0.98, 0.3])
    inst.set(excitation=0.8, totalLength=p.LMopt + p.LTs + 0.001)
    return inst


def test_get_derivatives_before_initialisation(me_path):
    with hillme.MEInstance(me_path, logging_on=True) as inst:
        _expect_error(lambda: inst.derivatives(), "derivatives in Instantiated")
        _assert_logged(inst, "not allowed in Instantiated")
        inst.messages.clear()
        # still usable
        inst.initialize({}, {})
        assert np.all(np.isfinite(inst.derivatives()))


@pytest.mark.parametrize("index", [0, 1])
@pytest.mark.parametrize("value", [math.nan, math.inf])
def test_set_states_not_finite(me_path, index, value):
    with _running(me_path) as inst:
        before = _snapshot(inst)
        inst.messages.clear()
        x = list(inst.states())
        x[index] = value
        _expect_error(lambda: inst.set_states(x), f"setContinuousStates x[{index}] = {value}")
        _assert_logged(inst, f"'{R.ME_STATES[index]}' (x[{index}])")
        _assert_logged(inst, "not finite")
        assert _snapshot(inst) == before, "a refused setContinuousStates changed the instance"


@pytest.mark.parametrize("n", [0, 1, 3])
def test_wrong_number_of_states(me_path, n):
    with _running(me_path) as inst:
        before = _snapshot(inst)
        x = [0.12, 0.5, 0.5]  # the buffer is long enough; n is what the call claims
        for what, call in [("setContinuousStates", lambda: inst.set_states(x, n)),
                           ("getContinuousStates", lambda: inst.states(n)),
                           ("getDerivatives", lambda: inst.derivatives(n)),
                           ("getNominals", lambda: inst.fmu.getNominalsOfContinuousStates(
                               (c_double * 3)(), n))]:
            inst.messages.clear()
            _expect_error(call, f"{what} with nx = {n}")
            _assert_logged(inst, f"nx = {n}")
            _assert_logged(inst, "2 continuous states")
            assert _snapshot(inst) == before, f"refused {what} changed the instance"


@pytest.mark.parametrize("t", [math.nan, math.inf])
def test_set_time_not_finite(me_path, t):
    with _running(me_path) as inst:
        before = _snapshot(inst)
        inst.messages.clear()
        _expect_error(lambda: inst.set_time(t), f"setTime({t})")
        _assert_logged(inst, "time = ")
        _assert_logged(inst, "not finite")
        assert _snapshot(inst) == before


def _do_step(inst, t, h):
    """fmi2DoStep / fmi3DoStep called directly (fmpy's ME classes do not offer it)."""
    if inst.version == 2:
        f = inst.fmu.dll.fmi2DoStep
        f.argtypes = [c_void_p, c_double, c_double, c_int]
        f.restype = c_int
        return f(inst.fmu.component, t, h, 1)
    f = inst.fmu.dll.fmi3DoStep
    f.argtypes = [c_void_p, c_double, c_double, c_bool, POINTER(c_bool), POINTER(c_bool),
                  POINTER(c_bool), POINTER(c_double)]
    f.restype = c_int
    b1, b2, b3, last = c_bool(), c_bool(), c_bool(), c_double()
    return f(inst.fmu.component, t, h, True, byref(b1), byref(b2), byref(b3), byref(last))


def test_do_step_on_model_exchange_instance(me_path):
    with _running(me_path) as inst:
        before = _snapshot(inst)
        inst.messages.clear()
        assert _do_step(inst, 0.02, 1e-3) == hillme.FMI_ERROR
        _assert_logged(inst, "DoStep is a Co-Simulation function")
        assert _snapshot(inst) == before


def _me_calls_on_cs(inst):
    """(name, call returning the status) of ME-only functions, called on a CS instance."""
    dll, comp = inst.fmu.dll, inst.fmu.component
    x = (c_double * 2)(0.12, 0.5)
    if inst.version == 2:
        pre = "fmi2"
        calls = [("SetTime", [c_double], (0.01,)),
                 ("SetContinuousStates", [POINTER(c_double), c_size_t], (x, 2)),
                 ("GetContinuousStates", [POINTER(c_double), c_size_t], (x, 2)),
                 ("GetDerivatives", [POINTER(c_double), c_size_t], (x, 2)),
                 ("EnterContinuousTimeMode", [], ()),
                 ("EnterEventMode", [], ())]
    else:
        pre = "fmi3"
        calls = [("SetTime", [c_double], (0.01,)),
                 ("SetContinuousStates", [POINTER(c_double), c_size_t], (x, 2)),
                 ("GetContinuousStates", [POINTER(c_double), c_size_t], (x, 2)),
                 ("GetContinuousStateDerivatives", [POINTER(c_double), c_size_t], (x, 2)),
                 ("EnterContinuousTimeMode", [], ())]
    out = []
    for name, argtypes, args in calls:
        f = getattr(dll, pre + name)
        f.argtypes = [c_void_p] + argtypes
        f.restype = c_int
        out.append((pre + name, (lambda f=f, args=args: f(comp, *args))))
    return out


def test_model_exchange_functions_on_cs_instance(me_path):
    p, sched, tm = cases.case("sine_foh_a1", me_path)

    def steps(inst, k0, k1):
        for k in range(k0, k1):
            inst.set(totalLength=sched.L[k], totalLengthRate=sched.Ldot[k], activation=sched.a[k])
            inst.do_step(float(sched.times[k]), float(sched.times[k + 1] - sched.times[k]))
        return hillme.bits(list(inst.outputs().values()))

    with hillfmu.Instance(me_path) as clean:
        clean.initialize({}, dict(totalLength=sched.L[0], totalLengthRate=sched.Ldot[0],
                                  activation=sched.a[0]))
        want = steps(clean, 0, 20)
    with hillfmu.Instance(me_path, logging_on=True) as inst:
        inst.initialize({}, dict(totalLength=sched.L[0], totalLengthRate=sched.Ldot[0],
                                 activation=sched.a[0]))
        steps(inst, 0, 10)
        before = hillme.bits(list(inst.outputs().values()))
        for name, call in _me_calls_on_cs(inst):
            inst.messages.clear()
            status = call()
            assert status == hillme.FMI_ERROR, f"{name} on a CS instance returned {status}"
            _assert_logged(inst, f"{name} is a Model Exchange function")
            assert hillme.bits(list(inst.outputs().values())) == before, name
        assert steps(inst, 10, 20) == want, "the CS run differs after the refused ME calls"


# --- the ME FMU state -------------------------------------------------------------------

def _probe(inst, p, n=15, seed=3):
    """A fixed sequence of ME calls; returns everything read (bits)."""
    rng = np.random.default_rng(seed)
    rows = []
    x = inst.states()
    for j in range(n):
        inst.set_time(0.03 + 1e-3 * j)
        inst.set(totalLength=p.LMopt + p.LTs + rng.uniform(-0.002, 0.004),
                 totalLengthRate=rng.uniform(-0.1, 0.1), activation=rng.uniform(0, 1),
                 excitation=rng.uniform(0, 1))
        dx = inst.derivatives()
        x = x + 1e-3 * dx  # an explicit Euler step, as an importer would
        inst.set_states(x)
        inst.completed_step()
        rows.append(hillme.bits(np.concatenate([inst.states(), inst.derivatives(),
                                                [inst.get(u)[u] for u in R.ME_UNKNOWNS]])))
    return rows


@pytest.mark.parametrize("tendon", [1, 2])
def test_me_state_round_trip(me_path, tendon):
    p = cases.base_params(me_path)
    params = dict(tendonModel=tendon, activationDynamics=2)
    with _me_init(me_path, params, dict(totalLength=p.LMopt + p.LTs, excitation=0.3)) as inst:
        _probe(inst, p, 5, seed=1)
        saved = _snapshot(inst)
        s = inst.get_state()
        data = inst.serialize(s)
        first = _probe(inst, p)
        assert _snapshot(inst) != saved
        inst.set_state(s)
        assert _snapshot(inst) == saved, "setFMUState did not restore states/derivatives/values"
        assert _probe(inst, p) == first, "continuing after setFMUState differs"
        inst.set_state(inst.deserialize(data))
        assert _snapshot(inst) == saved
        assert _probe(inst, p) == first, "continuing after deserialisation differs"
        inst.free_state(s)
    # into a fresh instance initialised differently
    with _me_init(me_path, dict(tendonModel=3 - tendon),
                  dict(totalLength=0.15, activation=0.9)) as other:
        other.set_state(other.deserialize(data))
        assert _snapshot(other) == saved
        assert _probe(other, p) == first, "deserialised ME state in a new instance differs"


# --- the muscle set (Gait10dof18musc): the same smoke, two muscles driven ------------------

SET = "Gait10dof18musc"
SET_MUSCLES = {"soleus_r": (0.1, 0.13), "vasti_l": (0.15, 0.2)}  # activation pulses (s)


@pytest.fixture
def set_path(fmu_path):
    from conftest import FMU_DIR, _require
    path = _require(FMU_DIR / _version(fmu_path) / f"{SET}.fmu")
    return hillme.require_me(path)


def _set_params(md, muscle) -> R.Params:
    by = {v.name: v for v in md.modelVariables}
    names = dict(R.PARAM_NAMES, **R.ACTIVATION_PARAM_NAMES)
    return R.Params(**{attr: float(by[f"{muscle}.{n}"].start) for n, attr in names.items()})


def test_muscle_set_model_exchange_twitch(set_path, figures):
    md = hillfmu.model_description(set_path)
    by = {v.name: v for v in md.modelVariables}
    muscles = list(dict.fromkeys(v.name.split(".")[0] for v in md.modelVariables
                                 if "." in v.name))  # in the set's order
    assert md.numberOfContinuousStates == 2 * len(muscles) == 36
    states = [d.variable.derivative.name for d in md.derivatives]
    assert states == [f"{m}.{s}" for m in muscles for s in R.ME_STATES], states[:4]
    assert [d.variable.name for d in md.derivatives] == \
        [f"{m}.{s}" for m in muscles for s in R.ME_DERIVATIVES]
    t = R.grid(0.3, H)
    tk = t[:-1]
    cs_cases = {}
    for m, (t_on, t_off) in SET_MUSCLES.items():
        p = _set_params(md, m)
        L = float(by[f"{m}.totalLength"].start)
        zero = np.zeros(len(tk))
        cs_cases[m] = MECase(f"set-{m}", p, 1, 1, t, np.full(len(tk), L), zero,
                             _levels(tk, [(t_on, 1.0), (t_off, 0.0)]), zero.copy())
    # the input table: both activations as staircases
    rows = [(0.0, 0.0, 0.0)]
    edges = sorted({e for pulse in SET_MUSCLES.values() for e in pulse})
    for e in edges:
        before = [float(cs_cases[m].a[int(round(e / H)) - 1]) for m in SET_MUSCLES]
        after = [float(cs_cases[m].a[int(round(e / H))]) for m in SET_MUSCLES]
        rows += [(e, *before), (e, *after)]
    rows.append((0.3, 0.0, 0.0))
    table = np.array(rows, dtype=[("time", np.float64)] +
                     [(f"{m}.activation", np.float64) for m in SET_MUSCLES])
    outs = [f"{m}.{n}" for m in SET_MUSCLES for n in ("tendonForce", "muscleLength")]
    # the scipy reference implements the thesis' law without pennation (the set's own
    # law-2 muscles are checked against their CS interface in test_muscle_set.py)
    law1 = {**{f"{m}.forceVelocityLaw": 1 for m in SET_MUSCLES},
            **{f"{m}.pennationAngleAtOptimal": 0.0 for m in SET_MUSCLES}}
    hillme.live_fmi2_logger()
    res = fmpy.simulate_fmu(hillfmu.unzipdir(set_path), fmi_type="ModelExchange",
                            start_time=0.0, stop_time=0.3, solver="CVode",
                            relative_tolerance=CVODE_RTOL, output_interval=H, input=table,
                            output=outs, start_values=law1)
    # the CS interface of the same FMU, the same inputs (rtol 1e-10)
    cs = {o: np.empty(len(t)) for o in outs}
    with hillfmu.Instance(set_path) as inst:
        inst.initialize(dict(relativeTolerance=1e-10, **law1), {})
        for k in range(len(t)):
            if k < len(tk):
                inst.set(**{f"{m}.activation": float(cs_cases[m].a[k]) for m in SET_MUSCLES})
            vals = inst.get(*outs)
            for o in outs:
                cs[o][k] = vals[o]
            if k < len(tk):
                inst.do_step(float(t[k]), H)
    for m, c in cs_cases.items():
        ref = reference(c)
        got = {n: on_grid(res, c, f"{m}.{n}") for n in ("tendonForce", "muscleLength")}
        tol_lm = CVODE_RTOL * (float(np.max(ref["muscleLength"])) + (c.p.LTs * c.p.eps0))
        lim_ft = CVODE_SAFETY * tol_lm * float(ref["dFTdLM"].max())
        dFT = float(np.max(np.abs(got["tendonForce"] - ref["tendonForce"])))
        cFT = float(np.max(np.abs(got["tendonForce"] - cs[f"{m}.tendonForce"])))
        dLM = float(np.max(np.abs(got["muscleLength"] - ref["muscleLength"])))
        key = f"{_version(set_path)}/ME-CVode/{SET}-{m}-twitch"
        figures[key] = dict(dFT_N=dFT, dFT_over_F0=dFT / c.p.F0, dLM_over_LMopt=dLM / c.p.LMopt,
                            ME_vs_CS_dFT_N=cFT, limit=lim_ft / c.p.F0)
        print(f"\n{key}: ME-vs-ref max|dFT| = {dFT:.3e} N = {dFT / c.p.F0:.2e} F0, ME-vs-CS "
              f"{cFT:.3e} N = {cFT / c.p.F0:.2e} F0 (limit {lim_ft:.2e} N)")
        assert ref["tendonForce"].max() > 0.1 * c.p.F0, m  # the twitch produces force
        assert dFT <= lim_ft and cFT <= lim_ft and dLM <= CVODE_SAFETY * tol_lm, key


def test_set_states_outside_continuous_time_mode(me_path):
    """SetContinuousStates only in Continuous-Time Mode (docs/model-exchange.md)."""
    p = cases.base_params(me_path)
    with hillme.MEInstance(me_path, logging_on=True) as inst:
        inst.messages.clear()
        _expect_error(lambda: inst.set_states([p.LMopt, 0.2]), "in Instantiated")
        _assert_logged(inst, "not allowed in Instantiated")
        inst.enter_init()
        inst.set(totalLength=p.LMopt + p.LTs)
        inst.exit_init()
        x0 = hillme.bits(inst.states())  # Event Mode after the initialisation
        inst.messages.clear()
        _expect_error(lambda: inst.set_states([p.LMopt, 0.2]), "in Event Mode")
        _assert_logged(inst, "not allowed in Event Mode")
        assert hillme.bits(inst.states()) == x0
        inst.event_iteration()
        inst.fmu.enterContinuousTimeMode()
        inst.set_states([p.LMopt, 0.2])  # now allowed
        assert list(inst.states()) == [p.LMopt, 0.2]


@pytest.mark.parametrize("lm", [0.0, -0.01])
def test_nonpositive_muscle_length_refused(me_path, lm):
    with _running(me_path) as inst:
        before = _snapshot(inst)
        inst.messages.clear()
        _expect_error(lambda: inst.set_states([lm, 0.3]), f"LM = {lm}")
        _assert_logged(inst, "'muscleLength' (x[0])")
        assert _snapshot(inst) == before


def test_state_of_the_other_interface_refused(me_path):
    """An FMU state restores only into an instance of the interface it was taken from."""
    p = cases.base_params(me_path)
    with _running(me_path) as me:
        me_data = me.serialize(me.get_state())
        me_before = _snapshot(me)
        with hillfmu.Instance(me_path, logging_on=True) as cs:
            cs.initialize({}, dict(totalLength=p.LMopt + p.LTs, activation=0.5))
            cs.do_step(0.0, 0.01)
            cs_data = cs.serialize(cs.get_state())
            cs_before = hillme.bits(list(cs.outputs().values()))
            for inst, foreign, before, snap in [
                    (cs, me_data, cs_before, lambda: hillme.bits(list(cs.outputs().values()))),
                    (me, cs_data, me_before, lambda: _snapshot(me))]:
                inst.messages.clear()
                with pytest.raises(FMICallException) as e:
                    inst.set_state(inst.deserialize(foreign))
                assert e.value.status == hillme.FMI_ERROR
                text = _error_text(me) + _error_text(cs)  # FMI 2's logger proxy is shared
                assert "ModelExchange" in text and "CoSimulation" in text, text
                assert snap() == before
