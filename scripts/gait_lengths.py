"""Musculotendon lengths of OpenSim's Gait10dof18musc over its walking motion, and the
CMC reference data resampled, for `cosim experiment gait` (docs/experiments.md, "gait");
and the same for any model and motion, for scripts/gait.sh (docs/gait.md).

Run through scripts/gait-lengths.sh (it makes the pinned venv with opensim==4.6).

    python scripts/gait_lengths.py model --model M.osim --motion M.mot --fmu SET.fmu
            --out DIR [--excitations E.sto] [--forces F.sto]
        OpenSim 4.6: DIR/lengths.csv, every muscle of the set FMU over the motion's
        frames; DIR/excitations.csv and DIR/forces.csv from OpenSim storage files (the
        set's muscles' columns; other columns, e.g. CMC's reserve actuators, ignored and
        counted); the model's forces that are not in the set listed.

    python scripts/gait_lengths.py lengths [--out CSV]
        OpenSim 4.6: every musculotendon length L and lengthening speed dL/dt of the 18
        muscles of data/opensim/Gait10dof18musc/subject01.osim over the inverse-kinematics
        motion subject01_walk_IK.mot (60 Hz) -> walk_lengths.csv
        (`time`, then `<muscle>.totalLength`, `<muscle>.totalLengthRate`).
    python scripts/gait_lengths.py cmc --src DIR [--out-dir DIR]
        No OpenSim: CMC's walk_subject_controls.sto and walk_subject_Actuation_force.sto
        (in DIR) -> walk_cmc_excitations.csv (one row per 5 ms CMC window) and
        walk_cmc_forces.csv (200 Hz), the 18 muscles' columns only.

Coordinates: values from the .mot (degrees -> radians for rotational coordinates when the
header says inDegrees=yes), speeds from the derivative of a not-a-knot cubic spline
through each coordinate's samples. Per frame: coordinate values and speeds set on the
state, realizeVelocity, then Muscle.getLength(state) and getLengtheningSpeed(state)
(the path's geometry, independent of the muscle's own states).
"""

import argparse
import math
import os
import sys

import numpy as np

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))
# the shared OpenSim data code (python/hillmuscle/opensim_data.py), without importing the
# package (its native extension is not built here)
sys.path.insert(0, os.path.join(ROOT, "python", "hillmuscle"))
import opensim_data  # noqa: E402
DATA = os.path.join(ROOT, "data", "opensim", "Gait10dof18musc")
MODEL = os.path.join(DATA, "subject01.osim")
MOTION = os.path.join(DATA, "subject01_walk_IK.mot")
LENGTHS = os.path.join(DATA, "walk_lengths.csv")

#: CMC's controls are constant over each of its 5 ms windows (cmc_time_window 0.005 s).
CMC_WINDOW = 0.005


read_sto = opensim_data.read_sto
in_degrees = opensim_data.in_degrees


class Lengths(opensim_data.Lengths):
    """opensim_data.Lengths of Gait10dof18musc over its walking motion by default."""

    def __init__(self, model_path=MODEL, motion_path=MOTION, muscles=None):
        super().__init__(model_path, motion_path, muscles)


def write_lengths(out):
    lt = Lengths()
    header = ["time"]
    for n in lt.names:
        header += [f"{n}.totalLength", f"{n}.totalLengthRate"]
    with open(out, "w") as f:
        f.write(
            "# Gait10dof18musc musculotendon lengths L [m] and lengthening speeds dL/dt [m/s]"
            " over subject01_walk_IK.mot,\n# computed by scripts/gait_lengths.py with OpenSim "
            f"{lt.opensim.__version__} (data/opensim/README.md)\n"
        )
        f.write(",".join(header) + "\n")
        for t in lt.time:
            ls, vs = lt.at(t)
            row = [f"{t:.8f}"]
            for l, v in zip(ls, vs):
                row += [f"{l:.9f}", f"{v:.7f}"]
            f.write(",".join(row) + "\n")
    print(f"wrote {out}: {len(lt.time)} frames, {len(lt.names)} muscles")


MUSCLES = [
    f"{m}_{s}"
    for s in ("r", "l")
    for m in (
        "hamstrings",
        "bifemsh",
        "glut_max",
        "iliopsoas",
        "rect_fem",
        "vasti",
        "gastroc",
        "soleus",
        "tib_ant",
    )
]


