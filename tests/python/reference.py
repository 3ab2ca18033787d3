"""Independent numpy/scipy reference of the HillMuscle model.

Written from docs/model.md only (the contract), not from the Rust code.
See docs/reference.md for what it is, its tolerance and where it refuses to go.

Units are SI throughout.  A run is described by a *schedule*: communication
points t_0 < t_1 < ... < t_N and, for every step k (t_k -> t_{k+1}), the inputs
the master sets at t_k: totalLength L_k, totalLengthRate Ldot_k and activation a_k.
Within the step L(t) = L_k + Ldot_k (t - t_k) and a = a_k (docs/model.md section 3).
The outputs reported for t_{k+1} are those at the end of step k, with L
extrapolated and the inputs of step k still held (what a master reads right after
doStep, before it sets new inputs).

Activation dynamics (docs/model.md section 1, "Activation dynamics"): with
activation_dynamics = 2 the schedule's excitation u_k is held during step k and the
activation a is a state, da/dt = (u - a) / tau(a, u), integrated together with LM
(elastic tendon) or alone (rigid tendon); the activation input is then ignored.
activation_dynamics = 1 (the default) is the model above, unchanged.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, asdict, replace
from typing import Dict, Iterable, List, Optional, Sequence

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

# FMU parameter name -> attribute of Params
PARAM_NAMES = {
    "maxIsometricForce": "F0",
    "optimalMuscleLength": "LMopt",
    "tendonSlackLength": "LTs",
    "tendonStrainAtMaxForce": "eps0",
    "tendonShapeFactor": "JT",
    "maxContractionVelocity": "vmax",
    "hillCurvature": "k",
    "forceLengthCenter": "mu",
    "forceLengthWidth": "sigma",
    "passiveC1": "C1",
    "passiveC2": "C2",
}

# Parameters of the activation dynamics (docs/model.md section 1); kept apart from
# PARAM_NAMES so that FMUs without activation dynamics still work with Params.
ACTIVATION_PARAM_NAMES = {
    "activationTimeConstant": "tau_act",
    "deactivationTimeConstant": "tau_deact",
}

ACTIVATION_NONE = 1  # activationDynamics = 1: the activation input is a
ACTIVATION_FIRST_ORDER = 2  # activationDynamics = 2: a is a state driven by excitation

OUTPUT_NAMES = (
    "tendonForce",
    "muscleLength",
    "tendonLength",
    "muscleVelocity",
    "tendonVelocity",
    "activeForce",
    "passiveForce",
    "dampingForce",
)


class SingularRegion(RuntimeError):
    """The reference was driven where the contract needs a regularisation."""


class NonUniqueEquilibrium(RuntimeError):
    """Static equilibrium is not unique where docs/model.md §3 fixes only the FMU's choice (not copied here)."""


@dataclass(frozen=True)
class Params:
    F0: float = 289.0
    LMopt: float = 0.123
    LTs: float = 0.01845
    eps0: float = 0.053
    JT: float = 3.0
    vmax: float = 1.23
    k: float = 0.25
    mu: float = 0.123
    sigma: float = 0.025125
    C1: float = 1.0
    C2: float = 1.0
    tau_act: float = 0.010  # activationTimeConstant (s)
    tau_deact: float = 0.040  # deactivationTimeConstant (s)

    @classmethod
    def from_model_description(cls, md, overrides: Optional[Dict[str, float]] = None) -> "Params":
        """Start values of the FMU's parameters (fmpy ModelDescription), then
        `overrides` given by FMU variable name (e.g. {"tendonSlackLength": 0.0615})."""
        values = {}
        by_name = {v.name: v for v in md.modelVariables}
        for fmu_name, attr in PARAM_NAMES.items():
            v = by_name[fmu_name]
            if v.start is None:
                raise ValueError(f"parameter {fmu_name} has no start value")
            values[attr] = float(v.start)
        # activation time constants: the FMU's start values where it declares them,
        # else the defaults of docs/model.md section 1 (an FMU without activation dynamics)
        for fmu_name, attr in ACTIVATION_PARAM_NAMES.items():
            v = by_name.get(fmu_name)
            if v is not None and v.start is not None:
                values[attr] = float(v.start)
        names = dict(PARAM_NAMES, **ACTIVATION_PARAM_NAMES)
        for fmu_name, value in (overrides or {}).items():
            if fmu_name in names:
                values[names[fmu_name]] = float(value)
        return cls(**values)

    def fmu_values(self) -> Dict[str, float]:
        """The muscle parameters of docs/model.md section 2 by FMU name (not the
        activation time constants: see activation_values)."""
        d = asdict(self)
        return {fmu: d[attr] for fmu, attr in PARAM_NAMES.items()}

    def activation_values(self) -> Dict[str, float]:
        """activationTimeConstant and deactivationTimeConstant by FMU name."""
        d = asdict(self)
        return {fmu: d[attr] for fmu, attr in ACTIVATION_PARAM_NAMES.items()}

    def with_(self, **kw) -> "Params":
        return replace(self, **kw)


