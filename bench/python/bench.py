"""Issue-4 benchmark, Python half (run by scripts/bench.sh after `hillbench all OUT`).

Contenders measured here, on the same work as the Rust half (1 s, outputs at 1 kHz):
  - HillMuscle through fmpy's low-level FMU2Slave / FMU3Slave loop;
  - scipy solve_ivp (Radau, LSODA) of docs/model.md (tests/python/reference.py's Muscle);
  - OpenSim Millard2012EquilibriumMuscle (fiber_damping 0.1 and 0) and Thelen2003Muscle
    on the same prescribed path length (unless --no-opensim or opensim is missing).
Then reads OUT/{contenders,work,scale}.json of the Rust half, computes every error
against a tight reference, the ratios, the tables and the plot, and writes
OUT/report.md, OUT/summary.json and OUT/work_precision.png.

CPU time is time.process_time() around one simulation (instantiate / initSystem,
initial equilibrium, 1000 steps, reading FT at every step), median of the repetitions;
loading (FMU unzip, Python imports, building the OpenSim model object) is excluded.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import statistics
import sys
import time
from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "tests" / "python"))
import reference as R  # noqa: E402

H = 1e-3
T_END = 1.0
N = int(round(T_END / H))
TIMES = np.arange(N + 1) * H
L0 = 0.123 + 0.01845
SCENARIOS = ["sine_a0", "sine_a0.5", "sine_a1", "curl"]
CURL_C = 0.025 * math.pi / 2.0  # moment arm x (theta_end - theta_start)


# --- the prescribed work ------------------------------------------------------------------

def activation(sc: str) -> float:
    return 1.0 if sc == "curl" else float(sc[len("sine_a"):])


def length(sc: str, t):
    """(L, dL/dt) at t (arrays ok); the same formulas as bench/src/main.rs."""
    t = np.asarray(t, dtype=float)
    if sc == "curl":
        s = np.clip(t, 0.0, 1.0)
        theta = s ** 3 * (10 - 15 * s + 6 * s ** 2)
        omega = 30 * s ** 2 * (1 - s) ** 2
        return L0 - CURL_C * theta, -CURL_C * omega
    w = 2 * math.pi
    amp = 0.05 * 0.123
    return L0 + amp * np.sin(w * t), amp * w * np.cos(w * t)


def schedule(sc: str) -> R.Schedule:
    """What a co-simulation master gives the FMU: L and dL/dt at t_k, held as a
    first-order hold over [t_k, t_k + h] (docs/model.md section 3)."""
    L, Ld = length(sc, TIMES[:-1])
    return R.Schedule(TIMES, L, Ld, np.full(N, activation(sc)))


def med_cpu(fn, reps):
    samples = []
    out = None
    for _ in range(reps):
        t0 = time.process_time()
        out = fn()
        samples.append(time.process_time() - t0)
    return statistics.median(samples), samples, out


# --- references ----------------------------------------------------------------------------

def foh_reference(p, sc, cache_dir: Path):
    """Tight reference of what HillMuscle integrates (first-order hold of L at 1 kHz):
    reference.simulate, Radau rtol 1e-12 restarted at every communication point."""
    f = cache_dir / f"ref_foh_{sc}.npz"
    if f.exists():
        d = np.load(f)
        return d["FT"], d["LM"]
    out = R.simulate(p, schedule(sc))
    np.savez(f, FT=out["tendonForce"], LM=out["muscleLength"])
    return out["tendonForce"], out["muscleLength"]


def scipy_run(p, sc, method, rtol, atol):
    """What a researcher writes: one solve_ivp over [0, 1] with the exact L(t)."""
    m = R.Muscle(p)
    a = activation(sc)

    def rhs(t, y):
        return [m.velocity(y[0], float(length(sc, t)[0]), a)]

    lm0 = m.equilibrium(float(length(sc, 0.0)[0]), a)
    sol = solve_ivp(rhs, (0.0, T_END), [lm0], method=method, rtol=rtol, atol=atol,
                    t_eval=TIMES)
    if not sol.success:
        raise RuntimeError(sol.message)
    LM = sol.y[0]
    L = length(sc, TIMES)[0]
    FT = np.array([m.tendon_force(l - lm) for l, lm in zip(L, LM)])
    return FT, LM, sol.nfev


def continuous_reference(p, sc, cache_dir: Path):
    """Tight reference of the scipy contenders' problem (exact L(t))."""
    f = cache_dir / f"ref_cont_{sc}.npz"
    if f.exists():
        d = np.load(f)
        return d["FT"], d["LM"]
    FT, LM, _ = scipy_run(p, sc, "Radau", 1e-12, 1e-16)
    np.savez(f, FT=FT, LM=LM)
    return FT, LM


