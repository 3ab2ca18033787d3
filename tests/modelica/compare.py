"""The Modelica twin (modelica/HillMuscle/package.mo) against the HillMuscle FMU.

Runs the twin's check models with the pure-Python `modelica` toolchain (twin_run.py, in
the toolchain's venv given by --twin-python) and the same cases through the packaged FMUs
(FMI 2 and FMI 3 Co-Simulation, fmpy, tests/python/hillfmu.py), then compares muscleLength
and tendonForce on the 1 ms communication grid. Exit status 1 if any case is outside its
tolerance.  Called by scripts/test.d/80-modelica.sh.

Tolerances (printed with every case) come from the solver tolerances, not from the
observed differences:
  local LM error per step   twin (scipy Radau)  <= rtol_twin * |LM| + atol_twin
                            FMU (RODAS4)        <= rtol_fmu * (LT0 - LTs)   (docs/solver.md)
  input difference (sine)   the FMU gets L as a continuous chord interpolation on a fine
                            grid h_f: |L_fmu - L| <= h_f^2/8 * A w^2; the twin's L is an
                            oscillator integrated with the same Radau tolerances
  tol_LM = GLOBAL * (rtol_twin * LMmax + atol_twin + rtol_fmu * (LT0 - LTs)) + dL_input
  tol_FT = kT_max * tol_LM,  kT_max = dFT/dLT (4.6) at the largest FT of the run
The initial state alone (case Equilibrium: LM at t = 0 over lambda = (L - LTs)/LMopt in
[0.5, 1.6] x a in [0, 1], default parameters): the FMU solves dLM/dt = 0 to 2 ulp, the
twin by a predictor and one Newton step in closed form (package.mo,
Functions.equilibriumMuscleLength); required |dLM(0)| <= EQ_TOL = 1e-12 m for
lambda <= 1.4 (an order below the dynamic tol_LM, so that the start does not use up the
integration's budget), reported beyond.
GLOBAL = 10 allows the global error of a contractive stiff ODE (eigenvalue ~ -800 1/s)
to exceed the local tolerance by an order of magnitude (accumulation over the steps
inside one relaxation time); it is fixed here, not fitted to the results.
"""

from __future__ import annotations

import argparse
import json
import math
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
REPO = HERE.parents[1]
sys.path.insert(0, str(REPO / "tests" / "python"))

import hillfmu  # noqa: E402
import reference as R  # noqa: E402

GLOBAL = 10.0
H = 1e-3  # communication step of every case
FINE = 50  # the sine: FMU steps per 1 ms comparison step (h_f = 20 us)
TWITCH_LTS = 0.0615  # LTs = 0.5 LMopt (docs/model.md section 4)
EQ_TOL = 1e-12  # [m], the initial state, lambda <= EQ_LAMBDA_MAX
EQ_LAMBDA_MAX = 1.4

# case -> (tendonModel, activationDynamics, kind, activation level)
CASES = {
    "Twitch": (1, 1, "twitch", None),
    "TwitchRigid": (2, 1, "twitch", None),
    "TwitchFromTendonForce": (1, 1, "twitch", None),
    "Sine": (1, 1, "sine", 0.5),
    "SineFull": (1, 1, "sine", 1.0),
    "ExcitationTwitch": (1, 2, "excitation", None),
    "ExcitationTwitchRigid": (2, 2, "excitation", None),
}
LABEL = {
    "Twitch": "twitch, elastic",
    "TwitchRigid": "twitch, rigid",
    "TwitchFromTendonForce": "twitch from FT(0) = 100 N (initialization = tendonForce), elastic",
    "Sine": "sinusoidal stretch, a = 0.5, elastic",
    "SineFull": "sinusoidal stretch, a = 1, elastic",
    "ExcitationTwitch": "twitch via firstOrder activation, elastic",
    "ExcitationTwitchRigid": "twitch via firstOrder activation, rigid",
}


def pulse(n: int) -> np.ndarray:
    """1 for 0.1 <= t_k < 0.13 on the 1 ms grid (decided on the integer index)."""
    k = np.arange(n)
    return np.where((k >= 100) & (k < 130), 1.0, 0.0)