class Muscle:
    """The constitutive laws and the evolution law of docs/model.md section 1."""

    def __init__(self, p: Params):
        self.p = p
        self.LT0 = p.LTs * (1.0 + p.eps0)  # (4.5)
        self.alpha = p.k * p.F0  # (3.39)
        self.beta = p.k * p.vmax  # (3.40)
        self.min_margin = math.inf  # min over RHS evaluations of (tau + alpha) / alpha

    # --- constitutive laws -------------------------------------------------------
    def tendon_force(self, LT):
        p = self.p
        x = p.JT * (LT - p.LTs) / (self.LT0 - p.LTs)
        if LT < p.LTs:
            return 0.0
        return p.F0 / math.expm1(p.JT) * math.expm1(x)  # (4.6)

    def passive_force(self, LM):
        p = self.p
        lam = LM / p.LMopt
        if lam < 1.0:
            return 0.0
        s = lam * lam - 1.0
        return 2.0 * p.C1 * lam / p.LMopt * s * math.exp(p.C2 * s * s)  # (4.9)

    def fL(self, LM):
        p = self.p
        return math.exp(-((LM - p.mu) ** 2) / (2.0 * p.sigma ** 2))  # (3.7)

    # --- evolution law ------------------------------------------------------------
    def velocity(self, LM, L, a):
        """dLM/dt (3.38) for total length L and activation a."""
        FT = self.tendon_force(L - LM)
        tau = FT - self.passive_force(LM)  # (3.34)
        tau0 = self.p.F0 * self.fL(LM) * a  # (3.35)
        den = tau + self.alpha
        margin = den / self.alpha
        if margin < self.min_margin:
            self.min_margin = margin
        if margin < 0.1:
            raise SingularRegion(
                f"tau + alpha = {den:g} N (< 0.1 alpha, where the FMU regularises) at LM={LM!r}, L={L!r}: "
                "compressive net force, the FMU regularises here")
        return self.beta * (tau - tau0) / den

    def outputs_elastic(self, LM, L, Ldot, a) -> Dict[str, float]:
        p = self.p
        LT = L - LM
        FT = self.tendon_force(LT)
        FPE = self.passive_force(LM)
        v = self.velocity(LM, L, a)
        kappa = p.F0 / p.vmax * self.fL(LM) * a  # (3.28, 3.29)
        FM = kappa * (v + p.vmax) if v >= -p.vmax else 0.0  # (3.26)
        FD = FT - FPE - FM
        return dict(tendonForce=FT, muscleLength=LM, tendonLength=LT, muscleVelocity=v,
                    tendonVelocity=Ldot - v, activeForce=FM, passiveForce=FPE, dampingForce=FD)

    def outputs_rigid(self, L, Ldot, a) -> Dict[str, float]:
        """Rigid-tendon closed form (docs/model.md section 1): LT = LTs, dLM/dt = dL/dt."""
        p = self.p
        LM = L - p.LTs
        v = Ldot
        if v >= 0.9 * self.beta:
            raise SingularRegion(f"rigid mode: dLM/dt = {v:g} near the pole beta = {self.beta:g}")
        FPE = self.passive_force(LM)
        tau0 = p.F0 * self.fL(LM) * a
        tau = (self.beta * tau0 + self.alpha * v) / (self.beta - v)
        FT = max(0.0, FPE + tau)
        kappa = p.F0 / p.vmax * self.fL(LM) * a
        FM = kappa * (v + p.vmax) if v >= -p.vmax else 0.0
        FD = FT - FPE - FM
        return dict(tendonForce=FT, muscleLength=LM, tendonLength=p.LTs, muscleVelocity=v,
                    tendonVelocity=0.0, activeForce=FM,
                    passiveForce=FPE, dampingForce=FD)

    # --- activation dynamics (docs/model.md section 1) ---------------------------------
    def activation_time_constant(self, a, u):
        """tau(a, u): tau_act (0.5 + 1.5 a) when activating (u > a), else
        tau_deact / (0.5 + 1.5 a) (Thelen 2003, after Winters 1995)."""
        p = self.p
        if u > a:
            return p.tau_act * (0.5 + 1.5 * a)
        return p.tau_deact / (0.5 + 1.5 * a)

    def activation_rate(self, a, u):
        """da/dt = (u - a) / tau(a, u)."""
        return (u - a) / self.activation_time_constant(a, u)

    # --- static equilibrium ---------------------------------------------------------
    def equilibrium(self, L, a) -> float:
        """LM with dLM/dt = 0 for total length L and activation a (docs/model.md section 3).

        Inactive and L - LTs <= LMopt: not unique (slack tendon, unstretched muscle);
        the convention is the tendon just taut, LM = L - LTs."""
        p = self.p
        if not (L > p.LTs):
            raise SingularRegion(f"L = {L} <= LTs: tendon slack at every muscle length")
        hi = L - p.LTs  # tendon just taut
        if a == 0.0:
            if hi <= p.LMopt:
                return hi
            # both stretched: FT(L - LM) = FPE(LM), unique in [LMopt, L - LTs]
            g = lambda LM: self.tendon_force(L - LM) - self.passive_force(LM)
            return brentq(g, p.LMopt, hi, xtol=1e-16, rtol=4 * np.finfo(float).eps, maxiter=500)

        def g(LM):
            with np.errstate(over="ignore"):
                try:
                    FT = self.tendon_force(L - LM)
                except OverflowError:
                    FT = math.inf
            return FT - self.passive_force(LM) - p.F0 * self.fL(LM) * a

        # g(hi) < 0; scan downwards for the sign changes
        grid = hi - (hi - 1e-6 * p.LMopt) * (1.0 - np.geomspace(1.0, 1e-9, 4000))
        grid = np.unique(np.concatenate([grid, np.linspace(1e-6 * p.LMopt, hi, 4000)]))
        vals = np.array([g(x) for x in grid])
        finite = np.isfinite(vals)
        sgn = np.sign(vals[finite])
        xs = grid[finite]
        changes = np.nonzero(np.diff(sgn) != 0)[0]
        if len(changes) == 0:
            raise SingularRegion(f"no active equilibrium for L={L}, a={a}")
        if len(changes) > 1:
            raise NonUniqueEquilibrium(f"{len(changes)} equilibria for L={L}, a={a}")
        i = changes[0]
        return brentq(g, xs[i], xs[i + 1], xtol=1e-16, rtol=4 * np.finfo(float).eps, maxiter=500)