# --- fmpy ----------------------------------------------------------------------------------

def fmpy_contender(fmu_path, sc, rtol, unzipdir, md):
    from fmpy.fmi2 import FMU2Slave
    from fmpy.fmi3 import FMU3Slave

    vr = {v.name: v.valueReference for v in md.modelVariables}
    is3 = md.fmiVersion.startswith("3")
    a = activation(sc)
    Ls, Lds = length(sc, TIMES[:-1])

    def run():
        cls = FMU3Slave if is3 else FMU2Slave
        fmu = cls(guid=md.guid, unzipDirectory=unzipdir,
                  modelIdentifier=md.coSimulation.modelIdentifier, instanceName="m")
        fmu.instantiate()
        setr = fmu.setFloat64 if is3 else fmu.setReal
        getr = fmu.getFloat64 if is3 else fmu.getReal
        setr([vr["relativeTolerance"], vr["activation"], vr["totalLength"],
              vr["totalLengthRate"]], [rtol, a, float(Ls[0]), float(Lds[0])])
        if is3:
            fmu.enterInitializationMode()
        else:
            fmu.setupExperiment(startTime=0.0)
            fmu.enterInitializationMode()
        fmu.exitInitializationMode()
        ft = np.empty(N + 1)
        io = [vr["totalLength"], vr["totalLengthRate"]]
        out = [vr["tendonForce"]]
        ft[0] = getr(out)[0]
        for k in range(N):
            setr(io, [float(Ls[k]), float(Lds[k])])
            fmu.doStep(currentCommunicationPoint=k * H, communicationStepSize=H)
            ft[k + 1] = getr(out)[0]
        fmu.terminate()
        fmu.freeInstance()
        return ft

    return run


# --- OpenSim -------------------------------------------------------------------------------

OSIM_MODELS = ["Millard2012 damped", "Millard2012 undamped", "Thelen2003"]


def osim_build(kind, sc, p):
    import opensim as osim
    m = osim.Model()
    m.setName("bench")
    m.setGravity(osim.Vec3(0, 0, 0))
    body = osim.Body("b", 1.0, osim.Vec3(0), osim.Inertia(1e-3))
    m.addBody(body)
    j = osim.SliderJoint("slider", m.getGround(), osim.Vec3(0), osim.Vec3(0), body,
                         osim.Vec3(0), osim.Vec3(0))
    m.addJoint(j)
    c = j.updCoordinate()
    c.setName("L")
    c.setRangeMin(0.0)
    c.setRangeMax(1.0)
    if sc == "curl":
        # theta = (pi/2)(10 t^3 - 15 t^4 + 6 t^5) on [0, 1]; highest power first
        f = osim.PolynomialFunction(osim.Vector([-6 * CURL_C, 15 * CURL_C, -10 * CURL_C,
                                                 0.0, 0.0, L0]))
    else:
        f = osim.Sine(0.05 * p.LMopt, 2 * math.pi, 0.0, L0)
    c.setPrescribedFunction(f)
    c.setDefaultIsPrescribed(True)
    c.setDefaultValue(L0)
    vmax_norm = p.vmax / p.LMopt  # 10 optimal lengths / s
    if kind.startswith("Millard"):
        mus = osim.Millard2012EquilibriumMuscle("mus", p.F0, p.LMopt, p.LTs, 0.0)
        mus.set_fiber_damping(0.1 if kind.endswith(" damped") else 0.0)
        mus.upd_TendonForceLengthCurve().set_strain_at_one_norm_force(p.eps0)
        if kind.endswith(" damped"):
            mus.set_minimum_activation(0.0)
    else:
        mus = osim.Thelen2003Muscle("mus", p.F0, p.LMopt, p.LTs, 0.0)
        mus.set_FmaxTendonStrain(p.eps0)
    mus.set_max_contraction_velocity(vmax_norm)
    if kind.startswith("Millard"):
        mus.set_ignore_activation_dynamics(True)
    # Thelen2003 does not implement ignore_activation_dynamics: its activation state
    # starts at a (setActivation below) under the constant excitation a, so da/dt = 0
    # and the activation stays a (same work, one more state)
    # excitation = activation; the undamped Millard and Thelen need activation >= their
    # minimum_activation (0.01), so a = 0 is held there (reported in the note)
    mus.set_min_control(mus.get_minimum_activation())
    mus.addNewPathPoint("origin", m.getGround(), osim.Vec3(0))
    mus.addNewPathPoint("insertion", body, osim.Vec3(0))
    m.addForce(mus)
    ctrl = osim.PrescribedController()
    ctrl.addActuator(mus)
    ctrl.prescribeControlForActuator("mus", osim.Constant(activation(sc)))
    m.addController(ctrl)
    m.finalizeConnections()
    return m, mus


