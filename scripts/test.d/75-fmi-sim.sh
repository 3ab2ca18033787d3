#!/usr/bin/env bash
# fmi-sim, rust-fmi's command-line master (crates.io), runs the packaged FMUs (target/fmu)
# and its results are compared with fmpy's (.venv) on the same inputs:
#   - HillMuscle FMI 2 and FMI 3 Co-Simulation on the isometric twitch (docs/model.md
#     section 4: LTs = 0.5 LMopt, L = LMopt + LTs, a = 1 for 0.1 <= t < 0.13 s, h = 1 ms);
#   - the muscle-set FMU Gait10dof18musc (the twitch on all 18 muscles), Limb and
#     HangingLoad (a tendonForce step), FMI 2 and FMI 3 Co-Simulation;
#   - Model Exchange (fmi-sim's forward Euler against fmpy's) for every FMU whose
#     modelDescription.xml has a <ModelExchange> element; the others say "ME: skipped".
# fmi-sim is installed once into a cache outside the checkout,
# ${HILLMUSCLE_TOOLS_CACHE:-~/.cache/hillmuscle}/fmi-sim, and reused from there (its build
# takes 7-16 min on 2 cores; a fresh clone on the same machine then skips it); building it
# needs libclang-dev (bindgen in fmi-sys), installed with apt-get when missing.
# docs/fmi.md "fmi-sim".
set -euo pipefail
cd "$(dirname "$0")/../.."
t_start=$SECONDS

req='~0.7'                       # fmi-sim 0.7.x
tools=${HILLMUSCLE_TOOLS_CACHE:-${XDG_CACHE_HOME:-$HOME/.cache}/hillmuscle}/fmi-sim
sim=$tools/bin/fmi-sim
# (fmi-sim 0.7 prints its version as an error and exits 1)
sim_version() { { [ -x "$sim" ] && "$sim" --version 2>&1 || true; } | grep -o 'fmi-sim [0-9.]*' || true; }
installed() { sim_version | grep -q '^fmi-sim 0\.7\.'; }

if ! installed; then
  if ! { command -v dpkg >/dev/null && dpkg -s libclang-dev >/dev/null 2>&1; }; then
    if command -v apt-get >/dev/null && [ "$(id -u)" = 0 ]; then
      apt-get update -qq
      DEBIAN_FRONTEND=noninteractive apt-get install -y -qq libclang-dev
    else
      echo "75-fmi-sim: building fmi-sim needs libclang-dev (apt-get install libclang-dev)" >&2
      exit 1
    fi
  fi
  t=$SECONDS
  timeout 2400 cargo install fmi-sim --version "$req" --locked --root "$tools"
  echo "fmi-sim installed into $tools in $((SECONDS - t)) s"
fi
installed || { echo "75-fmi-sim: no fmi-sim 0.7 in $tools" >&2; exit 1; }
sim_version

for f in HillMuscle Gait10dof18musc Limb HangingLoad; do
  for v in fmi2 fmi3; do
    [ -f "target/fmu/$v/$f.fmu" ] || { echo "75-fmi-sim: target/fmu/$v/$f.fmu missing (cargo run --release -p package)" >&2; exit 1; }
  done
done

work=target/fmi-sim
mkdir -p "$work"
.venv/bin/python - "$sim" "$work" <<'EOF'
"""fmi-sim and fmpy on the same FMU, inputs and start values; every output fmi-sim
writes is compared at every communication point.

Co-Simulation: both masters call doStep(t_k, h) on the same grid with the same inputs
set before each step and the same relativeTolerance (set explicitly, so neither master's
experiment tolerance matters): the FMU computes the same numbers, and the traces must
agree to 1e-9 of each output's largest magnitude. An input edge read one step off (what
this guards against) moves the twitch's force by up to 60 N (0.2 F0).

Input edges: fmi-sim's FMI 2 loop reads an input at a repeated time row from the left,
its FMI 3 loop and fmpy from the right; the edges are therefore 0.1 ms ramps inside a
step (0.0995-0.0996 s, 0.1295-0.1296 s), so every master holds a = 1 on exactly the 30
steps from 0.100 to 0.129 s.

Model Exchange (fmi-sim's only solver is forward Euler with one step per output
interval): against fmpy's Euler with the same step (1e-5 s, stable for the stiff tendon),
to 1e-9 (the same arithmetic), and against the Co-Simulation trace to 1e-2 of each
output's largest magnitude: Euler's first-order error at that step is 1.8e-3 for the
twitch; an onset one communication step off would be 0.2. Here the edges are ramps over
the Euler step after 0.1 and 0.13 s."""

import csv
import subprocess
import sys
import time
import zipfile
from pathlib import Path

import fmpy
import numpy as np

SIM, WORK = sys.argv[1], Path(sys.argv[2])
FMU = Path("target/fmu")
CS_TOL = 1e-9
failures = []