@dataclass
class Schedule:
    """Communication points and the inputs held during each step."""

    times: np.ndarray  # N+1 points
    L: np.ndarray  # N values, set at t_k
    Ldot: np.ndarray  # N values
    a: np.ndarray  # N values
    init: tuple = None  # (L, Ldot, a) set before exitInitializationMode; default: step 0's
    u: np.ndarray = None  # N excitation values (activation dynamics); default: all 0
    init_u: float = None  # excitation set before exitInitializationMode; default: u[0]

    def __post_init__(self):
        self.times = np.asarray(self.times, dtype=float)
        self.L = np.asarray(self.L, dtype=float)
        self.Ldot = np.asarray(self.Ldot, dtype=float)
        self.a = np.asarray(self.a, dtype=float)
        n = len(self.times) - 1
        assert len(self.L) == len(self.Ldot) == len(self.a) == n
        if self.init is None:
            self.init = (float(self.L[0]), float(self.Ldot[0]), float(self.a[0]))
        self.u = np.zeros(n) if self.u is None else np.asarray(self.u, dtype=float)
        assert len(self.u) == n
        if self.init_u is None:
            self.init_u = float(self.u[0]) if n > 0 else 0.0

    @property
    def n_steps(self):
        return len(self.times) - 1

    def L_end(self, k):
        """totalLength extrapolated to the end of step k."""
        return self.L[k] + self.Ldot[k] * (self.times[k + 1] - self.times[k])


