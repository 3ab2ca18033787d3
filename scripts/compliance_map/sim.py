"""One worker's simulations: the HillMuscle FMU (FMI 2 Co-Simulation) loaded once per
process through fmpy's low-level API, one instance per tendon mode, reset between runs.

A grid point runs three simulations over the same minimum-jerk length change: the elastic
tendon (`tendonModel = 1`) and two rigid-tendon conventions (`tendonModel = 2`): the
tendon held at its slack length LTs (`rigidTendonLength = 1`) and at its loaded length
at the start (`rigidTendonLength = 2`, so both modes start from the same state)."""
import ctypes
import math
import os
import time

import numpy as np

from . import model

# Value references (modelDescription/HillMuscle.toml; docs/model.md section 3).
VR = dict(
    totalLength=1, totalLengthRate=2, activation=3,
    tendonForce=10, muscleLength=11, tendonLength=12,
    muscleVelocity=20, tendonVelocity=21, activeForce=22,
    tendonModel=100, relativeTolerance=101, initialization=103, rigidTendonLength=104,
    forceVelocityLaw=106,
    maxIsometricForce=110, optimalMuscleLength=111, tendonSlackLength=112,
    tendonStrainAtMaxForce=113,
)
OUTPUTS = ("tendonForce", "muscleLength", "tendonLength", "muscleVelocity",
           "tendonVelocity", "activeForce")
# mode name -> (tendonModel, rigidTendonLength)
MODES = {"elastic": (1, 1), "rigidLTs": (2, 1), "rigidLoaded": (2, 2)}
AMPLITUDE = 0.2  # length change in LMopt
STEPS = 1000     # communication steps per movement (docs/compliance-map.md: step check)
TOLERANCE = 1e-6
# a run whose tendon force drops below this fraction of F0 went slack: the movement is
# faster than the muscle can shorten at that activation; kept, flagged, left out of maps
SLACK = 0.005

# The FMUs' error messages in this process. fmpy's native logger proxy (addLoggerProxy)
# keeps one logger per process, the last one installed, so every instance's messages land
# in the logger of the last instance created: all instances share this list, and each run
# clears it first (a worker runs one FMU call at a time).
MESSAGES = []


def load(fmu_path, name, messages):
    """Extract and instantiate an FMI 2 co-simulation FMU through fmpy's low-level API;
    the logger appends error messages (status >= error) to `messages` (at most 20).
    Returns (modelDescription, unzip folder, FMU2Slave, callbacks)."""
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import (FMU2Slave, fmi2CallbackAllocateMemoryTYPE,
                           fmi2CallbackFreeMemoryTYPE, fmi2CallbackFunctions,
                           fmi2CallbackLoggerTYPE)
    from fmpy.fmi2 import calloc, free
    md = read_model_description(fmu_path)
    unzipdir = extract(fmu_path)

    def logger(component, instance, status, category, message):
        if status >= 2 and len(messages) < 20:
            messages.append(message.decode("utf-8", "replace"))

    cb = fmi2CallbackFunctions()
    cb.logger = fmi2CallbackLoggerTYPE(logger)
    cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
    cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
    try:
        from fmpy.logging import addLoggerProxy
        addLoggerProxy(ctypes.byref(cb))
    except Exception:  # pragma: no cover - the proxy formats varargs; optional
        pass
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipdir,
                    modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
    fmu.instantiate(callbacks=cb, loggingOn=False)
    return md, unzipdir, fmu, cb


