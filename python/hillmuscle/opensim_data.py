"""OpenSim data for HillMuscle set FMUs: musculotendon lengths and lengthening speeds of a
model's muscles over a motion (OpenSim 4.6's Python API), and OpenSim storage files
(.mot/.sto) read into columns per muscle.

Pure Python (numpy, scipy; `opensim` only for `Lengths`), so both the `hillmuscle` package
and scripts/gait_lengths.py (the gait workflow, scripts/gait.sh) use the same code.

Lengths: the motion's coordinate values (degrees -> radians for rotational coordinates
when the header says inDegrees=yes), speeds from the derivative of a not-a-knot cubic
spline through each coordinate's samples. Per frame: values and speeds set on the state,
realizeVelocity, then Muscle.getLength(state) and getLengtheningSpeed(state) (the path's
geometry, independent of the muscle's own states).
"""

import re
import zipfile

import numpy as np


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
        raise ValueError(f"{path}: no endheader line (not an OpenSim .mot/.sto file)")
    if i + 1 >= len(lines):
        raise ValueError(f"{path}: no column line after endheader")
    names = [n.strip() for n in lines[i + 1].split("\t")]
    rows = []
    for k, line in enumerate(lines[i + 2 :], start=i + 3):
        if not line.strip():
            continue
        try:
            rows.append([float(x) for x in line.split()])
        except ValueError as e:
            raise ValueError(f"{path}: line {k}: {e}") from None
        if len(rows[-1]) != len(names):
            raise ValueError(
                f"{path}: line {k} has {len(rows[-1])} values, the column line {len(names)}"
            )
    if not rows:
        raise ValueError(f"{path}: no data rows")
    if names[0].lower() != "time":
        raise ValueError(f"{path}: the first column is {names[0]!r}, not time")
    data = np.array(rows)
    if np.any(np.diff(data[:, 0]) <= 0):
        k = int(np.argmax(np.diff(data[:, 0]) <= 0))
        raise ValueError(f"{path}: time does not increase at row {k + 2} (t = {data[k + 1, 0]})")
    return header, names, data


def in_degrees(header, path):
    v = header.get("inDegrees", "").lower()
    if v not in ("yes", "no"):
        raise ValueError(f"{path}: header has no inDegrees=yes/no")
    return v == "yes"


def column_name(column):
    """A storage column's short name: `/jointset/knee_r/knee_angle_r/value` ->
    `knee_angle_r`, `/forceset/soleus_r` -> `soleus_r`, `soleus_r|tendon_force` ->
    `soleus_r`; a plain name stays as it is. (None for a `/speed` column.)"""
    c = column.split("|")[0]
    if "/" not in c:
        return c
    parts = [p for p in c.split("/") if p]
    if parts and parts[-1] == "speed":
        return None
    if parts and parts[-1] == "value":
        parts = parts[:-1]
    return parts[-1] if parts else c


def fmu_muscles(fmu_path):
    """The muscles of a HillMuscle set FMU: every input `<muscle>.totalLength`, in order."""
    with zipfile.ZipFile(fmu_path) as z:
        xml = z.read("modelDescription.xml").decode()
    names = []
    for m in re.finditer(r"<ScalarVariable\b[^>]*>|<Float64\b[^>]*>", xml):
        tag = m.group(0)
        name = re.search(r'\bname="([^"]*)"', tag)
        causality = re.search(r'\bcausality="([^"]*)"', tag)
        if name and causality and causality.group(1) == "input":
            if name.group(1).endswith(".totalLength"):
                names.append(name.group(1)[: -len(".totalLength")])
    if not names:
        raise ValueError(f"{fmu_path}: no <muscle>.totalLength input: not a muscle set FMU")
    return names


