"""The scenarios shared by the tests, and a cache of their reference solutions."""

from __future__ import annotations

from functools import lru_cache
from typing import Dict, Tuple

import reference as R
import hillfmu

TWITCH_OVERRIDES = {"tendonSlackLength": 0.0615}  # LTs = 0.5 LMopt (docs/model.md section 4)


def base_params(path: str) -> R.Params:
    """Start values of the FMU's parameters (C1, C2 included)."""
    return R.Params.from_model_description(hillfmu.model_description(path))


def case(name: str, path: str) -> Tuple[R.Params, R.Schedule, int]:
    """(params, schedule, tendonModel) of a named scenario."""
    p0 = base_params(path)
    if name.startswith("twitch"):
        h = {"twitch": 1e-3, "twitch_h0.1ms": 1e-4, "twitch_h10ms": 1e-2,
             "twitch_h50ms": 5e-2}[name]
        p = p0.with_(LTs=0.5 * p0.LMopt)
        return p, R.twitch(p, h=h), 1
    if name == "sine_foh_a0.5":
        return p0, R.sine_foh(p0, 0.5), 1
    if name == "sine_foh_a1":
        return p0, R.sine_foh(p0, 1.0), 1
    if name.startswith("sine_foh_a1_h"):
        h = {"sine_foh_a1_h0.1ms": 1e-4, "sine_foh_a1_h10ms": 1e-2,
             "sine_foh_a1_h50ms": 5e-2}[name]
        return p0, R.sine_foh(p0, 1.0, h=h, t_stop=0.5), 1
    if name == "sine_zoh_a1":
        return p0, R.sine_zoh(p0, 1.0), 1
    if name == "sine_zoh_a0.5":
        return p0, R.sine_zoh(p0, 0.5, t_stop=0.5), 1
    if name.startswith("random"):
        seed = int(name[len("random"):])
        p = R.random_params(seed, p0)
        return p, R.activation_pattern(p), 1
    if name == "rigid":
        return p0, R.rigid_schedule(p0), 2
    raise KeyError(name)


ACCURACY_CASES = (
    ["twitch", "sine_foh_a0.5", "sine_foh_a1", "sine_zoh_a1", "sine_zoh_a0.5"]
    + [f"random{s}" for s in range(5)]
    + ["twitch_h0.1ms", "twitch_h10ms", "twitch_h50ms",
       "sine_foh_a1_h0.1ms", "sine_foh_a1_h10ms", "sine_foh_a1_h50ms"]
)


@lru_cache(maxsize=None)
def _ref(name: str, params: R.Params, tendon_model: int):
    p, sched, tm = case_cache(name, params)
    return R.simulate(p, sched, tendon_model=tm)


_cases: Dict = {}


def case_cache(name, params_key):
    return _cases[(name, params_key)]


def reference_for(name: str, path: str):
    """(params, schedule, tendonModel, reference outputs), cached across FMU versions."""
    p, sched, tm = case(name, path)
    key = (name, p)
    _cases[key] = (p, sched, tm)
    return p, sched, tm, _ref(name, p, tm)


# --- activation dynamics (activationDynamics = 2, docs/model.md section 1) -------------

# (activationTimeConstant, deactivationTimeConstant) of the case with non-default values
OTHER_TIME_CONSTANTS = {"activationTimeConstant": 0.005, "deactivationTimeConstant": 0.08}

ACTIVATION_CASES = ["ad_twitch", "ad_twitch_h10ms", "ad_sine_steps", "ad_sine_steps_tau",
                    "ad_random0", "ad_random3"]


def activation_case(name: str, path: str) -> Tuple[R.Params, R.Schedule]:
    """(params, schedule) of a named scenario with activation dynamics; the tendon
    model is chosen by the test (both are run)."""
    return activation_case_from(name, base_params(path))


def activation_case_from(name: str, p0: R.Params) -> Tuple[R.Params, R.Schedule]:
    """activation_case with the base parameters p0 given (no FMU needed)."""
    if name in ("ad_twitch", "ad_twitch_h10ms"):
        p = p0.with_(LTs=0.5 * p0.LMopt)  # docs/model.md section 4
        return p, R.excitation_twitch(p, h=1e-3 if name == "ad_twitch" else 1e-2)
    if name == "ad_sine_steps":
        return p0, R.sine_excitation_steps(p0)
    if name == "ad_sine_steps_tau":
        p = p0.with_(tau_act=OTHER_TIME_CONSTANTS["activationTimeConstant"],
                     tau_deact=OTHER_TIME_CONSTANTS["deactivationTimeConstant"])
        return p, R.sine_excitation_steps(p, t_stop=0.6)
    if name.startswith("ad_random"):
        # the random parameter sets of the mode-1 suite; their activation levels
        # (1 / 0.3 / 0.6 / 0.1, 0.1 s each, from rest) become the excitation
        p = R.random_params(int(name[len("ad_random"):]), p0)
        s = R.activation_pattern(p)
        return p, R.Schedule(s.times, s.L, s.Ldot, s.a, init=s.init, u=s.a.copy(), init_u=0.0)
    raise KeyError(name)


_activation_refs: Dict = {}


def activation_reference_for(name: str, path: str, tendon_model: int):
    """(params, schedule, reference outputs) with activationDynamics = 2, cached
    across FMU versions and tolerances."""
    p, sched = activation_case(name, path)
    key = (name, p, tendon_model)
    if key not in _activation_refs:
        _activation_refs[key] = R.simulate(p, sched, tendon_model=tendon_model,
                                           activation_dynamics=R.ACTIVATION_FIRST_ORDER)
    return p, sched, _activation_refs[key]