def fmu_run(path: str, case: str, p: R.Params, rtol: float) -> dict:
    """The case through one FMU; outputs at the 1 ms points."""
    tendon, act_dyn, kind, level = CASES[case]
    params = dict(p.fmu_values(), tendonModel=tendon, activationDynamics=act_dyn,
                  relativeTolerance=rtol)
    if case == "TwitchFromTendonForce":
        params.update(initialization=2, initialTendonForce=100.0)
    if kind == "sine":
        stop, h, every = 1.0, H / FINE, FINE
        t = np.arange(int(round(stop / h)) + 1) * h
        w = 2 * math.pi
        amp = 0.05 * p.LMopt
        Lp = p.LMopt + p.LTs + amp * np.sin(w * t)
        L, Ldot = Lp[:-1], np.diff(Lp) / h  # continuous chord interpolation of the sine
        a, u = np.full(len(L), level), np.zeros(len(L))
    else:
        stop, h, every = 0.3, H, 1
        t = np.arange(int(round(stop / h)) + 1) * h
        L = np.full(len(t) - 1, p.LMopt + p.LTs)
        Ldot = np.zeros(len(L))
        a = pulse(len(L)) if kind == "twitch" else np.zeros(len(L))
        u = pulse(len(L)) if kind == "excitation" else np.zeros(len(L))
    names = ("muscleLength", "tendonForce", "tendonLength", "muscleActivation")
    out = {n: [] for n in names}
    with hillfmu.Instance(path) as inst:
        inst.initialize(params, dict(totalLength=L[0], totalLengthRate=Ldot[0],
                                     activation=a[0], excitation=u[0]))
        v = inst.get(*names)
        for n in names:
            out[n].append(v[n])
        for k in range(len(L)):
            inst.set(totalLength=L[k], totalLengthRate=Ldot[k], activation=a[k],
                     excitation=u[k])
            inst.do_step(float(t[k]), float(t[k + 1] - t[k]))
            if (k + 1) % every == 0:
                v = inst.get(*names)
                for n in names:
                    out[n].append(v[n])
    res = {n: np.array(out[n]) for n in names}
    res["input_error"] = (h * h / 8 * (0.05 * p.LMopt) * (2 * math.pi) ** 2
                          if kind == "sine" else 0.0)
    return res