def simulate(p: Params, sched: Schedule, tendon_model: int = 1, rtol: float = 1e-12,
             atol: Optional[float] = None, activation_dynamics: int = ACTIVATION_NONE,
             atol_a: float = 1e-14) -> Dict[str, np.ndarray]:
    """Outputs at every communication point: index 0 after initialisation, index
    k+1 at the end of step k.  Returns a dict name -> array(N+1), plus "time".
    "muscleActivation" is the activation in force (the held input, or the state a).

    activation_dynamics = 2: a(t_0) = init_u (steady state), LM from the static
    equilibrium at that a; in each step da/dt = (u_k - a)/tau(a, u_k), integrated with
    LM as one system (elastic) or alone (rigid, FT from L, dL/dt and a at t_{k+1});
    atol_a is the absolute tolerance on a."""
    if activation_dynamics == ACTIVATION_FIRST_ORDER:
        return _simulate_first_order(p, sched, tendon_model, rtol, atol, atol_a)
    if activation_dynamics != ACTIVATION_NONE:
        raise ValueError("activation_dynamics must be 1 or 2")
    m = Muscle(p)
    if atol is None:
        atol = 1e-14 * p.LMopt
    N = sched.n_steps
    out = {name: np.empty(N + 1) for name in OUTPUT_NAMES}
    L0, Ldot0, a0 = sched.init

    def put(i, d):
        for name in OUTPUT_NAMES:
            out[name][i] = d[name]

    if tendon_model == 2:
        put(0, m.outputs_rigid(L0, Ldot0, a0))
        for k in range(N):
            put(k + 1, m.outputs_rigid(sched.L_end(k), sched.Ldot[k], sched.a[k]))
    elif tendon_model == 1:
        LM = m.equilibrium(L0, a0)
        put(0, m.outputs_elastic(LM, L0, Ldot0, a0))
        for k in range(N):
            tk, tk1 = sched.times[k], sched.times[k + 1]
            Lk, Ldk, ak = sched.L[k], sched.Ldot[k], sched.a[k]

            def rhs(t, y, Lk=Lk, Ldk=Ldk, ak=ak, tk=tk):
                return [m.velocity(y[0], Lk + Ldk * (t - tk), ak)]

            # restart at every communication point: the inputs may jump there
            sol = solve_ivp(rhs, (tk, tk1), [LM], method="Radau", rtol=rtol, atol=atol)
            if not sol.success:
                raise RuntimeError(f"reference integration failed in step {k}: {sol.message}")
            LM = float(sol.y[0, -1])
            put(k + 1, m.outputs_elastic(LM, sched.L_end(k), Ldk, ak))
    else:
        raise ValueError("tendon_model must be 1 or 2")
    out["muscleActivation"] = np.concatenate([[a0], sched.a])
    out["time"] = sched.times.copy()
    out["min_margin"] = m.min_margin
    return out


def _simulate_first_order(p: Params, sched: Schedule, tendon_model: int, rtol: float,
                          atol: Optional[float], atol_a: float) -> Dict[str, np.ndarray]:
    """activationDynamics = 2 (docs/model.md section 1): state (LM, a) or a alone."""
    m = Muscle(p)
    if atol is None:
        atol = 1e-14 * p.LMopt
    N = sched.n_steps
    names = OUTPUT_NAMES + ("muscleActivation",)
    out = {name: np.empty(N + 1) for name in names}
    L0, Ldot0, _ignored = sched.init  # the activation input is ignored in this mode
    u0 = float(sched.init_u)
    if not 0.0 <= u0 <= 1.0:
        raise ValueError(f"excitation {u0} outside [0, 1]")
    a = u0  # steady state of the activation dynamics

    def put(i, d, a):
        for name in OUTPUT_NAMES:
            out[name][i] = d[name]
        out["muscleActivation"][i] = a

    if tendon_model == 2:
        put(0, m.outputs_rigid(L0, Ldot0, a), a)
    elif tendon_model == 1:
        LM = m.equilibrium(L0, a)
        put(0, m.outputs_elastic(LM, L0, Ldot0, a), a)
    else:
        raise ValueError("tendon_model must be 1 or 2")
    for k in range(N):
        tk, tk1 = sched.times[k], sched.times[k + 1]
        Lk, Ldk, uk = sched.L[k], sched.Ldot[k], float(sched.u[k])
        if not 0.0 <= uk <= 1.0:
            raise ValueError(f"excitation {uk} outside [0, 1] in step {k}")
        if tendon_model == 1:
            def rhs(t, y, Lk=Lk, Ldk=Ldk, uk=uk, tk=tk):
                return [m.velocity(y[0], Lk + Ldk * (t - tk), y[1]), m.activation_rate(y[1], uk)]

            # restart at every communication point: the inputs may jump there
            sol = solve_ivp(rhs, (tk, tk1), [LM, a], method="Radau", rtol=rtol,
                            atol=[atol, atol_a])
            if not sol.success:
                raise RuntimeError(f"reference integration failed in step {k}: {sol.message}")
            LM, a = float(sol.y[0, -1]), float(sol.y[1, -1])
            put(k + 1, m.outputs_elastic(LM, sched.L_end(k), Ldk, a), a)
        else:
            sol = solve_ivp(lambda t, y, uk=uk: [m.activation_rate(y[0], uk)], (tk, tk1), [a],
                            method="Radau", rtol=rtol, atol=atol_a)
            if not sol.success:
                raise RuntimeError(f"reference integration failed in step {k}: {sol.message}")
            a = float(sol.y[0, -1])
            put(k + 1, m.outputs_rigid(sched.L_end(k), Ldk, a), a)
    out["time"] = sched.times.copy()
    out["min_margin"] = m.min_margin
    return out


