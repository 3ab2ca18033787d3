"""The set engine: a partition's simulations as the muscles of one muscle-set FMU
(docs/muscle-set.md) instead of one HillMuscle simulation each.

- A set muscle is one (grid point, mode) simulation: its own tendonSlackLength,
  tendonStrainAtMaxForce, activation, tendonModel, rigidTendonLength and forceVelocityLaw,
  set by value reference before initialisation; every other parameter is HillMuscle's
  start value (written into the set's table from HillMuscle.fmu's modelDescription.xml,
  so a set muscle is the single FMU's muscle bit for bit).
- All muscles of a set step with one communication step h = T / STEPS, so a partition's
  points are grouped by duration T (grid.py's order keeps a duration's points together):
  one group = one run of the set, 3 muscles per point (elastic, rigidLTs, rigidLoaded).
- The sets are packaged once per run by the driver (`package_sets`, one set FMU per muscle
  count the partitions need, around the prebuilt set library: no compiler) and loaded once
  per worker process; groups are run one after the other on that instance (fmi2Reset).
- Per step: one fmi2SetReal of every muscle's totalLength and totalLengthRate, one
  fmi2DoStep, one fmi2GetReal of every muscle's outputs, straight from and into numpy
  buffers (no per-muscle Python work per step).
- A set call that fails (a refused value, a step that fails for one muscle: the set is
  then unchanged) fails the group: its points are run again on the single engine, which
  records each point's own error; the rows say which engine produced them.
"""
import ctypes
import os
import re
import subprocess
import time

import numpy as np

from . import model, sim

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
# the per-muscle variables a run sets (MODES gives the Enumerations)
INTEGERS = ("tendonModel", "rigidTendonLength", "forceVelocityLaw")
REALS = ("tendonSlackLength", "tendonStrainAtMaxForce", "activation",
         "totalLength", "totalLengthRate")
# the outputs a mode's measures use (sim.finish: tendonForce, muscleLength and activeForce
# of every run; tendonLength and tendonVelocity of the elastic run only), as indices into
# sim.OUTPUTS; the others are not read (a get costs ~30 ns per value in the set, a third of
# a muscle-step) and are NaN in the arrays returned. Reading fewer cannot change a row: the
# FMU refuses to return a non-finite value, and muscleVelocity of a run, tendonLength
# and tendonVelocity of a rigid run (constant, 0) are not used.
READ = {"elastic": (0, 1, 2, 4, 5), "rigidLTs": (0, 1, 5), "rigidLoaded": (0, 1, 5)}
ALL = tuple(range(len(sim.OUTPUTS)))
# HillMuscle's per-muscle parameters written into the set's table (its start values)
TABLE_KEYS = (
    "maxIsometricForce", "optimalMuscleLength", "tendonSlackLength", "tendonStrainAtMaxForce",
    "tendonShapeFactor", "maxContractionVelocity", "hillCurvature", "forceLengthCenter",
    "forceLengthWidth", "passiveC1", "passiveC2", "forceVelocityLaw", "eccentricForceMax",
    "eccentricShapeFactor", "fiberDamping", "activationTimeConstant",
    "deactivationTimeConstant", "pennationAngleAtOptimal", "tendonModel",
    "activationDynamics", "initialization", "rigidTendonLength", "clutchLaw",
    "initialTendonForce", "activation", "excitation",
)


def groups(pts):
    """A partition's points grouped by duration: lists of indices into pts (first-seen
    order of the durations, the points in their order)."""
    out = {}
    for i, p in enumerate(pts):
        out.setdefault(p["duration"], []).append(i)
    return list(out.values())


def muscle_counts(parts):
    """The set sizes (muscles) the partitions' groups need."""
    return sorted({len(sim.MODES) * len(g) for pts in parts for g in groups(pts)})


def hill_starts(hill_fmu):
    """HillMuscle's start values of TABLE_KEYS ({name: Python value})."""
    from fmpy import read_model_description
    md = read_model_description(hill_fmu)
    out = {}
    for v in md.modelVariables:
        if v.name in TABLE_KEYS:
            if v.start is None:
                raise RuntimeError(f"{hill_fmu}: {v.name} has no start value")
            out[v.name] = int(v.start) if v.type in ("Integer", "Enumeration") \
                else float(v.start)
    missing = [k for k in TABLE_KEYS if k not in out]
    if missing:
        raise RuntimeError(f"{hill_fmu}: no variable {', '.join(missing)}")
    return out


