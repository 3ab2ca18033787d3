"""Musculotendon lengths of OpenSim's Gait10dof18musc over its walking motion, and the
CMC reference data resampled, for `cosim experiment gait` (docs/experiments.md, "gait").

Run through scripts/gait-lengths.sh (it makes the pinned venv with opensim==4.6).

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
DATA = os.path.join(ROOT, "data", "opensim", "Gait10dof18musc")
MODEL = os.path.join(DATA, "subject01.osim")
MOTION = os.path.join(DATA, "subject01_walk_IK.mot")
LENGTHS = os.path.join(DATA, "walk_lengths.csv")

#: CMC's controls are constant over each of its 5 ms windows (cmc_time_window 0.005 s).
CMC_WINDOW = 0.005


def read_sto(path):
    """An OpenSim .mot/.sto file: (header dict, column names, array rows x columns)."""
    header = {}
    with open(path) as f:
        lines = f.read().splitlines()
    for i, line in enumerate(lines):
        if line.strip().lower() == "endheader":
            break
        if "=" in line:
            k, v = line.split("=", 1)
            header[k.strip()] = v.strip()
    else:
        raise ValueError(f"{path}: no endheader line")
    names = lines[i + 1].split("\t")
    names = [n.strip() for n in names]
    rows = [
        [float(x) for x in line.split()] for line in lines[i + 2 :] if line.strip()
    ]
    data = np.array(rows)
    if data.shape[1] != len(names):
        raise ValueError(f"{path}: {data.shape[1]} columns, header names {len(names)}")
    return header, names, data


def in_degrees(header, path):
    v = header.get("inDegrees", "").lower()
    if v not in ("yes", "no"):
        raise ValueError(f"{path}: header has no inDegrees=yes/no")
    return v == "yes"


class Lengths:
    """The model with the motion's coordinate splines: lengths and speeds at any time."""

    def __init__(self, model_path=MODEL, motion_path=MOTION):
        import opensim
        from scipy.interpolate import CubicSpline

        self.opensim = opensim
        # No opensim.log file; the model's missing visualisation meshes are not errors.
        opensim.Logger.removeFileSink()
        opensim.Logger.setLevelString("error")
        self.model = opensim.Model(model_path)
        self.state = self.model.initSystem()
        header, names, data = read_sto(motion_path)
        degrees = in_degrees(header, motion_path)
        self.time = data[:, 0]
        cs = self.model.getCoordinateSet()
        self.coords = []
        for j, n in enumerate(names[1:], start=1):
            if not cs.contains(n):
                raise ValueError(f"{motion_path}: column {n} is no coordinate of the model")
            c = cs.get(n)
            q = data[:, j].copy()
            if degrees and c.getMotionType() == opensim.Coordinate.Rotational:
                q = np.deg2rad(q)
            self.coords.append((c, CubicSpline(self.time, q)))
        missing = [
            cs.get(i).getName()
            for i in range(cs.getSize())
            if cs.get(i).getName() not in names
        ]
        if missing:
            raise ValueError(f"{motion_path}: no column for coordinate(s) {missing}")
        ms = self.model.getMuscles()
        self.muscles = [ms.get(i) for i in range(ms.getSize())]
        self.names = [m.getName() for m in self.muscles]

    def at(self, t):
        """(lengths, lengthening speeds) of every muscle at time t, in model order."""
        for c, s in self.coords:
            c.setValue(self.state, float(s(t)), False)
        for c, s in self.coords:
            c.setSpeedValue(self.state, float(s(t, 1)))
        self.model.realizeVelocity(self.state)
        return (
            [m.getLength(self.state) for m in self.muscles],
            [m.getLengtheningSpeed(self.state) for m in self.muscles],
        )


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


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = p.add_subparsers(dest="cmd", required=True)
    a = sub.add_parser("lengths")
    a.add_argument("--out", default=LENGTHS)
    b = sub.add_parser("cmc")
    b.add_argument("--src", required=True)
    b.add_argument("--out-dir", default=DATA)
    args = p.parse_args(argv)
    if args.cmd == "lengths":
        write_lengths(args.out)
    else:
        write_cmc(args.src, args.out_dir)


if __name__ == "__main__":
    sys.exit(main())