# --- scenarios -----------------------------------------------------------------------

def grid(t_stop: float, h: float) -> np.ndarray:
    n = int(round(t_stop / h))
    return np.arange(n + 1) * h


def twitch(p: Params, h: float = 1e-3, t_stop: float = 0.3) -> Schedule:
    """docs/model.md section 4: L = LMopt + LTs constant, a = 1 for 0.1 <= t < 0.13."""
    t = grid(t_stop, h)
    tk = t[:-1]
    L = np.full(len(tk), p.LMopt + p.LTs)
    # decide on the integer step index so that float noise cannot move an edge
    k = np.arange(len(tk))
    a = np.where((k * h >= 0.1 - h * 1e-6) & (k * h < 0.13 - h * 1e-6), 1.0, 0.0)
    return Schedule(t, L, np.zeros(len(tk)), a)


def sine_foh(p: Params, a: float, h: float = 1e-3, t_stop: float = 1.0, amp: float = 0.05,
             freq: float = 1.0, L0: Optional[float] = None) -> Schedule:
    """L = L0 + amp LMopt sin(2 pi f t), rate input = exact derivative (first-order hold)."""
    L0 = p.LMopt + p.LTs if L0 is None else L0
    t = grid(t_stop, h)
    tk = t[:-1]
    w = 2 * math.pi * freq
    L = L0 + amp * p.LMopt * np.sin(w * tk)
    Ldot = amp * p.LMopt * w * np.cos(w * tk)
    return Schedule(t, L, Ldot, np.full(len(tk), a))


def sine_zoh(p: Params, a: float, h: float = 1e-3, t_stop: float = 1.0, amp: float = 0.05,
             freq: float = 1.0) -> Schedule:
    """Same path, sampled and held: rate input 0, L jumps at each communication point."""
    s = sine_foh(p, a, h, t_stop, amp, freq)
    return Schedule(s.times, s.L, np.zeros_like(s.Ldot), s.a)


def random_params(seed: int, base: Params) -> Params:
    rng = np.random.default_rng(seed)
    LMopt = rng.uniform(0.05, 0.2)
    return base.with_(
        F0=rng.uniform(100, 1000),
        LMopt=LMopt,
        LTs=rng.uniform(0.1, 1.0) * LMopt,
        eps0=rng.uniform(0.03, 0.08),
        JT=rng.uniform(2, 4),
        vmax=rng.uniform(5, 10) * LMopt,
        mu=LMopt,
        sigma=rng.uniform(0.15, 0.3) * LMopt,
    )


def activation_pattern(p: Params, h: float = 1e-3, t_stop: float = 0.4) -> Schedule:
    """Start inactive with the tendon just taut (L - LTs < LMopt), then
    a = 1 / 0.3 / 0.6 / 0.1 over 0.1 s each while L oscillates (FOH)."""
    L0 = 0.97 * p.LMopt + p.LTs
    s = sine_foh(p, 1.0, h=h, t_stop=t_stop, amp=0.02, freq=3.0, L0=L0)
    k = np.arange(s.n_steps)
    levels = np.array([1.0, 0.3, 0.6, 0.1])
    idx = np.minimum((k * h / 0.1 + 1e-9).astype(int), 3)
    a = levels[idx]
    return Schedule(s.times, s.L, s.Ldot, a, init=(float(s.L[0]), float(s.Ldot[0]), 0.0))


def rigid_schedule(p: Params, h: float = 1e-3, t_stop: float = 0.5) -> Schedule:
    """Rigid mode: L oscillating around LMopt + LTs (speed well below the pole),
    activation ramping in steps."""
    s = sine_foh(p, 1.0, h=h, t_stop=t_stop, amp=0.05, freq=1.0)
    k = np.arange(s.n_steps)
    a = np.round(np.clip(k * h / 0.25, 0, 1), 1)
    return Schedule(s.times, s.L, s.Ldot, a)