def table_text(name, n, starts):
    """A TOML muscle table of n muscles m0 ... m{n-1}, each with HillMuscle's values."""
    lines = [f'name = "{name}"', ""]
    for i in range(n):
        lines += ["[[muscle]]", f'name = "m{i}"']
        lines += [f"{k} = {starts[k]!r}" for k in TABLE_KEYS]
        lines.append("")
    return "\n".join(lines)


def package_cmd():
    """The package tool: the release binary if built, else through cargo."""
    exe = os.path.join(ROOT, "target", "release", "package")
    if os.access(exe, os.X_OK):
        return [exe]
    return ["cargo", "run", "--release", "-q", "-p", "package", "--"]


def package_sets(counts, out_dir, hill_fmu):
    """Package one set FMU per muscle count into out_dir (`--no-build`: the prebuilt set
    library); returns {muscles: path of the FMI 2 FMU}."""
    os.makedirs(out_dir, exist_ok=True)
    starts = hill_starts(hill_fmu)
    out = {}
    for n in counts:
        name = f"ComplianceMapSet{n}"
        table = os.path.join(out_dir, f"{name}.muscles.toml")
        with open(table, "w") as f:
            f.write(table_text(name, n, starts))
        cmd = package_cmd() + ["--muscles", table, "--name", name, "--out", out_dir,
                               "--no-build"]
        r = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)
        path = os.path.join(out_dir, "fmi2", f"{name}.fmu")
        if r.returncode != 0 or not os.path.exists(path):
            raise RuntimeError(f"packaging the {n}-muscle set failed ({' '.join(cmd)}): "
                               f"{r.stderr.strip()[-2000:]}")
        out[n] = os.path.abspath(path)
    return out


_INT = ctypes.c_int
_P = ctypes.c_void_p
_REAL_IO = ctypes.CFUNCTYPE(_INT, _P, _P, ctypes.c_size_t, _P)
_DO_STEP = ctypes.CFUNCTYPE(_INT, _P, ctypes.c_double, ctypes.c_double, _INT)