class Lengths:
    """A model with a motion's coordinate splines: musculotendon lengths and lengthening
    speeds of its muscles at any time inside the motion.

    `muscles`: the names to compute (default: every Muscle of the model; an unknown name is
    an error). Every motion column must be a coordinate of the model (else ValueError
    naming all such columns); a coordinate without a column stays at its default value and
    is listed in `held`."""

    def __init__(self, model_path, motion_path, muscles=None):
        import opensim
        from scipy.interpolate import CubicSpline

        self.opensim = opensim
        # No opensim.log file; the model's missing visualisation meshes are not errors.
        opensim.Logger.removeFileSink()
        opensim.Logger.setLevelString("error")
        self.model = opensim.Model(str(model_path))
        self.state = self.model.initSystem()
        header, names, data = read_sto(motion_path)
        degrees = in_degrees(header, motion_path)
        self.time = data[:, 0]
        if len(self.time) < 2:
            raise ValueError(f"{motion_path}: one frame; a motion needs two or more")
        cs = self.model.getCoordinateSet()
        self.coords = []
        unknown = []
        seen = set()
        for j, col in enumerate(names[1:], start=1):
            n = column_name(col)
            if n is None:
                continue
            if not cs.contains(n):
                unknown.append(col)
                continue
            c = cs.get(n)
            q = data[:, j].copy()
            if degrees and c.getMotionType() == opensim.Coordinate.Rotational:
                q = np.deg2rad(q)
            self.coords.append((c, CubicSpline(self.time, q)))
            seen.add(n)
        if unknown:
            raise ValueError(
                f"{motion_path}: column(s) {unknown} name no coordinate of the model "
                f"{model_path}"
            )
        self.held = [
            cs.get(i).getName() for i in range(cs.getSize()) if cs.get(i).getName() not in seen
        ]
        ms = self.model.getMuscles()
        by_name = {ms.get(i).getName(): ms.get(i) for i in range(ms.getSize())}
        if muscles is None:
            muscles = list(by_name)
        absent = [m for m in muscles if m not in by_name]
        if absent:
            raise ValueError(f"{model_path}: no muscle(s) {absent} in the model")
        self.names = list(muscles)
        self.muscles = [by_name[m] for m in self.names]

    def at(self, t):
        """(lengths, lengthening speeds) of the muscles at time t, in `names` order."""
        for c, s in self.coords:
            c.setValue(self.state, float(s(t)), False)
        for c, s in self.coords:
            c.setSpeedValue(self.state, float(s(t, 1)))
        self.model.realizeVelocity(self.state)
        return (
            [m.getLength(self.state) for m in self.muscles],
            [m.getLengtheningSpeed(self.state) for m in self.muscles],
        )

    def forces(self):
        """`forces_of` of the loaded model (no second load)."""
        return _forces(self.opensim, self.model)

    def frames(self):
        """(time, L [frames x muscles], dL/dt [frames x muscles]) at the motion's frames."""
        ls, vs = zip(*(self.at(t) for t in self.time))
        return self.time.copy(), np.array(ls), np.array(vs)


def forces_of(model_path):
    """Every element of the model's ForceSet: [(name, class, is_muscle)] (OpenSim API)."""
    import opensim

    opensim.Logger.removeFileSink()
    opensim.Logger.setLevelString("error")
    return _forces(opensim, opensim.Model(str(model_path)))


def _forces(opensim, model):
    fs = model.getForceSet()
    out = []
    for i in range(fs.getSize()):
        f = fs.get(i)
        out.append((f.getName(), f.getConcreteClassName(), opensim.Muscle.safeDownCast(f) is not None))
    return out


def muscle_columns(path, muscles, what):
    """The columns of storage file `path` for `muscles` (matched by `column_name`):
    (time, array [rows x muscles], ignored column names). A muscle without a column is a
    ValueError naming all of them and `what` (e.g. "excitation")."""
    _, names, data = read_sto(path)
    index = {}
    ignored = []
    for j, col in enumerate(names[1:], start=1):
        n = column_name(col)
        if n in muscles and n not in index:
            index[n] = j
        else:
            ignored.append(col)
    absent = [m for m in muscles if m not in index]
    if absent:
        raise ValueError(f"{path}: no {what} column for muscle(s) {absent} of the set")
    return data[:, 0].copy(), data[:, [index[m] for m in muscles]], ignored


def write_csv(path, time, columns, comment, precision=None):
    """A CSV with `time` and `columns` ({name: values}), `comment` lines first (`# `)."""
    precision = precision or {}
    with open(path, "w") as f:
        for line in comment.splitlines():
            f.write(f"# {line}\n")
        f.write(",".join(["time"] + list(columns)) + "\n")
        fmts = [precision.get(n, "{:.9g}") for n in columns]
        vals = list(columns.values())
        for k, t in enumerate(time):
            row = [f"{t:.8f}"] + [fm.format(v[k]) for fm, v in zip(fmts, vals)]
            f.write(",".join(row) + "\n")