# --- scenarios with activation dynamics (activationDynamics = 2) ----------------------

def excitation_twitch(p: Params, h: float = 1e-3, t_stop: float = 0.3) -> Schedule:
    """The twitch of docs/model.md section 4 driven through the activation dynamics:
    L = LMopt + LTs constant, excitation u = 1 for 0.1 <= t_k < 0.13 (on the grid),
    else 0; the activation input is left at 0 (ignored in this mode)."""
    s = twitch(p, h=h, t_stop=t_stop)
    return Schedule(s.times, s.L, s.Ldot, np.zeros(s.n_steps), u=s.a.copy(), init_u=0.0)


EXCITATION_STEPS = ((0.0, 0.2), (0.1, 1.0), (0.35, 0.3), (0.55, 0.7), (0.75, 0.0))


def sine_excitation_steps(p: Params, h: float = 1e-3, t_stop: float = 1.0,
                          steps=EXCITATION_STEPS, a_input: float = 0.5) -> Schedule:
    """L = LMopt + LTs + 0.05 LMopt sin(2 pi t) (FOH, as sine_foh) with excitation
    steps (t_start, u): 0.2 from the start (so the run initialises active, a = 0.2),
    1 from 0.1 s, 0.3 from 0.35 s, 0.7 from 0.55 s, 0 from 0.75 s.  The activation
    input is held at a_input throughout (ignored with activationDynamics = 2)."""
    s = sine_foh(p, a_input, h=h, t_stop=t_stop)
    k = np.arange(s.n_steps)
    u = np.zeros(s.n_steps)
    for t0, level in steps:
        u[k * h >= t0 - h * 1e-6] = level
    return Schedule(s.times, s.L, s.Ldot, s.a, u=u, init_u=float(u[0]))


# --- Model Exchange right-hand side and its partial derivatives ------------------------
#
# Written by hand from the laws of docs/model.md section 1 (not from the FMU, not by
# differencing): the Model Exchange view of the model has the states
# x = (muscleLength LM, activationState aS) and the inputs totalLength L,
# totalLengthRate Ldot, activation a_in and excitation u.
#
#   elastic (tendon_model 1): dLM/dt = f1(LM, L, a)  (3.38), a = a_in (activation
#       dynamics none) or aS (firstOrder); LT = L - LM; FT = FT(LT) (4.6).
#   rigid (tendon_model 2):   dLM/dt = Ldot (the fibre moves with the path); LT = L - LM;
#       FT = max(0, FPE(LM) + tau(Ldot, LM, a)), tau = (beta tau0 + alpha v)/(beta - v).
#   activation state:         daS/dt = (u - aS)/tau(aS, u) (firstOrder), 0 (none).
#
# The partials hold where the laws are smooth (not at the kinks LT = LTs, LM = LMopt,
# u = aS, nor where the FMU regularises); the tests pick states away from them.

ME_STATES = ("muscleLength", "activationState")
ME_DERIVATIVES = ("muscleVelocity", "activationRate")
ME_INPUTS = ("totalLength", "totalLengthRate", "activation", "excitation")
ME_UNKNOWNS = ("tendonForce", "muscleLength", "tendonLength", "muscleActivation",
               "muscleVelocity", "activationRate")
ME_KNOWNS = ("totalLength", "totalLengthRate", "activation", "excitation", "muscleLength",
             "activationState")
CS_UNKNOWNS = ("tendonForce", "muscleLength", "tendonLength", "muscleActivation")
CS_KNOWNS = ME_INPUTS


def tendon_stiffness(m: "Muscle", LT: float) -> float:
    """dFT/dLT of (4.6): F0 JT / ((e^JT - 1)(LT0 - LTs)) exp(JT (LT - LTs)/(LT0 - LTs));
    0 below the slack length."""
    p = m.p
    if LT < p.LTs:
        return 0.0
    d = m.LT0 - p.LTs
    return p.F0 / math.expm1(p.JT) * p.JT / d * math.exp(p.JT * (LT - p.LTs) / d)


def passive_stiffness(m: "Muscle", LM: float) -> float:
    """dFPE/dLM of (4.9): with lambda = LM/LMopt, s = lambda^2 - 1,
    FPE = 2 C1/LMopt lambda s e^(C2 s^2), so
    dFPE/dLM = 2 C1/LMopt^2 e^(C2 s^2) (s + 2 lambda^2 + 4 C2 lambda^2 s^2)."""
    p = m.p
    lam = LM / p.LMopt
    if lam < 1.0:
        return 0.0
    s = lam * lam - 1.0
    return 2.0 * p.C1 / p.LMopt ** 2 * math.exp(p.C2 * s * s) * (
        s + 2.0 * lam * lam + 4.0 * p.C2 * lam * lam * s * s)