class SetInstance:
    """One instance of a set FMU of n muscles, reused for many groups (fmi2Reset)."""

    def __init__(self, fmu_path):
        self.path = fmu_path
        self.messages = sim.MESSAGES
        md, self.unzipdir, self.fmu, self._cb = sim.load(fmu_path, "set", self.messages)
        vr = {v.name: v.valueReference for v in md.modelVariables}
        self.names = [v.name[:-len(".totalLength")] for v in md.modelVariables
                      if v.name.endswith(".totalLength")]
        self.n = n = len(self.names)

        def vrs(names):
            return np.array([vr[f"{m}.{x}"] for m in self.names for x in names],
                            dtype=np.uint32)
        self.tol_vr = vr["relativeTolerance"]
        self.int_vr = vrs(INTEGERS)
        self.real_vr = vrs(REALS)
        self.in_vr = vrs(("totalLength", "totalLengthRate"))
        self.out_vr = vrs(sim.OUTPUTS).reshape(n, len(sim.OUTPUTS))
        f = self.fmu._functions
        addr = lambda name: ctypes.cast(f[name], _P).value  # noqa: E731
        self._set = _REAL_IO(addr("fmi2SetReal"))
        self._set_int = _REAL_IO(addr("fmi2SetInteger"))
        self._get = _REAL_IO(addr("fmi2GetReal"))
        self._step = _DO_STEP(addr("fmi2DoStep"))
        self.fresh = True
        self._md = md  # until check_parameters has run

    def check_parameters(self):
        """Every muscle's parameters that a run does not set are the table's, i.e.
        HillMuscle's start values (read back once, in Initialization Mode, so a set that
        maps them differently is refused by name)."""
        md, self._md = self._md, None
        for v in md.modelVariables:
            if v.causality != "parameter" or v.type != "Real" or "." not in v.name:
                continue
            key = v.name.split(".", 1)[1]
            if key not in TABLE_KEYS or key in REALS:
                continue
            got = self.fmu.getReal([v.valueReference])[0]
            if got != float(v.start):
                raise RuntimeError(f"{self.path}: {v.name} = {got!r}, not its start value "
                                   f"{v.start}")

    def error(self, what):
        msg = "; ".join(self.messages) or "no message"
        return RuntimeError(f"{what} failed: {msg}")

    def _ok(self, status, what):
        if status > 1:
            raise self.error(what)

    def run(self, specs, lengths, rates, h, all_outputs=False):
        """Run the muscles of `specs` [(mode, lts, eps0, activation, law, k)] over the
        movements lengths[k], rates[k] (arrays of STEPS + 1 and STEPS) with step h;
        returns one array (STEPS + 1, len(OUTPUTS)) per spec, the columns its mode's
        measures do not use NaN (all read with `all_outputs`). Muscles beyond len(specs)
        repeat the first spec and are not read."""
        n, m = self.n, len(specs)
        if m > n:
            raise ValueError(f"{m} muscles for a set of {n}")
        specs = list(specs) + [specs[0]] * (n - m)
        fmu, c = self.fmu, self.fmu.component
        self.messages.clear()
        if not self.fresh:
            fmu.reset()
        self.fresh = False
        ints = np.array([(sim.MODES[s[0]][0], sim.MODES[s[0]][1], s[4]) for s in specs],
                        dtype=np.int32).ravel()
        reals = np.array([(s[1], s[2], s[3], lengths[s[5]][0], rates[s[5]][0])
                          for s in specs], dtype=np.float64).ravel()
        self._ok(self._set_int(c, self.int_vr.ctypes.data, ints.size, ints.ctypes.data),
                 "fmi2SetInteger of " + ", ".join(INTEGERS))
        tol = np.array([sim.TOLERANCE])
        vr = np.array([self.tol_vr], dtype=np.uint32)
        self._ok(self._set(c, vr.ctypes.data, 1, tol.ctypes.data),
                 "fmi2SetReal of relativeTolerance")
        self._ok(self._set(c, self.real_vr.ctypes.data, reals.size, reals.ctypes.data),
                 "fmi2SetReal of " + ", ".join(REALS))
        try:
            fmu.setupExperiment(startTime=0.0)
            fmu.enterInitializationMode()
            if self._md is not None:
                self.check_parameters()
            fmu.exitInitializationMode()
        except Exception as exc:  # fmpy's exception names the call, the log the muscle
            raise RuntimeError(f"{exc} {'; '.join(self.messages)}".strip()) from exc
        steps = len(rates[specs[0][5]])
        # inputs, one row per step: (L, dL/dt) of muscle 0, muscle 1, ...
        inp = np.empty((steps, n, 2))
        for j, s in enumerate(specs):
            inp[:, j, 0] = lengths[s[5]][:steps]
            inp[:, j, 1] = rates[s[5]]
        # outputs, one row per step: the columns read of muscle 0, muscle 1, ... (m only)
        cols = [ALL if all_outputs else READ[s[0]] for s in specs[:m]]
        out_vr = np.concatenate([self.out_vr[j, list(cj)] for j, cj in enumerate(cols)])
        nout = out_vr.size
        out = np.empty((steps + 1, nout))
        ni = 2 * n
        ivr, ovr = self.in_vr.ctypes.data, out_vr.ctypes.data
        ib, istr = inp.ctypes.data, inp.strides[0]
        ob, ostr = out.ctypes.data, out.strides[0]
        set_, step, get = self._set, self._step, self._get
        if get(c, ovr, nout, ob) > 1:
            raise self.error("fmi2GetReal")
        t = 0.0
        for k, ia, oa in zip(range(1, steps + 1), range(ib, ib + steps * istr, istr),
                             range(ob + ostr, ob + (steps + 1) * ostr, ostr)):
            if set_(c, ivr, ni, ia) > 1:
                raise self.error(f"fmi2SetReal at t = {t:.6g} s")
            if step(c, t, h, 1) > 1:
                raise self.error(f"fmi2DoStep at t = {t:.6g} s")
            t = k * h  # as the single engine: (k + 1) h after step k
            if get(c, ovr, nout, oa) > 1:
                raise self.error(f"fmi2GetReal at t = {t:.6g} s")
        runs, off = [], 0
        for cj in cols:
            o = np.full((steps + 1, len(sim.OUTPUTS)), np.nan)
            o[:, list(cj)] = out[:, off:off + len(cj)]
            off += len(cj)
            runs.append(o)
        return runs

    def free(self):
        try:
            self.fmu.freeInstance()
        except Exception:
            pass


