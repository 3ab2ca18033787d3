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