def force_length_slope(m: "Muscle", LM: float) -> float:
    """dfL/dLM of (3.7): -(LM - mu)/sigma^2 fL."""
    p = m.p
    return -(LM - p.mu) / p.sigma ** 2 * m.fL(LM)


def velocity_partials(m: "Muscle", LM: float, L: float, a: float) -> Dict[str, float]:
    """Partials of f1 = dLM/dt = beta (tau - tau0)/(tau + alpha) (3.38) with
    tau = FT(L - LM) - FPE(LM), tau0 = F0 fL(LM) a:
    df1/dtau = beta (alpha + tau0)/(tau + alpha)^2, df1/dtau0 = -beta/(tau + alpha),
    dtau/dLM = -FT' - FPE', dtau/dL = FT', dtau0/dLM = F0 a fL', dtau0/da = F0 fL."""
    p = m.p
    FT = m.tendon_force(L - LM)
    tau = FT - m.passive_force(LM)
    tau0 = p.F0 * m.fL(LM) * a
    den = tau + m.alpha
    if den < 0.1 * m.alpha:
        raise SingularRegion(f"tau + alpha = {den:g} N: the FMU regularises here")
    d_tau = m.beta * (m.alpha + tau0) / den ** 2
    d_tau0 = -m.beta / den
    kT = tendon_stiffness(m, L - LM)
    kP = passive_stiffness(m, LM)
    return dict(LM=d_tau * (-kT - kP) + d_tau0 * p.F0 * a * force_length_slope(m, LM),
                L=d_tau * kT, a=d_tau0 * p.F0 * m.fL(LM))


def rigid_force(m: "Muscle", LM: float, v: float, a: float) -> float:
    """The rigid fibre's force FT = max(0, FPE + tau), tau = (beta tau0 + alpha v)/(beta - v)
    at fibre length LM (docs/model.md section 1, rigid mode), v <= 0.9 beta."""
    p = m.p
    if v >= 0.9 * m.beta:
        raise SingularRegion(f"rigid mode: v = {v:g} near the pole beta = {m.beta:g}")
    tau0 = p.F0 * m.fL(LM) * a
    tau = (m.beta * tau0 + m.alpha * v) / (m.beta - v)
    return max(0.0, m.passive_force(LM) + tau)


def rigid_force_partials(m: "Muscle", LM: float, v: float, a: float) -> Dict[str, float]:
    """Partials of the rigid fibre's force where FPE + tau > 0:
    dFT/dLM = FPE' + beta/(beta - v) F0 a fL', dFT/dv = beta (alpha + tau0)/(beta - v)^2,
    dFT/da = beta F0 fL/(beta - v)."""
    p = m.p
    if rigid_force(m, LM, v, a) <= 0.0:
        raise SingularRegion("rigid force clipped at 0: no derivative")
    tau0 = p.F0 * m.fL(LM) * a
    q = m.beta / (m.beta - v)
    return dict(LM=passive_stiffness(m, LM) + q * p.F0 * a * force_length_slope(m, LM),
                v=m.beta * (m.alpha + tau0) / (m.beta - v) ** 2,
                a=q * p.F0 * m.fL(LM))


def activation_rate_partials(m: "Muscle", a: float, u: float) -> Dict[str, float]:
    """Partials of g = (u - a)/tau(a, u) (Thelen): activating (u > a),
    tau = tau_act (0.5 + 1.5 a): dg/da = -(tau + 1.5 tau_act (u - a))/tau^2, dg/du = 1/tau;
    deactivating (u < a), g = (u - a)(0.5 + 1.5 a)/tau_deact:
    dg/da = (1.5 (u - a) - (0.5 + 1.5 a))/tau_deact, dg/du = (0.5 + 1.5 a)/tau_deact."""
    p = m.p
    if u > a:
        tau = p.tau_act * (0.5 + 1.5 * a)
        return dict(a=-(tau + 1.5 * p.tau_act * (u - a)) / tau ** 2, u=1.0 / tau)
    if u < a:
        c = 0.5 + 1.5 * a
        return dict(a=(1.5 * (u - a) - c) / p.tau_deact, u=c / p.tau_deact)
    raise SingularRegion("u = a: the activation law switches its time constant here")