# per worker process: each set FMU loaded once, kept for all tasks (by path and
# modification time: a set packaged again at the same path is loaded again)
_SETS = {}


def _key(path):
    return (path, os.path.getmtime(path))


def set_instance(path):
    key = _key(path)
    inst = _SETS.get(key)
    if inst is None:
        inst = _SETS[key] = SetInstance(path)
    return inst


def drop(path):
    inst = _SETS.pop(_key(path), None)
    if inst is not None:
        inst.free()


def pick(sets, muscles):
    """The smallest packaged set with at least `muscles` muscles."""
    fit = [n for n in sets if n >= muscles]
    if not fit:
        raise RuntimeError(f"no set of >= {muscles} muscles packaged (have {sorted(sets)})")
    return sets[min(fit)]


def name_muscles(msg, specs, pts):
    """The set's message with each muscle `mJ` named by its point and mode."""
    def sub(mt):
        j = int(mt.group(1))
        if j < len(specs):
            s = specs[j]
            return f"m{j} (point {pts[s[5]]['point_id']} {s[0]})"
        return mt.group(0)
    return re.sub(r"\bm(\d+)\b", sub, msg)


def simulate_group(sets, fmu_path, pts):
    """Rows of points of one duration, run as the muscles of one set FMU."""
    t0 = time.perf_counter()
    rows, live = [], []
    for p in pts:
        row, mv = sim.prepare(p)
        row["engine"] = "set"
        rows.append(row)
        if mv is not None:
            live.append((len(rows) - 1, p, mv))
    if not live:
        for row in rows:
            row["sim_seconds"] = (time.perf_counter() - t0) / len(rows)
        return rows
    h = live[0][2][2]
    specs, lengths, rates = [], [], []
    for k, (_, p, (L, r, hp)) in enumerate(live):
        if hp != h:
            raise ValueError(f"point {p['point_id']}: step {hp} in a group of step {h}")
        lengths.append(L)
        rates.append(r)
        law = int(p.get("force_velocity_law", 1))
        for mode in sim.MODES:
            specs.append((mode, p["lts_ratio"] * model.LMOPT, p["eps0"], p["activation"],
                          law, k))
    path = pick(sets, len(specs))
    try:
        out = set_instance(path).run(specs, lengths, rates, h)
    except Exception as exc:
        # the set refused a value or a step for one of its muscles (the set is then
        # unchanged): run these points on the single engine, which records each one's error
        drop(path)
        note = name_muscles(str(exc), specs, [p for _, p, _ in live])
        for i, p, _ in live:
            rows[i] = sim.simulate_point(fmu_path, p)
            rows[i]["engine"] = f"single (set failed: {note})"[:2000]
        return rows
    j = 0
    for i, p, (L, r, _) in live:
        runs = {}
        row = rows[i]
        for mode in sim.MODES:
            o = out[j]
            j += 1
            if np.all(np.isfinite(o[:, list(READ[mode])])):
                runs[mode] = o
            else:
                row["status"] = "error"
                row["error"] += f"{mode}: non-finite output; "
        sim.finish(row, runs, r)
    dt = (time.perf_counter() - t0) / len(rows)
    for row in rows:
        row["sim_seconds"] = dt
    return rows


def simulate_points(sets, fmu_path, pts):
    """Rows of a partition's points (in their order), one set run per duration."""
    rows = [None] * len(pts)
    for g in groups(pts):
        for i, row in zip(g, simulate_group(sets, fmu_path, [pts[i] for i in g])):
            rows[i] = row
    return rows