def has_me(fmu):
    with zipfile.ZipFile(fmu) as z:
        return b"<ModelExchange" in z.read("modelDescription.xml")


def write_csv(path, rows, names):
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["time", *names])
        for r in rows:
            w.writerow([repr(float(x)) for x in r])


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return {n: np.array([float(r[i]) for r in rows[1:]]) for i, n in enumerate(rows[0])}


def structured(rows, names):
    dt = [("time", np.float64)] + [(n, np.float64) for n in names]
    return np.array([tuple(r) for r in rows], dtype=dt)


def twitch_rows(n, me_h=None):
    """time, then n activation columns: a = 1 from 0.1 to 0.13 s. Co-Simulation: the
    edges are ramps 0.0995-0.0996 s and 0.1295-0.1296 s (inside a 1 ms step); Model
    Exchange (`me_h`): ramps over the one Euler step after 0.1 and 0.13 s."""
    if me_h is None:
        edges = [(0.0995, 0.0996), (0.1295, 0.1296)]
    else:
        edges = [(0.1, 0.1 + me_h), (0.13, 0.13 + me_h)]
    (u0, u1), (d0, d1) = edges
    pts = [(0.0, 0.0), (u0, 0.0), (u1, 1.0), (d0, 1.0), (d1, 0.0), (0.3, 0.0)]
    return [(t, *([a] * n)) for t, a in pts]


def step_rows(t_edge, value, t_stop, me_h=None):
    """tendonForce 0, then `value` from t_edge (a ramp as in twitch_rows)."""
    e0, e1 = (t_edge - 5e-4, t_edge - 4e-4) if me_h is None else (t_edge, t_edge + me_h)
    return [(0.0, 0.0), (e0, 0.0), (e1, value), (t_stop, value)]


def run_sim(fmu, iface, rows, names, start, h, stop, out):
    inp = None
    if rows is not None:
        inp = out.with_suffix(".in.csv")
        write_csv(inp, rows, names)
    cmd = [SIM, "--model", str(fmu), "-o", str(out)]
    if inp is not None:
        cmd += ["-i", str(inp)]
    cmd += [iface, "-s", "0", "-f", repr(stop), "--output-interval", repr(h)]
    for k, v in start.items():
        cmd += ["--init-values", f"{k}={v!r}"]
    t = time.perf_counter()
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    dt = time.perf_counter() - t
    if r.returncode != 0:
        err = [l for l in (r.stdout + r.stderr).splitlines() if not l.startswith("Recorded")]
        raise RuntimeError(f"fmi-sim exit {r.returncode}: {' '.join(cmd)}\n" + "\n".join(err[:8]))
    return read_csv(out), dt, " ".join(cmd)


def run_fmpy(fmu, iface, rows, names, start, h, stop, outputs, **kw):
    t = time.perf_counter()
    res = fmpy.simulate_fmu(
        str(fmu), fmi_type=iface, start_time=0.0, stop_time=stop, output_interval=h,
        start_values=start, input=None if rows is None else structured(rows, names),
        output=outputs, **kw)
    return res, time.perf_counter() - t


def compare(label, sim, ref, tol, checks=(), names=("fmi-sim", "fmpy")):
    outs = [n for n in sim if n != "time"]
    ok = len(sim["time"]) == len(ref["time"]) and np.allclose(sim["time"], ref["time"],
                                                             rtol=0, atol=1e-12)
    if not ok:
        failures.append(f"{label}: time grids differ ({len(sim['time'])} vs {len(ref['time'])})")
        return
    worst, worst_name = 0.0, ""
    for n in outs:
        scale = max(float(np.max(np.abs(ref[n]))), 1e-12)
        d = float(np.max(np.abs(sim[n] - ref[n]))) / scale
        if not np.all(np.isfinite(sim[n])):
            failures.append(f"{label}: {n} not finite")
        if d > worst:
            worst, worst_name = d, n
    a, b = names
    line = (f"{label}: {len(outs)} outputs x {len(sim['time'])} points, "
            f"max |{a} - {b}| / max|{b}| = {worst:.3e}")
    if worst_name:
        line += f" ({worst_name})"
    print(line + f" (limit {tol:g})")
    if worst > tol:
        failures.append(line)
    for what, cond in checks:
        if not cond(sim):
            failures.append(f"{label}: {what}")