def write_cmc(src, out_dir):
    _, cn, cd = read_sto(os.path.join(src, "walk_subject_controls.sto"))
    _, fn, fd = read_sto(os.path.join(src, "walk_subject_Actuation_force.sto"))
    for names, path in ((cn, "controls"), (fn, "Actuation_force")):
        absent = [m for m in MUSCLES if m not in names]
        if absent:
            raise ValueError(f"walk_subject_{path}.sto: no column for {absent}")
    # Controls: constant on each window (k w, (k + 1) w]; one row per window, at its
    # start, with the value it holds (the first sample after the window's start).
    t0 = math.ceil(cd[0, 0] / CMC_WINDOW - 1e-9) * CMC_WINDOW
    k = np.arange(0, int((cd[-1, 0] - t0) / CMC_WINDOW + 1e-9))
    starts = t0 + CMC_WINDOW * k
    idx = np.searchsorted(cd[:, 0], starts + 1e-7, side="right")
    with open(os.path.join(out_dir, "walk_cmc_excitations.csv"), "w") as f:
        f.write(
            "# CMC excitations (walk_subject_controls.sto, data/opensim/README.md), one row per"
            f" {CMC_WINDOW * 1e3:g} ms CMC window:\n# the value held from the row's time to the"
            " next row's (zero-order hold)\n"
        )
        f.write(",".join(["time"] + [f"{m}.excitation" for m in MUSCLES]) + "\n")
        for t, i in zip(starts, idx):
            row = [f"{t:.3f}"] + [f"{cd[i, cn.index(m)]:.6g}" for m in MUSCLES]
            f.write(",".join(row) + "\n")
    # Forces: linear interpolation of the integrator's samples at 200 Hz.
    grid = starts
    with open(os.path.join(out_dir, "walk_cmc_forces.csv"), "w") as f:
        f.write(
            "# CMC muscle (tendon) forces [N] of OpenSim's Millard2012EquilibriumMuscle"
            " (walk_subject_Actuation_force.sto,\n# data/opensim/README.md), linearly"
            " interpolated at 200 Hz\n"
        )
        f.write(",".join(["time"] + [f"{m}.tendonForce" for m in MUSCLES]) + "\n")
        cols = [np.interp(grid, fd[:, 0], fd[:, fn.index(m)]) for m in MUSCLES]
        for j, t in enumerate(grid):
            f.write(",".join([f"{t:.3f}"] + [f"{c[j]:.2f}" for c in cols]) + "\n")
    print(f"wrote walk_cmc_excitations.csv, walk_cmc_forces.csv: {len(grid)} rows")


def write_model_data(args):
    """`model`: the inputs of `cosim gait` for any model and motion (scripts/gait.sh)."""
    muscles = opensim_data.fmu_muscles(args.fmu)
    lt = opensim_data.Lengths(args.model, args.motion, muscles)
    time, ls, vs = lt.frames()
    cols = {}
    for k, m in enumerate(muscles):
        cols[f"{m}.totalLength"] = ls[:, k]
        cols[f"{m}.totalLengthRate"] = vs[:, k]
    prec = {n: ("{:.9f}" if n.endswith("Length") else "{:.7f}") for n in cols}
    os.makedirs(args.out, exist_ok=True)
    opensim_data.write_csv(
        os.path.join(args.out, "lengths.csv"),
        time,
        cols,
        f"musculotendon lengths L [m] and lengthening speeds dL/dt [m/s] of {args.model}\n"
        f"over {args.motion}, OpenSim {lt.opensim.__version__} (scripts/gait_lengths.py model)",
        prec,
    )
    print(f"lengths.csv: {len(time)} frames {time[0]:g} .. {time[-1]:g} s, {len(muscles)} muscles")
    if lt.held:
        print(f"coordinates without a motion column, held at their defaults: {lt.held}")
    others = [(n, c) for n, c, _ in lt.forces() if n not in muscles]
    if others:
        print(f"{len(others)} force(s) of the model not in the set: "
              + ", ".join(f"{n} ({c})" for n, c in others))
    for path, what, var, name in (
        (args.excitations, "excitation", "excitation", "excitations.csv"),
        (args.forces, "tendon force", "tendonForce", "forces.csv"),
    ):
        if path is None:
            continue
        t, y, ignored = opensim_data.muscle_columns(path, muscles, what)
        opensim_data.write_csv(
            os.path.join(args.out, name),
            t,
            {f"{m}.{var}": y[:, k] for k, m in enumerate(muscles)},
            f"{what} of the set's muscles from {path} (scripts/gait_lengths.py model)",
        )
        print(f"{name}: {len(t)} rows {t[0]:g} .. {t[-1]:g} s from {path}"
              + (f"; {len(ignored)} other column(s) ignored" if ignored else ""))


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = p.add_subparsers(dest="cmd", required=True)
    a = sub.add_parser("lengths")
    a.add_argument("--out", default=LENGTHS)
    b = sub.add_parser("cmc")
    b.add_argument("--src", required=True)
    b.add_argument("--out-dir", default=DATA)
    c = sub.add_parser("model")
    for a in ("--model", "--motion", "--fmu", "--out"):
        c.add_argument(a, required=True)
    c.add_argument("--excitations")
    c.add_argument("--forces")
    args = p.parse_args(argv)
    try:
        if args.cmd == "lengths":
            write_lengths(args.out)
        elif args.cmd == "model":
            write_model_data(args)
        else:
            write_cmc(args.src, args.out_dir)
    except (ValueError, OSError) as e:
        print(f"gait_lengths.py: error: {e}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