def osim_run(kind, sc, p, accuracy):
    import opensim as osim
    m, mus = osim_build(kind, sc, p)

    def run():
        s = m.initSystem()
        mus.setActivation(s, activation(sc))
        m.equilibrateMuscles(s)
        m.realizeDynamics(s)
        ft = np.empty(N + 1)
        ft[0] = mus.getTendonForce(s)
        mgr = osim.Manager(m)
        mgr.setIntegratorAccuracy(accuracy)
        mgr.initialize(s)
        for k in range(1, N + 1):
            s = mgr.integrate(k * H)
            m.realizeDynamics(s)
            ft[k] = mus.getTendonForce(s)
        return ft, mus.getActivation(s), mus.getLength(s)

    return run


# --- main ----------------------------------------------------------------------------------

def err(a, b, F0):
    d = np.abs(np.asarray(a) - np.asarray(b))
    return float(np.max(d) / F0), float(np.sqrt(np.mean(d ** 2)) / F0)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("out", type=Path)
    ap.add_argument("--quick", action="store_true", help="CI smoke: few reps, no OpenSim")
    ap.add_argument("--no-opensim", action="store_true")
    args = ap.parse_args()
    out: Path = args.out
    out.mkdir(parents=True, exist_ok=True)
    quick = args.quick
    fmu_dir = Path(os.environ.get("HILLBENCH_FMU_DIR", ROOT / "target" / "fmu"))
    import fmpy
    from fmpy import extract, read_model_description

    md2 = read_model_description(str(fmu_dir / "fmi2" / "HillMuscle.fmu"))
    p = R.Params.from_model_description(md2)
    cache = out / "cache"
    cache.mkdir(exist_ok=True)
    scenarios = ["sine_a1"] if quick else SCENARIOS
    rows = []  # contender rows: name, scenario, setting, cpu, reps, max err, rms err, note

    print("tight references (scipy Radau rtol 1e-12) ...", flush=True)
    ref = {sc: foh_reference(p, sc, cache) for sc in scenarios}
    cref = {sc: continuous_reference(p, sc, cache) for sc in scenarios}

    # 1. HillMuscle through the Rust harness (from the Rust half)
    rust = json.loads((out / "contenders.json").read_text())
    for r in rust:
        sc = r["scenario"]
        if sc not in ref:
            continue
        fname = out / f"hill_fmi{r['fmi']}_{sc}_rtol{format_rtol(r['rtol'])}.csv"
        d = np.genfromtxt(fname, delimiter=",", names=True)
        emax, erms = err(d["tendonForce"], ref[sc][0], p.F0)
        rows.append(dict(contender=f"HillMuscle harness FMI {r['fmi']}", scenario=sc,
                         setting=f"rtol {r['rtol']:.0e}", cpu=r["cpu_per_sim_s"],
                         reps=r["reps"], err_max=emax, err_rms=erms, ref="FOH Radau 1e-12"))

    # 2. HillMuscle through fmpy
    reps_fmpy = 2 if quick else 5
    for ver in (2, 3):
        path = str(fmu_dir / f"fmi{ver}" / "HillMuscle.fmu")
        md = read_model_description(path)
        unzipdir = extract(path)
        for sc in scenarios:
            run = fmpy_contender(path, sc, 1e-6, unzipdir, md)
            cpu, _, ft = med_cpu(run, reps_fmpy)
            emax, erms = err(ft, ref[sc][0], p.F0)
            rows.append(dict(contender=f"HillMuscle fmpy FMI {ver}", scenario=sc,
                             setting="rtol 1e-06", cpu=cpu, reps=reps_fmpy, err_max=emax,
                             err_rms=erms, ref="FOH Radau 1e-12"))
            print(f"fmpy FMI {ver} {sc}: {cpu:.3e} CPU s/sim s, max|dFT|/F0 {emax:.2e}",
                  flush=True)

    # 4. scipy solve_ivp
    lt_scale = p.LTs * p.eps0  # LT0 - LTs, the FMU's error scale
    reps_sp = 1 if quick else 3
    for method in ("Radau", "LSODA"):
        for rtol in ((1e-6,) if quick else (1e-6, 1e-8)):
            atol = rtol * lt_scale
            for sc in scenarios:
                cpu, _, res = med_cpu(lambda: scipy_run(p, sc, method, rtol, atol), reps_sp)
                emax, erms = err(res[0], cref[sc][0], p.F0)
                rows.append(dict(contender=f"scipy solve_ivp {method}", scenario=sc,
                                 setting=f"rtol {rtol:.0e}, atol {atol:.1e} m", cpu=cpu,
                                 reps=reps_sp, err_max=emax, err_rms=erms,
                                 ref="exact-L Radau 1e-12", nfev=int(res[2])))
                print(f"scipy {method} rtol {rtol:g} {sc}: {cpu:.3e} CPU s/sim s, "
                      f"max|dFT|/F0 {emax:.2e}, {res[2]} RHS", flush=True)

    # 3. OpenSim
    osim_info = None
    if not (quick or args.no_opensim):
        try:
            import opensim as osim
            osim.Logger.setLevelString("error")
            osim_info = osim.GetVersionAndDate()
        except Exception as e:  # noqa: BLE001
            print(f"OpenSim not available: {e}")
    if osim_info:
        for kind in OSIM_MODELS:
            for sc in scenarios:
                note = ""
                try:
                    cpu, _, (ft, a_eff, _) = med_cpu(osim_run(kind, sc, p, 1e-6), 3)
                    t0 = time.process_time()
                    ft_tight, _, _ = osim_run(kind, sc, p, 1e-10)()
                    cpu_tight = time.process_time() - t0
                    self_max, self_rms = err(ft, ft_tight, p.F0)
                    emax, erms = err(ft, ref[sc][0], p.F0)
                    if abs(a_eff - activation(sc)) > 1e-12:
                        note = f"activation held at {a_eff:g} (model minimum)"
                except Exception as e:  # noqa: BLE001
                    rows.append(dict(contender=f"OpenSim {kind}", scenario=sc,
                                     setting="accuracy 1e-6", cpu=float("nan"), reps=0,
                                     err_max=float("nan"), err_rms=float("nan"),
                                     ref="own accuracy 1e-10", note=f"failed: {e}"))
                    print(f"OpenSim {kind} {sc}: failed: {e}", flush=True)
                    continue
                rows.append(dict(contender=f"OpenSim {kind}", scenario=sc,
                                 setting="accuracy 1e-6", cpu=cpu, reps=3, err_max=self_max,
                                 err_rms=self_rms, ref="own accuracy 1e-10",
                                 ft_diff_max=emax, ft_diff_rms=erms, note=note,
                                 cpu_tight=cpu_tight))
                print(f"OpenSim {kind} {sc}: {cpu:.3e} CPU s/sim s, self-error "
                      f"{self_max:.2e}, FT vs HillMuscle {emax:.2e} F0 {note}", flush=True)

    work = json.loads((out / "work.json").read_text())
    scale = json.loads((out / "scale.json").read_text())
    summary = summarise(rows, work, scale, osim_info, p)
    (out / "summary.json").write_text(json.dumps(dict(rows=rows, work=work, scale=scale,
                                                      summary=summary), indent=1))
    report = render(rows, work, scale, summary, osim_info)
    (out / "report.md").write_text(report)
    plot(work, out / "work_precision.png")
    print("\n" + report)