def case(name, v, rows, names, start, h, stop, checks=(), me_h=None, me_rows=None):
    fmu = FMU / v / f"{name}.fmu"
    try:
        sim, t_sim, cmd = run_sim(fmu, "cs", rows, names, start, h, stop, WORK / f"{name}-{v}-cs.csv")
    except RuntimeError as e:
        failures.append(f"{name} {v} CS: {e}")
        print(f"{name} {v} CS: FAILED\n{e}")
        return None
    outs = [n for n in sim if n != "time"]
    ref, t_py = run_fmpy(fmu, "CoSimulation", rows, names, start, h, stop, outs)
    print(f"{name} {v} CS ({t_sim:.2f} s fmi-sim, {t_py:.2f} s fmpy): {cmd}")
    compare(f"  {name} {v} CS", sim, ref, CS_TOL, checks)
    if not has_me(fmu):
        print(f"  {name} {v} ME: skipped (no <ModelExchange> in modelDescription.xml)")
        return sim
    try:
        sim_me, t_sim, cmd = run_sim(fmu, "me", me_rows, names, start, me_h, stop,
                                     WORK / f"{name}-{v}-me.csv")
    except RuntimeError as e:
        failures.append(f"{name} {v} ME: {e}")
        print(f"{name} {v} ME: FAILED\n{e}")
        return sim
    ref_me, t_py = run_fmpy(fmu, "ModelExchange", me_rows, names, start, me_h, stop, outs,
                            solver="Euler", step_size=me_h)
    print(f"{name} {v} ME ({t_sim:.2f} s fmi-sim, {t_py:.2f} s fmpy Euler): {cmd}")
    # Both masters take forward-Euler steps of me_h on the same grid with the inputs
    # of the step's start: the same arithmetic.
    compare(f"  {name} {v} ME vs fmpy Euler", sim_me, ref_me, ME_TOL)
    # ... and Euler's answer is the Co-Simulation one up to its first-order error.
    k = np.round(sim["time"] / me_h).astype(int)
    on_cs_grid = {n: sim_me[n][k] for n in sim_me}
    compare(f"  {name} {v} ME (Euler, h = {me_h:g}) vs CS", on_cs_grid, sim, ME_CS_TOL,
            names=("ME", "CS"))
    return sim


F0 = 289.0
ME_TOL = 1e-9
ME_CS_TOL = 1e-2
hill_start = {"tendonSlackLength": 0.0615, "totalLength": 0.1845, "relativeTolerance": 1e-10}
for v in ("fmi2", "fmi3"):
    sim = case("HillMuscle", v, twitch_rows(1), ["activation"], hill_start, 1e-3, 0.3,
               me_h=1e-5, me_rows=twitch_rows(1, 1e-5),
               checks=[("twitch peak tendonForce > 0.5 F0",
                        lambda s: s["tendonForce"].max() > 0.5 * F0),
                       ("tendonForce back below 0.05 F0 at 0.3 s",
                        lambda s: s["tendonForce"][-1] < 0.05 * F0),
                       ("a = 1 on 30 steps", lambda s: s["muscleActivation"].sum() == 30.0)])
    if sim is not None:
        i = int(np.argmax(sim["tendonForce"]))
        print(f"  HillMuscle {v}: tendonForce peak {sim['tendonForce'][i]:.6f} N at t = {sim['time'][i]:.3f} s")

with zipfile.ZipFile(FMU / "fmi3" / "Gait10dof18musc.fmu") as z:
    md = z.read("modelDescription.xml").decode()
muscles = sorted({n.split(".")[0] for n in __import__("re").findall(r'name="([^".]+)\.activation"', md)})
acts = [f"{m}.activation" for m in muscles]
for v in ("fmi2", "fmi3"):
    case("Gait10dof18musc", v, twitch_rows(len(acts)), acts, {"relativeTolerance": 1e-10},
         1e-3, 0.3, me_h=1e-5, me_rows=twitch_rows(len(acts), 1e-5),
         checks=[(f"{len(muscles)} muscles, the twitch gives force",
                  lambda s: len(muscles) == 18
                  and max(s[f"{m}.tendonForce"].max() for m in muscles) > 10.0)])
for v in ("fmi2", "fmi3"):
    case("Limb", v, step_rows(0.3, 100.0, 1.0), ["tendonForce"],
         {"relativeTolerance": 1e-10}, 1e-3, 1.0, me_h=1e-5,
         me_rows=step_rows(0.3, 100.0, 1.0, 1e-5),
         checks=[("the elbow moves", lambda s: np.ptp(s["elbowAngle"]) > 1e-3)])
for v in ("fmi2", "fmi3"):
    case("HangingLoad", v, step_rows(0.5, 150.0, 1.0), ["tendonForce"],
         {"relativeTolerance": 1e-10}, 1e-3, 1.0, me_h=1e-5,
         me_rows=step_rows(0.5, 150.0, 1.0, 1e-5),
         checks=[("the load moves", lambda s: np.ptp(s["totalLength"]) > 1e-4)])

if failures:
    print("\nFAILED:\n  " + "\n  ".join(failures))
    sys.exit(1)
print("fmi-sim agrees with fmpy")
EOF
echo "75-fmi-sim: $((SECONDS - t_start)) s"