def tendon_stiffness_at(p: R.Params, ft: float) -> float:
    """dFT/dLT of (4.6) where the tendon carries ft (exponential range)."""
    dlt = p.LTs * p.eps0
    return p.JT * (ft + p.F0 * math.exp(-p.JT) / (1 - math.exp(-p.JT))) / dlt


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--twin-python", required=True, help="python of the toolchain's venv")
    ap.add_argument("--fmu-dir", default=str(REPO / "target" / "fmu"))
    ap.add_argument("--rtol-twin", type=float, default=1e-10)
    ap.add_argument("--atol-twin", type=float, default=1e-13)
    ap.add_argument("--rtol-fmu", type=float, default=1e-10)
    ap.add_argument("--cases", nargs="*", default=[*CASES, "Equilibrium", "Examples"])
    ap.add_argument("--markdown", help="write the agreement table here")
    args = ap.parse_args()

    t_start = time.perf_counter()
    with tempfile.TemporaryDirectory() as tmp:
        twin_json = Path(tmp) / "twin.json"
        cmd = [args.twin_python, str(HERE / "twin_run.py"), str(twin_json),
               repr(args.rtol_twin), repr(args.atol_twin), *args.cases]
        subprocess.run(cmd, check=True)
        twin = json.loads(twin_json.read_text())
    t_twin = time.perf_counter() - t_start

    fmus = {v: str(Path(args.fmu_dir) / v / "HillMuscle.fmu") for v in ("fmi2", "fmi3")}
    rows, failures = [], []
    eq_rows = []
    for case in args.cases:
        if case == "Examples":
            continue  # checked structurally by twin_run.py (a failure stops it)
        if case == "Equilibrium":
            for version, path in fmus.items():
                p = R.Params.from_model_description(hillfmu.model_description(path))
                worst = {"in": 0.0, "out": 0.0}
                worst_at = {"in": None, "out": None}
                for (L0, a0), lm_twin in zip(twin[case]["points"], twin[case]["muscleLength"]):
                    with hillfmu.Instance(path) as inst:
                        inst.initialize(dict(p.fmu_values(), relativeTolerance=args.rtol_fmu),
                                        dict(totalLength=L0, totalLengthRate=0.0,
                                             activation=a0, excitation=0.0))
                        lm_fmu = inst.get("muscleLength")["muscleLength"]
                    lam = (L0 - p.LTs) / p.LMopt
                    key = "in" if lam <= EQ_LAMBDA_MAX + 1e-9 else "out"
                    d = abs(lm_fmu - lm_twin)
                    if d >= worst[key]:
                        worst[key], worst_at[key] = d, (lam, a0)
                ok = worst["in"] <= EQ_TOL
                eq_rows.append((version, worst, worst_at, ok))
                if not ok:
                    failures.append(f"Equilibrium ({version})")
            continue
        tw = {k: np.asarray(v) for k, v in twin[case].items()
              if k in ("time", "muscleLength", "tendonForce")}
        for version, path in fmus.items():
            p = R.Params.from_model_description(hillfmu.model_description(path))
            if CASES[case][2] != "sine":
                p = p.with_(LTs=TWITCH_LTS)
            fm = fmu_run(path, case, p, args.rtol_fmu)
            if len(fm["muscleLength"]) != len(tw["time"]):
                raise SystemExit(f"{case}: {len(fm['muscleLength'])} FMU points, "
                                 f"{len(tw['time'])} twin points")
            mask = np.ones(len(tw["time"]), dtype=bool)
            if CASES[case][0] == 2 and CASES[case][1] == 1:
                # rigid tendon, activation input: FT = max(0, FPE + tau) jumps with the input
                # at 0.1 s and 0.13 s; the FMU reports a step's end with the step's input,
                # the twin's sample at an event instant is the solver's, so those two
                # instants are left out (every other point is compared).
                mask &= np.abs(tw["time"] - 0.1) > 1e-9
                mask &= np.abs(tw["time"] - 0.13) > 1e-9
            d_lm = float(np.max(np.abs(fm["muscleLength"] - tw["muscleLength"])[mask]))
            d_ft = float(np.max(np.abs(fm["tendonForce"] - tw["tendonForce"])[mask]))
            lm_max = float(np.max(np.abs(fm["muscleLength"])))
            tol_lm = (GLOBAL * (args.rtol_twin * lm_max + args.atol_twin
                                + args.rtol_fmu * p.LTs * p.eps0) + fm["input_error"])
            ft_max = float(np.max(fm["tendonForce"]))
            tol_ft = tendon_stiffness_at(p, ft_max) * tol_lm
            if CASES[case][0] == 2:
                # rigid: LM = L - LTs and FT are algebraic (no ODE for LM); with activation
                # dynamics FT inherits the error of the state a: FT ~ F0 fL a
                tol_lm = 1e-15 + 4 * np.finfo(float).eps * lm_max
                if CASES[case][1] == 2:
                    tol_ft = p.F0 * GLOBAL * (args.rtol_twin + args.atol_twin + args.rtol_fmu)
                else:
                    tol_ft = 8 * np.finfo(float).eps * max(ft_max, p.F0)
            d_lm0 = abs(float(fm["muscleLength"][0] - tw["muscleLength"][0]))
            ok = d_lm <= tol_lm and d_ft <= tol_ft
            rows.append(dict(case=case, version=version, d_lm=d_lm, tol_lm=tol_lm, d_ft=d_ft,
                             d_ft_f0=d_ft / p.F0, tol_ft=tol_ft, d_lm0=d_lm0, ok=ok,
                             build_s=twin[case]["build_s"], simulate_s=twin[case]["simulate_s"]))
            if not ok:
                failures.append(f"{case} ({version})")

    head = ("| case | FMU | max abs dLM [m] | tol LM [m] | max abs dFT [N] | in F0 | tol FT [N] "
            "| dLM at t=0 [m] | |")
    lines = [head, "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {LABEL[r['case']]} | {r['version']} | {r['d_lm']:.2e} | {r['tol_lm']:.1e} "
                     f"| {r['d_ft']:.2e} | {r['d_ft_f0']:.1e} | {r['tol_ft']:.1e} "
                     f"| {r['d_lm0']:.1e} | {'ok' if r['ok'] else 'FAIL'} |")
    for version, worst, at, ok in eq_rows:
        lines.append(f"| initial state, lambda 0.5-{EQ_LAMBDA_MAX:g} x a 0-1, steps 0.05 x 0.1 | {version} "
                     f"| {worst['in']:.2e} (lambda {at['in'][0]:.2f}, a {at['in'][1]:.1f}) "
                     f"| {EQ_TOL:.0e} | | | | | {'ok' if ok else 'FAIL'} |")
        lines.append(f"| initial state, lambda {EQ_LAMBDA_MAX + 0.05:g}-1.6 (reported) | {version} "
                     f"| {worst['out']:.2e} (lambda {at['out'][0]:.2f}, a {at['out'][1]:.1f}) "
                     f"| | | | | | |")
    table = "\n".join(lines)
    print(table)
    total = time.perf_counter() - t_start
    print(f"\ntolerances: twin Radau rtol {args.rtol_twin:g}, atol {args.atol_twin:g}; "
          f"FMU relativeTolerance {args.rtol_fmu:g}; GLOBAL = {GLOBAL:g}")
    print(f"time: twin (build + simulate, all cases) {t_twin:.1f} s; total {total:.1f} s")
    if args.markdown:
        Path(args.markdown).write_text(table + "\n")
    if failures:
        print("twin and FMU disagree beyond tolerance: " + ", ".join(failures), file=sys.stderr)
        return 1
    print(f"modelica twin: {len(rows) + len(eq_rows)} comparisons within tolerance")
    return 0


if __name__ == "__main__":
    sys.exit(main())