def me_values(m: "Muscle", x: Sequence[float], inputs: Dict[str, float], tendon_model: int,
              activation_dynamics: int) -> Dict[str, float]:
    """The Model Exchange unknowns (ME_UNKNOWNS) at states x = (LM, aS) and the inputs."""
    LM, aS = float(x[0]), float(x[1])
    L, Ldot = inputs["totalLength"], inputs["totalLengthRate"]
    first = activation_dynamics == ACTIVATION_FIRST_ORDER
    a = aS if first else inputs["activation"]
    out = dict(muscleLength=LM, tendonLength=L - LM, muscleActivation=a,
               activationRate=m.activation_rate(aS, inputs["excitation"]) if first else 0.0)
    if tendon_model == 1:
        out["tendonForce"] = m.tendon_force(L - LM)
        out["muscleVelocity"] = m.velocity(LM, L, a)
    else:
        out["tendonForce"] = rigid_force(m, LM, Ldot, a)
        out["muscleVelocity"] = Ldot
    return out


def me_jacobian(m: "Muscle", x: Sequence[float], inputs: Dict[str, float], tendon_model: int,
                activation_dynamics: int) -> np.ndarray:
    """d(ME_UNKNOWNS)/d(ME_KNOWNS) (rows, columns) from the hand-derived partials."""
    LM, aS = float(x[0]), float(x[1])
    L, Ldot, u = inputs["totalLength"], inputs["totalLengthRate"], inputs["excitation"]
    first = activation_dynamics == ACTIVATION_FIRST_ORDER
    a = aS if first else inputs["activation"]
    a_col = "activationState" if first else "activation"
    J = {(r, c): 0.0 for r in ME_UNKNOWNS for c in ME_KNOWNS}
    J["muscleLength", "muscleLength"] = 1.0
    J["tendonLength", "totalLength"] = 1.0
    J["tendonLength", "muscleLength"] = -1.0
    J["muscleActivation", a_col] = 1.0
    if tendon_model == 1:
        kT = tendon_stiffness(m, L - LM)
        J["tendonForce", "totalLength"] = kT
        J["tendonForce", "muscleLength"] = -kT
        d = velocity_partials(m, LM, L, a)
        J["muscleVelocity", "muscleLength"] = d["LM"]
        J["muscleVelocity", "totalLength"] = d["L"]
        J["muscleVelocity", a_col] = d["a"]
    else:
        d = rigid_force_partials(m, LM, Ldot, a)
        J["tendonForce", "muscleLength"] = d["LM"]
        J["tendonForce", "totalLengthRate"] = d["v"]
        J["tendonForce", a_col] = d["a"]
        J["muscleVelocity", "totalLengthRate"] = 1.0
    if first:
        g = activation_rate_partials(m, aS, u)
        J["activationRate", "activationState"] = g["a"]
        J["activationRate", "excitation"] = g["u"]
    return np.array([[J[r, c] for c in ME_KNOWNS] for r in ME_UNKNOWNS])


def cs_jacobian(m: "Muscle", LM: float, aS: float, inputs: Dict[str, float], tendon_model: int,
                activation_dynamics: int, lt_rigid: Optional[float] = None) -> np.ndarray:
    """d(CS_UNKNOWNS)/d(CS_KNOWNS) at the current state of a Co-Simulation instance:
    elastic, the state LM is held (FT = FT(L - LM)); rigid, LM = L - LT_rigid follows L
    (LT_rigid = LTs unless given), FT is the rigid fibre's force at v = Ldot."""
    L, Ldot = inputs["totalLength"], inputs["totalLengthRate"]
    first = activation_dynamics == ACTIVATION_FIRST_ORDER
    a = aS if first else inputs["activation"]
    J = {(r, c): 0.0 for r in CS_UNKNOWNS for c in CS_KNOWNS}
    if not first:
        J["muscleActivation", "activation"] = 1.0
    if tendon_model == 1:
        J["tendonForce", "totalLength"] = tendon_stiffness(m, L - LM)
        J["tendonLength", "totalLength"] = 1.0
    else:
        lt = m.p.LTs if lt_rigid is None else lt_rigid
        d = rigid_force_partials(m, L - lt, Ldot, a)
        J["tendonForce", "totalLength"] = d["LM"]
        J["tendonForce", "totalLengthRate"] = d["v"]
        if not first:
            J["tendonForce", "activation"] = d["a"]
        J["muscleLength", "totalLength"] = 1.0
    return np.array([[J[r, c] for c in CS_KNOWNS] for r in CS_UNKNOWNS])