class Instance:
    """One FMU instance that runs many parameter sets (fmi2Reset between runs)."""

    def __init__(self, fmu_path, name):
        self.messages = MESSAGES
        md, self.unzipdir, self.fmu, self._cb = load(fmu_path, name, self.messages)
        self.fresh = True
        self.runs = 0
        f = self.fmu._functions
        self._set = f["fmi2SetReal"]
        self._get = f["fmi2GetReal"]
        self._step = f["fmi2DoStep"]
        self._in_vr = (ctypes.c_uint * 2)(VR["totalLength"], VR["totalLengthRate"])
        self._in_val = (ctypes.c_double * 2)()
        self._out_vr = (ctypes.c_uint * len(OUTPUTS))(*[VR[o] for o in OUTPUTS])
        self._out_val = (ctypes.c_double * len(OUTPUTS))()

    def error(self, what):
        msg = "; ".join(self.messages) or "no message"
        return RuntimeError(f"{what} failed: {msg}")

    def run(self, mode, lts, eps0, a, lengths, rates, h, law=1):
        """Simulate one movement with forceVelocityLaw `law` (1: the thesis' 3.38, 2: the
        eccentric-saturating law of docs/force-velocity.md); returns an array
        (steps + 1, len(OUTPUTS))."""
        fmu = self.fmu
        self.messages.clear()
        if not self.fresh:
            fmu.reset()
        self.fresh = False
        self.runs += 1
        tm, rtl = MODES[mode]
        try:
            fmu.setInteger([VR["tendonModel"], VR["rigidTendonLength"],
                            VR["forceVelocityLaw"]], [tm, rtl, law])
            fmu.setReal([VR["tendonSlackLength"], VR["tendonStrainAtMaxForce"],
                         VR["relativeTolerance"], VR["activation"],
                         VR["totalLength"], VR["totalLengthRate"]],
                        [lts, eps0, TOLERANCE, a, lengths[0], rates[0]])
            fmu.setupExperiment(startTime=0.0)
            fmu.enterInitializationMode()
            fmu.exitInitializationMode()
        except Exception as exc:  # fmpy's exception names the call, the log the variable
            raise RuntimeError(f"{exc} {'; '.join(self.messages)}".strip()) from exc
        n = len(rates)
        out = np.empty((n + 1, len(OUTPUTS)))
        c = fmu.component
        iv, ivl, ov, ovl = self._in_vr, self._in_val, self._out_vr, self._out_val
        no = len(OUTPUTS)
        if self._get(c, ov, no, ovl) > 1:
            raise self.error("fmi2GetReal")
        out[0] = ovl
        t = 0.0
        for k in range(n):
            ivl[0] = lengths[k]
            ivl[1] = rates[k]
            if self._set(c, iv, 2, ivl) > 1:
                raise self.error("fmi2SetReal")
            if self._step(c, t, h, 1) > 1:
                raise self.error(f"fmi2DoStep at t = {t:.6g} s")
            t = (k + 1) * h
            if self._get(c, ov, no, ovl) > 1:
                raise self.error("fmi2GetReal")
            out[k + 1] = ovl
        return out

    def free(self):
        try:
            self.fmu.freeInstance()
        except Exception:
            pass


# Per-process cache: each dask worker process loads the FMU once (first task) and keeps
# its instances for all later tasks.
_INSTANCES = {}


def instance(fmu_path, mode):
    key = (os.path.abspath(fmu_path), mode)
    inst = _INSTANCES.get(key)
    if inst is None:
        inst = _INSTANCES[key] = Instance(fmu_path, mode)
    return inst


def drop(fmu_path, mode):
    """Forget an instance after a failure (it may be in an error state)."""
    inst = _INSTANCES.pop((os.path.abspath(fmu_path), mode), None)
    if inst is not None:
        inst.free()


# minimum-jerk profiles s(k h) by duration (a point's movement is L0 + sign A LMopt s)
_PROFILES = {}


def movement(p):
    """Total length samples and per-step secant rates for grid point p (a dict)."""
    T = p["duration"]
    lm0 = (1.1 if p["direction"] == "shortening" else 0.9) * model.LMOPT
    sign = -1.0 if p["direction"] == "shortening" else 1.0
    L0 = model.start_length(lm0, p["activation"], p["lts_ratio"] * model.LMOPT, p["eps0"])
    h = T / STEPS
    s = _PROFILES.get(T)
    if s is None:  # the same Python floats as before, computed once per duration
        s = _PROFILES[T] = np.array([model.min_jerk(k * h, T)[0] for k in range(STEPS + 1)])
    L = L0 + sign * AMPLITUDE * model.LMOPT * s
    rates = np.diff(L) / h
    return L, rates, h


def modified_r2(ref, other):
    """As tools/cosim/src/experiments/biceps_curl.rs `modified_r2` (thesis 4.4.1)."""
    e = ref - ref.mean()
    r = other - other.mean()
    ss_tot = float(np.sum(e * e))
    if ss_tot == 0.0:
        return math.nan
    return 1.0 - float(np.sum((e - r) ** 2)) / ss_tot


def work(x, y):
    """|trapz(x, y)|: muscle work |integral FM dLM| (thesis 4.4.2)."""
    return abs(float(np.sum(np.diff(x) * (y[1:] + y[:-1]) / 2.0)))


