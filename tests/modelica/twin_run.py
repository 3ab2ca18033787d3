"""Simulate the check models of HillMuscleChecks.mo (HillMuscle.Muscle of
modelica/HillMuscle/package.mo, unchanged) with the pure-Python `modelica` toolchain and
write the outputs on a 1 ms grid as JSON.  Run by tests/modelica/compare.py inside the
toolchain's own venv (target/modelica/venv, scripts/test.d/80-modelica.sh).

usage: python twin_run.py OUT.json RTOL ATOL CASE...   (CASE = model name in HillMuscleChecks)
HILLMUSCLE_MODELICA_PACKAGE=path replaces modelica/HillMuscle/package.mo (the negative
control of scripts/test.d/80-modelica.sh runs a deliberately altered copy).
"""

from __future__ import annotations

import json
import sys
import time
import os
from pathlib import Path

import numpy as np
from modelica.lang import parse
from modelica.sim import build, causalize, flatten, simulate
from modelica.sim.sweep import vector

HERE = Path(__file__).resolve().parent
PACKAGE = Path(os.environ.get("HILLMUSCLE_MODELICA_PACKAGE",
                            HERE.parents[1] / "modelica" / "HillMuscle" / "package.mo"))
CHECKS = HERE / "HillMuscleChecks.mo"
OUTPUTS = ("muscleLength", "tendonForce", "tendonLength", "muscleActivation")
STOP = {"Twitch": 0.3, "TwitchRigid": 0.3, "TwitchFromTendonForce": 0.3, "Sine": 1.0, "SineFull": 1.0,
        "ExcitationTwitch": 0.3, "ExcitationTwitchRigid": 0.3}
H = 1e-3  # the comparison grid: the FMU's communication points
EXAMPLES = {"Twitch": ("muscle.LM",), "SinusoidalStretch": ("muscle.LM",),
            "ExcitationTwitch": ("muscle.LM", "muscle.muscleActivation")}
# The initial state alone (model Equilibrium): lambda = (L - LTs)/LMopt x activation
EQ_LAMBDA = np.round(np.linspace(0.5, 1.6, 23), 12)
EQ_A = np.round(np.linspace(0.0, 1.0, 11), 12)
LMOPT, LTS = 0.123, 0.01845  # the package's defaults, as in HillMuscleChecks.Equilibrium


def equilibrium(program, rtol: float, atol: float) -> dict:
    """LM at t = 0 over the (lambda, a) grid: one build, the parameters L0, a0 swept."""
    t0 = time.perf_counter()
    system = causalize(flatten(program, "HillMuscleChecks.Equilibrium"))
    kernel = build(system)
    t1 = time.perf_counter()
    points, lm0 = [], []
    for lam in EQ_LAMBDA:
        for a in EQ_A:
            L0 = float(lam * LMOPT + LTS)
            run = simulate(kernel, stop=1e-9, times=[0.0], tolerance=rtol, absolute=atol,
                           parameters=vector(system, {"L0": L0, "a0": float(a)}))
            points.append((L0, float(a)))
            lm0.append(float(run["muscle.muscleLength"][0]))
    t2 = time.perf_counter()
    print(f"  twin Equilibrium: {len(points)} initial states; build {t1 - t0:.1f} s, "
          f"runs {t2 - t1:.1f} s", flush=True)
    return {"points": points, "muscleLength": lm0, "build_s": t1 - t0, "simulate_s": t2 - t1}


def main(argv: list[str]) -> int:
    out_path, rtol, atol, cases = argv[0], float(argv[1]), float(argv[2]), argv[3:]
    program = [parse(PACKAGE.read_text()), parse(CHECKS.read_text())]
    results = {}
    for case in cases:
        if case == "Examples":
            # The package's own examples (time-based inputs, for Modelica tools): flattened
            # and causalized here, i.e. valid for this front end with the states expected.
            # They are not simulated: this toolchain's initial equations cannot read an
            # input that depends on time (the check models above exist for that reason).
            for name, states in EXAMPLES.items():
                t0 = time.perf_counter()
                system = causalize(flatten(program[:1], f"HillMuscle.Examples.{name}"))
                if tuple(sorted(system.states)) != states:
                    raise SystemExit(f"HillMuscle.Examples.{name}: states {system.states}, "
                                     f"expected {states}")
                print(f"  example HillMuscle.Examples.{name}: flattened and causalized, states "
                      f"{', '.join(system.states)} ({time.perf_counter() - t0:.1f} s)", flush=True)
            continue
        if case == "Equilibrium":
            results[case] = equilibrium(program, rtol, atol)
            continue
        t0 = time.perf_counter()
        system = causalize(flatten(program, f"HillMuscleChecks.{case}"))
        t1 = time.perf_counter()
        stop = STOP[case]
        n = int(round(stop / H))
        grid = np.arange(n + 1) * H
        run = simulate(system, stop=stop, times=grid, tolerance=rtol, absolute=atol)
        t2 = time.perf_counter()
        # Requested points are added to the solver's own steps, and an event instant
        # appears twice (before and after): take each grid time's first sample, the
        # value before an event at that instant (the FMU reports a step's end with the
        # input of that step).
        index = np.searchsorted(run.time, grid, side="left")
        hit = np.abs(run.time[np.minimum(index, len(run.time) - 1)] - grid) <= 1e-12
        if not hit.all():
            missing = grid[~hit][:5]
            raise SystemExit(f"{case}: the run has no sample at t = {missing}")
        results[case] = {
            "time": grid.tolist(),
            "states": list(system.states),
            "events": [e.time for e in run.events],
            "build_s": t1 - t0,
            "simulate_s": t2 - t1,
            **{name: run[f"muscle.{name}"][index].tolist() for name in OUTPUTS},
        }
        print(f"  twin {case}: states {', '.join(system.states)}; "
              f"{len(run.events)} events; build {t1 - t0:.1f} s, simulate {t2 - t1:.1f} s",
              flush=True)
    Path(out_path).write_text(json.dumps(results))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