def format_rtol(x):
    """Rust's `{:e}` formatting of the tolerance in the CSV names (1e-6, 1e-10)."""
    m, e = f"{x:e}".split("e")
    m = m.rstrip("0").rstrip(".")
    return f"{m}e{int(e)}"


def summarise(rows, work, scale, osim_info, p):
    s = {}
    hm = [r for r in rows if r["contender"] == "HillMuscle harness FMI 2"]
    by_rtol = {}
    for r in hm:
        by_rtol.setdefault(r["setting"], []).append(r)
    ok = [(float(k.split()[1]), v) for k, v in by_rtol.items()
          if max(x["err_max"] for x in v) <= 1e-6]
    if ok:
        rtol, sel = max(ok, key=lambda kv: kv[0])
        s["hill_rtol_at_1e-6F0"] = rtol
        s["hill_cpu_at_1e-6F0"] = {r["scenario"]: r["cpu"] for r in sel}
        s["hill_err_at_1e-6F0"] = max(r["err_max"] for r in sel)
    mil = [r for r in rows if r["contender"] == "OpenSim Millard2012 damped"
           and r["cpu"] == r["cpu"]]
    if ok and mil:
        ratios = {r["scenario"]: r["cpu"] / s["hill_cpu_at_1e-6F0"][r["scenario"]]
                  for r in mil if r["scenario"] in s["hill_cpu_at_1e-6F0"]}
        s["millard_damped_over_hill"] = ratios
        s["target_30x_millard"] = min(ratios.values()) >= 30
    w = [x for x in work if abs(x["h"] - 1e-3) < 1e-12 and abs(x["rtol"] - 1e-6) < 1e-18]
    s["rhs_per_1ms_step_default"] = {x["scenario"]: x["rhs_per_step"] for x in w}
    s["target_10_rhs"] = all(x["rhs_per_step"] <= 10 for x in w)
    sc100 = [x for x in scale["runs"] if x["n"] == 100]
    s["realtime_100"] = {f"FMI {x['fmi']}": x["realtime_factor"] for x in sc100}
    s["target_100_30x_realtime"] = all(x["realtime_factor"] >= 30 for x in sc100)
    return s