def compare(e, r, f0):
    """Measures of a rigid run r against the elastic run e (arrays of OUTPUTS)."""
    ft, lm, fm = 0, 1, 5
    we, wr = work(e[:, lm], e[:, fm]), work(r[:, lm], r[:, fm])
    return dict(
        r2_lm=modified_r2(e[:, lm], r[:, lm]),
        r2_fm=modified_r2(e[:, fm], r[:, fm]),
        work_e=we,
        work_r=wr,
        work_diff_pct=100.0 * (wr - we) / we if we > 0 else math.nan,
        peak_ft_diff_pct_f0=100.0 * (r[:, ft].max() - e[:, ft].max()) / f0,
        max_ft_err_pct_f0=100.0 * np.abs(r[:, ft] - e[:, ft]).max() / f0,
        max_fm_err_pct_f0=100.0 * np.abs(r[:, fm] - e[:, fm]).max() / f0,
    )


def tendon_share(e, rates):
    """Tendon-speed share dLT/dt / dL/dt of the elastic run where |dL/dt| > 1 % of its
    maximum (as the biceps curl computes it): mean and max; and the path share
    sum |dLT/dt| / sum |dL/dt| (the fraction of the length change the tendon takes)."""
    vl = np.concatenate([[rates[0]], rates])  # the rate in force at each sample
    vt = e[:, 4]
    mask = np.abs(vl) > 0.01 * np.abs(vl).max()
    share = vt[mask] / vl[mask]
    path = float(np.sum(np.abs(vt[1:])) / np.sum(np.abs(vl[1:])))
    return float(share.mean()), float(share.max()), path


def prepare(p):
    """The row of grid point p with its movement's flags, and the movement (L, rates, h);
    the movement is None (and the row an error) where the laws cannot place the point."""
    law = int(p.get("force_velocity_law", 1))
    row = dict(p)
    row.update(status="ok", error="")
    try:
        L, rates, h = movement(p)
        row["peak_rate_lmopt_s"] = float(np.abs(rates).max() / model.LMOPT)
        # law 1 only: its rigid force has the pole at beta, continued linearly beyond 0.9 beta
        row["rigid_regularised"] = bool(law == 1 and p["direction"] == "lengthening"
                                        and np.abs(rates).max() > 0.9 * model.BETA)
    except Exception as exc:  # a grid point the laws cannot place
        row.update(status="error", error=f"movement: {exc!r}")
        return row, None
    return row, (L, rates, h)


def finish(row, runs, rates):
    """Fill row with the measures of the runs that succeeded ({mode: outputs})."""
    e = runs.get("elastic")
    if e is not None:
        row["share_mean"], row["share_max"], row["share_path"] = tendon_share(e, rates)
        row["lm0"] = float(e[0, 1])
        row["ft0_f0"] = float(e[0, 0] / model.F0)
        ft_min = min(float(r[:, 0].min()) for r in runs.values())
        row["slack"] = bool(ft_min < SLACK * model.F0)
        row["lt_stretch_lmopt"] = float((e[:, 2].max() - e[:, 2].min()) / model.LMOPT)
        for mode in ("rigidLTs", "rigidLoaded"):
            if mode in runs:
                for k, v in compare(e, runs[mode], model.F0).items():
                    row[f"{mode}_{k}"] = float(v)
    return row


def simulate_point(fmu_path, p):
    """All three runs of grid point p, one simulation of the HillMuscle FMU each (the
    single engine); always returns a row (errors recorded)."""
    t0 = time.perf_counter()
    law = int(p.get("force_velocity_law", 1))
    row, mv = prepare(p)
    row["engine"] = "single"
    if mv is None:
        row["sim_seconds"] = time.perf_counter() - t0
        return row
    L, rates, h = mv
    lts = p["lts_ratio"] * model.LMOPT
    runs = {}
    for mode in MODES:
        try:
            runs[mode] = instance(fmu_path, mode).run(mode, lts, p["eps0"], p["activation"],
                                                      L, rates, h, law)
            if not np.all(np.isfinite(runs[mode])):
                raise RuntimeError("non-finite output")
        except Exception as exc:
            drop(fmu_path, mode)
            row["status"] = "error"
            row["error"] += f"{mode}: {exc}; "
    finish(row, runs, rates)
    row["sim_seconds"] = time.perf_counter() - t0
    return row