def fmt(x, spec=".2e"):
    return "—" if x is None or x != x else format(x, spec)


def render(rows, work, scale, summary, osim_info):
    L = []
    hill_ref = {}
    for r in rows:
        if r["contender"] == "HillMuscle harness FMI 2" and r["setting"] == "rtol 1e-06":
            hill_ref[r["scenario"]] = r["cpu"]
    L.append("## Contenders (1 s, outputs at 1 kHz; CPU s per simulated s, median)\n")
    L.append("Ratio = contender CPU / HillMuscle harness FMI 2 at rtol 1e-6, same scenario, "
             "same run. Error = max |ΔFT|/F0 against a tight reference of the contender's "
             "own model (OpenSim: its own run at accuracy 1e-10; the last column is the "
             "difference to HillMuscle, a different model: plausibility, not accuracy).\n")
    L.append("| contender | setting | scenario | CPU s / sim s | ratio | max err / F0 | "
             "RMS err / F0 | FT − HillMuscle, max / RMS [F0] | note |")
    L.append("|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        ratio = r["cpu"] / hill_ref[r["scenario"]] if r["scenario"] in hill_ref else None
        diff = (f"{fmt(r['ft_diff_max'])} / {fmt(r['ft_diff_rms'])}"
                if "ft_diff_max" in r else "")
        L.append(f"| {r['contender']} | {r['setting']} | {r['scenario']} | {fmt(r['cpu'])} | "
                 f"{fmt(ratio, '.3g')} | {fmt(r['err_max'])} | {fmt(r['err_rms'])} | {diff} | "
                 f"{r.get('note', '')} |")
    L.append("")
    L.append("## Solver work of HillMuscle per communication step (in-process)\n")
    L.append("Error: max |ΔFT|/F0 against the same run at rtol 1e-12.\n")
    L.append("| scenario | h [ms] | rtol | RHS / step | Jacobians / step | rejected / step | "
             "internal steps / step | max err / F0 | CPU s / sim s |")
    L.append("|---|---|---|---|---|---|---|---|---|")
    for x in work:
        L.append(f"| {x['scenario']} | {x['h'] * 1e3:g} | {x['rtol']:.0e} | "
                 f"{x['rhs_per_step']:.2f} | {x['jac_per_step']:.2f} | "
                 f"{x['rejected_per_step']:.3f} | {x['steps_per_step']:.2f} | "
                 f"{x['max_dft_over_f0_vs_rtol1e-12']:.1e} | {x['cpu_per_sim_s']:.2e} |")
    L.append("")
    L.append("## Many muscles at 1 kHz (one process, one core, harness C API)\n")
    L.append("| FMI | N | CPU s / sim s | × real time | µs per muscle-step | heap / instance "
             "[B] | RSS Δ / instance [B] |")
    L.append("|---|---|---|---|---|---|---|")
    for x in scale["runs"]:
        L.append(f"| {x['fmi']} | {x['n']} | {x['cpu_per_sim_s']:.3e} | "
                 f"{x['realtime_factor']:.1f} | {x['us_per_muscle_step']:.3f} | "
                 f"{x['heap_per_instance']:.0f} | {x['rss_delta_per_instance_init']:.0f} |")
    L.append(f"\nSerialized FMU state: {scale['serialized_state_bytes']} bytes; "
             f"model instance data: {scale['model_struct_bytes']} bytes.\n")
    L.append("## Targets\n")
    s = summary
    if "hill_rtol_at_1e-6F0" in s:
        L.append(f"- HillMuscle reaches ≤ 1e-6 F0 (max {s['hill_err_at_1e-6F0']:.2e}) at "
                 f"rtol {s['hill_rtol_at_1e-6F0']:.0e}.")
    if "millard_damped_over_hill" in s:
        rs = ", ".join(f"{k} {v:.0f}×" for k, v in s["millard_damped_over_hill"].items())
        L.append(f"- ≥ 30× faster than OpenSim Millard2012 damped: {rs} → "
                 f"{'met' if s['target_30x_millard'] else 'MISSED'}.")
    rhs = ", ".join(f"{k} {v:.2f}" for k, v in s["rhs_per_1ms_step_default"].items())
    L.append(f"- ≤ 10 RHS per 1 ms step at rtol 1e-6: {rhs} → "
             f"{'met' if s['target_10_rhs'] else 'MISSED'}.")
    rt = ", ".join(f"{k} {v:.1f}×" for k, v in s["realtime_100"].items())
    L.append(f"- 100 muscles ≥ 30× real time: {rt} → "
             f"{'met' if s['target_100_30x_realtime'] else 'MISSED'}.")
    if osim_info:
        L.append(f"\nOpenSim: {osim_info}")
    return "\n".join(L) + "\n"


def plot(work, path):
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib not available: no plot")
        return
    scen = sorted({x["scenario"] for x in work})
    fig, axes = plt.subplots(len(scen), 2, figsize=(11, 4.2 * len(scen)), squeeze=False)
    for i, sc in enumerate(scen):
        ax1, ax2 = axes[i]
        for h in sorted({x["h"] for x in work}):
            xs = [x for x in work if x["scenario"] == sc and x["h"] == h]
            rt = [x["rtol"] for x in xs]
            lab = f"h = {h * 1e3:g} ms"
            ax1.loglog(rt, [x["rhs_per_step"] / (x["h"] * 1e3) for x in xs], "o-", label=lab)
            ax2.loglog([x["cpu_per_sim_s"] for x in xs],
                       [max(x["max_dft_over_f0_vs_rtol1e-12"], 1e-13) for x in xs], "o-",
                       label=lab)
        ax1.set_xlabel("relativeTolerance")
        ax1.set_ylabel("RHS evaluations per simulated ms")
        ax1.set_title(f"{sc}: integrator work")
        ax1.invert_xaxis()
        ax1.grid(True, which="both", alpha=0.3)
        ax1.legend()
        ax2.set_xlabel("CPU s per simulated s")
        ax2.set_ylabel("max |ΔFT| / F0 (vs rtol 1e-12)")
        ax2.set_title(f"{sc}: work–precision (rtol 1e-4 … 1e-10)")
        ax2.grid(True, which="both", alpha=0.3)
        ax2.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    print(f"plot: {path}")


if __name__ == "__main__":
    main()
