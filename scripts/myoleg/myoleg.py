#!/usr/bin/env python3
"""MyoLeg (MuJoCo, myo_sim) closed loop with the HillMuscle muscle-set FMU.

Subcommands (run by scripts/myoleg.sh, see docs/myoleg.md):
  table  OUT.toml        derive the HillMuscle table from MyoLeg's MJCF muscle parameters
  run    FMU OUTDIR      native / FMU-rigid / FMU-elastic runs, step halving, CSV, PNG, report
  errors FMU             show the refusals (muscle name mismatch, length out of range)
"""
from __future__ import annotations

import argparse
import csv
import os
import sys
import time
import warnings
from pathlib import Path

import numpy as np

warnings.simplefilter("ignore")  # myo_sim's "empty prefix" attach warning

import mujoco  # noqa: E402
import myo_sim  # noqa: E402

MODEL = "myolegs"
EPS0 = 0.049          # tendon strain at F0 (OpenSim's Millard/DeGroote default); MuJoCo has none
LTS_MIN = 0.01        # [m] floor for a non-positive derived tendon slack length (glmax3)
JOINTS = ["hip_flexion_r", "hip_adduction_r", "knee_angle_r", "ankle_angle_r",
          "hip_flexion_l", "knee_angle_l", "ankle_angle_l"]
PLOT_MUSCLES = ["iliacus_r", "glmax2_r", "recfem_r", "vaslat_r", "bflh_r",
                "gasmed_r", "soleus_r", "tibant_r"]


class MyoLegError(Exception):
    """A refusal with a message that names the offending muscle or value."""


# --------------------------------------------------------------------------- MuJoCo curves
def mj_fl(L, lmin, lmax):
    """MuJoCo's active force-length curve (engine_util_misc.c, mju_muscleGainLength)."""
    L = np.asarray(L, float)
    a = 0.5 * (lmin + 1.0)
    b = 0.5 * (1.0 + lmax)
    out = np.zeros_like(L)
    x1 = (L - lmin) / max(1e-10, a - lmin)
    x2 = (1.0 - L) / max(1e-10, 1.0 - a)
    x3 = (L - 1.0) / max(1e-10, b - 1.0)
    x4 = (lmax - L) / max(1e-10, lmax - b)
    out = np.where((L >= lmin) & (L <= a), 0.5 * x1 * x1, out)
    out = np.where((L > a) & (L <= 1.0), 1 - 0.5 * x2 * x2, out)
    out = np.where((L > 1.0) & (L <= b), 1 - 0.5 * x3 * x3, out)
    out = np.where((L > b) & (L <= lmax), 0.5 * x4 * x4, out)
    return out


def mj_fv(V, fvmax):
    """MuJoCo's force-velocity curve, V in L0*vmax per second (mju_muscleGainVelocity)."""
    V = np.asarray(V, float)
    y = fvmax - 1.0
    return np.where(V <= -1, 0.0, np.where(V <= 0, (V + 1) ** 2,
                    np.where(V <= y, fvmax - (y - V) ** 2 / max(1e-10, y), fvmax)))


def mj_fp(L, lmax, fpmax):
    """MuJoCo's passive curve (mju_musclePassive)."""
    L = np.asarray(L, float)
    b = 0.5 * (1 + lmax)
    x = (L - 1) / max(1e-10, b - 1)
    return np.where(L <= 1, 0.0, np.where(L <= b, fpmax * 0.5 * x * x, fpmax * (0.5 + (L - b) / max(1e-10, b - 1))))


def hill_rigid_norm(fla, u, k):
    """Law 1 (the thesis' 3.38) rigid-mode active force / F0 at u = v/vmax (docs/model.md,
    exact for u <= 0.9 k): the viscous part F0/vmax does not scale with activation."""
    return np.maximum(0.0, (fla + u) / (1.0 - u / k))


def law2_shape(u, k, fecc, se):
    """Law 2's force-velocity factor g(u) (docs/force-velocity.md, FV-1/FV-2: Thelen 2003
    Eqs. 6-7 in the thesis' algebraic form): Hill's hyperbola k(1 + u)/(k - u) for u <= 0,
    (be + fecc u)/(be + u) with be = k (fecc - 1)/(se (1 + k)) for u > 0. The active force
    is fL a g(u), so it scales with activation as MuJoCo's fL a FV(u) does."""
    u = np.asarray(u, float)
    be = k * (fecc - 1.0) / (se * (1.0 + k))
    short = k * (1.0 + np.minimum(u, 0.0)) / (k - np.minimum(u, 0.0))
    up = np.maximum(u, 0.0)
    return np.where(u <= 0.0, short, (be + fecc * up) / (be + up))


def fit_k(fvmax):
    """Law 1: the Hill curvature k that best matches MuJoCo's FV (times activation) for |u|
    small (u in [-0.6, 0.15], fL a in {0.1 ... 1}); (k, RMS / F0)."""
    u = np.linspace(-0.6, 0.15, 151)
    fla = np.array([0.1, 0.25, 0.5, 0.75, 1.0])[:, None]
    target = fla * mj_fv(u, fvmax)[None, :]
    ks = np.linspace(0.1, 3.0, 581)
    err = [np.sqrt(np.mean((hill_rigid_norm(fla, u[None, :], k) - target) ** 2)) for k in ks]
    i = int(np.argmin(err))
    return float(ks[i]), float(err[i])


def fit_law2(fvmax):
    """Law 2 with eccentricForceMax = MuJoCo's fvmax (carried) and no fibre damping: k and
    the eccentric shape factor Se fitted to MuJoCo's FV over its whole range, u in
    [-1, fvmax - 1] (both scale with activation, so one fit holds for every fL a);
    (k, Se, RMS / (F0 fL a))."""
    u = np.linspace(-1.0, fvmax - 1.0, 281)
    target = mj_fv(u, fvmax)
    best = (np.inf, 0.0, 0.0)
    for k in np.linspace(0.05, 3.0, 591):
        for se in np.geomspace(0.05, 20.0, 121):
            e = float(np.sqrt(np.mean((law2_shape(u, k, fvmax, se) - target) ** 2)))
            if e < best[0]:
                best = (e, float(k), float(se))
    return best[1], best[2], best[0]


def fit_gauss(r0, r1, lmin, lmax):
    """(mu, sigma) in L0 units of the Gaussian fitted to MuJoCo's FL over the operating range."""
    L = np.linspace(r0, r1, 201)
    t = mj_fl(L, lmin, lmax)
    best = (1e9, 1.0, 0.3)
    for mu in np.linspace(0.8, 2.0, 121):
        for s in np.linspace(0.1, 1.5, 141):
            e = np.sqrt(np.mean((np.exp(-(L - mu) ** 2 / (2 * s * s)) - t) ** 2))
            if e < best[0]:
                best = (e, mu, s)
    return best[1], best[2], best[0]


def fit_passive(r1, lmax, fpmax):
    """Holzapfel (c = 2 C1/(LMopt F0), C2) fitted to MuJoCo's FP over lambda in [1, max(r1, 1.2)]."""
    lam = np.linspace(1.0, max(r1, 1.2), 101)
    t = mj_fp(lam, lmax, fpmax)
    best = (1e9, 0.0, 0.0)
    for c2 in np.linspace(0.0, 5.0, 101):
        g = lam * (lam ** 2 - 1) * np.exp(c2 * (lam ** 2 - 1) ** 2)
        c = max(0.0, float(g @ t) / float(g @ g))
        e = np.sqrt(np.mean((c * g - t) ** 2))
        if e < best[0]:
            best = (e, c, c2)
    return best[1], best[2], best[0]


# --------------------------------------------------------------------------- model building
def load_native():
    spec = myo_sim.load_spec(MODEL)
    spec.delete(spec.joint("root"))  # pelvis (the whole "Full Body") welded to the world
    return spec


def compile_model(spec, dt):
    m = spec.compile()
    m.opt.timestep = dt
    m.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_CONTACT)  # legs swing in the air
    return m


def muscle_ids(m):
    return [i for i in range(m.nu) if m.actuator_dyntype[i] == mujoco.mjtDyn.mjDYN_MUSCLE]


def to_force_actuators(spec, names):
    """Replace the named muscle actuators by plain force actuators: force = ctrl (gain 1, no bias)."""
    for n in names:
        a = spec.actuator(n)
        a.dyntype = mujoco.mjtDyn.mjDYN_NONE
        a.gaintype = mujoco.mjtGain.mjGAIN_FIXED
        a.biastype = mujoco.mjtBias.mjBIAS_NONE
        g = np.zeros(len(a.gainprm)); g[0] = 1.0
        a.gainprm = g
        a.biasprm = np.zeros(len(a.biasprm))
        a.dynprm = np.zeros(len(a.dynprm))
        a.ctrllimited = mujoco.mjtLimited.mjLIMITED_FALSE
        a.forcelimited = mujoco.mjtLimited.mjLIMITED_FALSE
    return spec


def mapping(m, law=2):
    """Per-muscle HillMuscle parameters from MuJoCo's compiled muscle actuators, for
    forceVelocityLaw `law` (2: eccentricSaturating, the default; 1: the thesis')."""
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)  # actuator_length at the model's reference pose (qpos0)
    rows = []
    kcache = {}
    for i in muscle_ids(m):
        r0, r1, force, scale, lmin, lmax, vmax, fpmax, fvmax = m.actuator_gainprm[i, :9]
        lr0, lr1 = m.actuator_lengthrange[i]
        F0 = force if force > 0 else scale / max(1e-10, m.actuator_acc0[i])
        L0 = (lr1 - lr0) / (r1 - r0)
        LTs = lr0 - r0 * L0
        offset = max(0.0, LTS_MIN - LTs)  # FMU totalLength = actuator_length + offset
        if fvmax not in kcache:
            kcache[fvmax] = fit_law2(fvmax) if law == 2 else fit_k(fvmax) + (0.0,)
            if law == 1:
                kcache[fvmax] = (kcache[fvmax][0], 0.0, kcache[fvmax][1])
        k, se, kerr = kcache[fvmax]
        Lq0 = r0 + (d.actuator_length[i] - lr0) / L0
        fit_lo, fit_hi = max(lmin, 0.1), max(r1, Lq0, 1.2)
        mu, sig, flerr = fit_gauss(fit_lo, fit_hi, lmin, lmax)
        c, c2, fperr = fit_passive(r1, lmax, fpmax)
        tau_act, tau_deact = m.actuator_dynprm[i, :2]
        rows.append(dict(
            name=m.actuator(i).name, F0=F0, L0=L0, LTs=LTs + offset, LTs_mj=LTs, offset=offset,
            eps0=EPS0, vmax=vmax * L0, k=k, law=law, fecc=fvmax, se=se, mu=mu * L0, sigma=sig * L0, C1=c * L0 * F0 / 2, C2=c2,
            tau_act=tau_act, tau_deact=tau_deact, lr0=lr0, lr1=lr1,
            lo=LTs + 0.1 * L0 + offset, hi=LTs + lmax * L0 + offset,
            r0=r0, r1=r1, lmin=lmin, lmax=lmax, fpmax=fpmax, fvmax=fvmax,
            fit_lo=fit_lo, fit_hi=fit_hi, fl_rms=flerr, fp_rms=fperr, fv_rms=kerr))
    return rows


def write_table(rows, path):
    keys = [("maxIsometricForce", "F0"), ("optimalMuscleLength", "L0"), ("tendonSlackLength", "LTs"),
            ("tendonStrainAtMaxForce", "eps0"), ("maxContractionVelocity", "vmax"), ("hillCurvature", "k"),
            ("forceLengthCenter", "mu"), ("forceLengthWidth", "sigma"), ("passiveC1", "C1"),
            ("passiveC2", "C2"), ("activationTimeConstant", "tau_act"),
            ("deactivationTimeConstant", "tau_deact")]
    with open(path, "w") as f:
        f.write('# HillMuscle muscle table derived from MuJoCo MyoLeg (myo_sim %s, mujoco %s)\n'
                '# by scripts/myoleg/myoleg.py; mapping: docs/myoleg.md\nname = "MyoLeg"\n'
                % (myo_sim.__version__, mujoco.__version__))
        for r in rows:
            f.write('\n[[muscle]]\nname = "%s"\n' % r["name"])
            for key, field in keys:
                f.write("%s = %r\n" % (key, float(r[field])))
            f.write("tendonShapeFactor = 3.0\n")
            f.write("forceVelocityLaw = %d\n" % r["law"])
            if r["law"] == 2:
                # MuJoCo's fvmax carried, Se fitted, no damper (MuJoCo's muscle has none)
                f.write("eccentricForceMax = %r\neccentricShapeFactor = %r\nfiberDamping = 0.0\n"
                        % (float(r["fecc"]), float(r["se"])))


def write_mapping_csv(rows, path):
    cols = ["name", "F0", "L0", "LTs_mj", "LTs", "offset", "vmax", "law", "k", "fecc", "se", "mu", "sigma", "C1", "C2",
            "r0", "r1", "lmin", "lmax", "fpmax", "fvmax", "lr0", "lr1", "lo", "hi", "fit_lo", "fit_hi",
            "fl_rms", "fp_rms", "fv_rms"]
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(cols)
        for r in rows:
            w.writerow([r["name"]] + ["%.6g" % r[c] for c in cols[1:]])


# --------------------------------------------------------------------------- excitation
GROUPS = [  # (name prefixes, centre of the burst in the gait cycle, width, amplitude)
    (("glmax", "bflh", "semimem", "semiten", "addmag"), 0.05, 0.35, 0.25),   # hip extensors
    (("vasint", "vaslat", "vasmed"), 0.95, 0.30, 0.25),                      # knee extensors
    (("soleus", "gaslat", "gasmed", "perbrev", "perlong", "tibpost", "fdl", "fhl"), 0.40, 0.30, 0.30),
    (("iliacus", "psoas", "recfem", "sart", "tfl", "addlong", "addbrev"), 0.65, 0.30, 0.30),  # hip flexors
    (("bfsh", "grac"), 0.70, 0.25, 0.30),                                    # knee flexors
    (("tibant", "edl", "ehl"), 0.75, 0.45, 0.30),                            # dorsiflexors
    (("glmed", "glmin", "piri"), 0.20, 0.40, 0.10),                          # abductors
]
AMP_SCALE = 0.5
PERIOD = 4.0
T_SETTLE = 1.0  # [s] constant BASE excitation first: the legs settle to a static posture
BASE = 0.05


def excitation_params(names):
    c = np.zeros(len(names)); w = np.ones(len(names)); amp = np.zeros(len(names))
    for j, n in enumerate(names):
        for pre, cc, ww, aa in GROUPS:
            if n.startswith(pre):
                c[j], w[j], amp[j] = cc + (0.5 if n.endswith("_l") else 0.0), ww, AMP_SCALE * aa
                break
    return c, w, amp


def excitation(t, c, w, amp):
    """BASE until T_SETTLE, then per group a raised-cosine burst of width w (cycle fraction)
    centred at c in each cycle of PERIOD (left leg half a cycle later)."""
    if t < T_SETTLE:
        return np.full(len(c), BASE)
    ph = ((t - T_SETTLE) / PERIOD - c + 0.5) % 1.0 - 0.5
    bump = np.where(np.abs(ph) < w / 2, 0.5 * (1 + np.cos(2 * np.pi * ph / w)), 0.0)
    return BASE + amp * bump


# --------------------------------------------------------------------------- FMU
class MuscleSetFMU:
    """The muscle-set FMU through fmpy's low-level FMU2Slave/FMU3Slave."""

    def __init__(self, fmu_path, names, rows, tendon_model, fmi="2", tol=1e-6):
        from fmpy import extract, read_model_description
        md = read_model_description(fmu_path)
        vr = {v.name: v.valueReference for v in md.modelVariables}
        fmu_muscles = sorted({n.rsplit(".", 1)[0] for n in vr if n.endswith(".totalLength")})
        missing = [n for n in names if n + ".totalLength" not in vr]
        extra = [n for n in fmu_muscles if n not in set(names)]
        if missing or extra:
            raise MyoLegError(
                "muscle name mismatch between the MuJoCo model and %s: in MuJoCo but not in the FMU: %s; "
                "in the FMU but not in MuJoCo: %s" % (fmu_path, missing or "none", extra or "none"))
        self.names = names
        self.lo = np.array([r["lo"] for r in rows]); self.hi = np.array([r["hi"] for r in rows])
        self.offset = np.array([r["offset"] for r in rows])
        ins = []
        for n in names:
            ins += [vr[n + ".totalLength"], vr[n + ".totalLengthRate"], vr[n + ".excitation"]]
        self.vr_in = ins
        self.vr_ft = [vr[n + ".tendonForce"] for n in names]
        self.vr_lt = [vr[n + ".tendonLength"] for n in names]
        self.vr_act = [vr[n + ".muscleActivation"] for n in names]
        unzip = extract(fmu_path)
        if fmi == "3":
            from fmpy.fmi3 import FMU3Slave
            self.f = FMU3Slave(guid=md.guid, unzipDirectory=unzip,
                               modelIdentifier=md.coSimulation.modelIdentifier, instanceName="myoleg")
            self.f.instantiate()
            self.f.enterInitializationMode(tolerance=tol, startTime=0.0)
            self._set, self._get = self.f.setFloat64, self.f.getFloat64
            self._seti = lambda v, x: self.f.setInt64(v, x)  # FMI 3 enumerations are Int64
        else:
            from fmpy.fmi2 import FMU2Slave
            self.f = FMU2Slave(guid=md.guid, unzipDirectory=unzip,
                               modelIdentifier=md.coSimulation.modelIdentifier, instanceName="myoleg")
            self.f.instantiate()
            self.f.setupExperiment(tolerance=tol, startTime=0.0)
            self.f.enterInitializationMode()
            self._set, self._get = self.f.setReal, self.f.getReal
            self._seti = lambda v, x: self.f.setInteger(v, x)
        self.fmi = fmi
        self._seti([vr[n + ".tendonModel"] for n in names], [tendon_model] * len(names))
        self._seti([vr[n + ".activationDynamics"] for n in names], [2] * len(names))
        self._set([vr["relativeTolerance"]], [tol])
        self.t = 0.0

    def check(self, L, t):
        bad = np.nonzero((L < self.lo) | (L > self.hi))[0]
        if len(bad):
            j = bad[0]
            raise MyoLegError(
                "muscle %s: totalLength %.5f m at t = %.4f s is outside the FMU's range [%.5f, %.5f] m "
                "(where MuJoCo's force-length curve is defined, LTs + [0.1, lmax] LMopt; "
                "%d muscle(s) out of range)" % (self.names[j], L[j], t, self.lo[j], self.hi[j], len(bad)))

    def set_inputs(self, length, rate, u, t):
        L = length + self.offset
        self.check(L, t)
        x = np.empty(3 * len(L)); x[0::3] = L; x[1::3] = rate; x[2::3] = u
        self._set(self.vr_in, x.tolist())

    def exit_init(self):
        self.f.exitInitializationMode()

    def forces(self):
        return np.array(self._get(self.vr_ft))

    def activation(self):
        return np.array(self._get(self.vr_act))

    def tendon_length(self):
        return np.array(self._get(self.vr_lt)) - self.offset

    def step(self, h):
        if self.fmi == "3":
            self.f.doStep(self.t, h)
        else:
            self.f.doStep(self.t, h)
        self.t += h

    def close(self):
        self.f.terminate()
        self.f.freeInstance()


# --------------------------------------------------------------------------- simulation
def simulate(variant, fmu_path, rows, T, dt, H=None, fmi="2", length_hook=None, replay=None, static=False):
    """variant: 'native', 'rigid' or 'elastic'.  H: communication step (multiple of dt).

    Coupling (explicit, no lag in the feed-through): at each communication point t_k MuJoCo's
    mj_step1 gives L_k, Ldot_k; they are set into the FMU, FT(t_k) is read at once (direct
    feed-through), ctrl = -FT(t_k) is held over [t_k, t_k + H]; mj_step2 integrates MuJoCo, then
    doStep integrates the FMU's state (LM, a) over the same interval with L extrapolated with the
    velocity, L(t) = L_k + Ldot_k (t - t_k).  replay: a native run whose L, Ldot drive the FMU
    instead of this model's (open loop, MuJoCo still stepped but its forces unused); static: with
    the rate set to 0 (only force-length, passive and activation compared).
    """
    H = dt if H is None else H
    n_sub = int(round(H / dt))
    assert abs(n_sub * dt - H) < 1e-12
    spec = load_native()
    names = [r["name"] for r in rows]
    if variant != "native":
        to_force_actuators(spec, names)
    m = compile_model(spec, dt)
    d = mujoco.MjData(m)
    ids = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, n) for n in names]
    if min(ids) < 0:
        raise MyoLegError("muscle(s) not in the MuJoCo model: %s" % [n for n, i in zip(names, ids) if i < 0])
    ids = np.array(ids)
    jq = [m.jnt_qposadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, j)] for j in JOINTS]
    c, w, amp = excitation_params(names)
    vmax = np.array([r["vmax"] for r in rows])
    nsteps = int(round(T / dt))
    nrec = nsteps + 1
    rec_t = np.zeros(nrec); rec_q = np.zeros((nrec, len(JOINTS)))
    rec_f = np.zeros((nrec, len(names))); rec_a = np.zeros((nrec, len(names)))
    rec_L = np.zeros((nrec, len(names))); rec_v = np.zeros((nrec, len(names))); rec_lt = np.zeros((nrec, len(names)))
    fmu = None
    if variant == "native":
        d.act[m.actuator_actadr[ids]] = excitation(0.0, c, w, amp)  # start at steady activation
    mujoco.mj_forward(m, d)
    if variant != "native":
        fmu = MuscleSetFMU(fmu_path, names, rows, 1 if variant == "elastic" else 2, fmi=fmi)
        u0 = excitation(0.0, c, w, amp)
        fmu.set_inputs(d.actuator_length[ids], d.actuator_velocity[ids], u0, 0.0)
        fmu.exit_init()
    ctrl = np.zeros(m.nu)
    force = np.zeros(len(names))
    wall0 = time.perf_counter()
    for k in range(nsteps + 1):
        t = k * dt
        mujoco.mj_step1(m, d)  # positions/velocities at t: actuator_length, actuator_velocity
        Lk = d.actuator_length[ids].copy()
        if length_hook is not None:
            Lk = length_hook(t, Lk)
        u = excitation(t, c, w, amp)
        if fmu is not None and k % n_sub == 0:
            # communication point t_k: inputs at t_k, force by direct feed-through at t_k
            vk = d.actuator_velocity[ids].copy()
            if replay is not None:
                Lk, vk = replay["L"][k], replay["v"][k] * (0.0 if static else 1.0)
            fmu.set_inputs(Lk, vk, u, t)
            force = fmu.forces()
            ctrl[ids] = -force  # MuJoCo: positive actuator force lengthens; a muscle pulls
            act = fmu.activation()
        if variant == "native":
            d.ctrl[ids] = u
        else:
            d.ctrl[:] = ctrl
        if variant == "native":
            rec_a[k] = d.act[m.actuator_actadr[ids]]  # act at t_k, used by the force of this step
        rec_t[k] = t; rec_q[k] = d.qpos[jq]; rec_L[k] = Lk; rec_v[k] = d.actuator_velocity[ids]
        if k == nsteps:
            mujoco.mj_step2(m, d)
            break
        mujoco.mj_step2(m, d)  # actuation from ctrl, integrate to t + dt
        if d.warning[mujoco.mjtWarning.mjWARN_BADQACC].number:
            raise MyoLegError("%s run (dt = %g ms, H = %g ms): MuJoCo became unstable at "
                              "t = %.4f s (bad qacc)" % (variant, 1e3 * dt, 1e3 * H, t))
        if variant == "native":
            rec_f[k] = -d.actuator_force[ids]
        else:
            rec_f[k] = force; rec_a[k] = act
            if k % n_sub == 0:
                fmu.step(H)  # integrates LM, a over [t_k, t_k + H] with L(t) = L_k + Ldot_k (t - t_k)
    wall = time.perf_counter() - wall0
    rec_f[-1] = rec_f[-2]
    if variant != "native":
        rec_a[-1] = rec_a[-2]
    if fmu is not None:
        fmu.close()
    if not np.all(np.isfinite(rec_q)):
        raise MyoLegError("%s run: non-finite joint angles" % variant)
    return dict(t=rec_t, q=np.degrees(rec_q), f=rec_f, a=rec_a, L=rec_L, v=rec_v, wall=wall, T=T,
                rtf=T / wall, names=names, variant=variant, dt=dt, H=H)


def write_run_csv(res, path, every=1):
    with open(path, "w", newline="") as f:
        wr = csv.writer(f)
        wr.writerow(["time"] + ["%s [deg]" % j for j in JOINTS] +
                    ["%s.tendonForce" % n for n in res["names"]] + ["%s.totalLength" % n for n in res["names"]])
        for k in range(0, len(res["t"]), every):
            wr.writerow(["%.4f" % res["t"][k]] + ["%.5g" % x for x in res["q"][k]] +
                        ["%.5g" % x for x in res["f"][k]] + ["%.6g" % x for x in res["L"][k]])


def native_static_force(run, rows):
    """MuJoCo's muscle force at the run's lengths and activations with the velocity set to 0."""
    out = np.zeros_like(run["f"])
    for j, r in enumerate(rows):
        L = r["r0"] + (run["L"][:, j] - r["lr0"]) / r["L0"]
        out[:, j] = r["F0"] * (mj_fl(L, r["lmin"], r["lmax"]) * run["a"][:, j] + mj_fp(L, r["lmax"], r["fpmax"]))
    return out


def check_curves(m, rows):
    """My MuJoCo curve implementation against mujoco.mju_muscleGain/Bias (max abs difference, N)."""
    err = 0.0
    for j, i in enumerate(muscle_ids(m)):
        r = rows[j]
        for L in np.linspace(r["lr0"] - 0.2 * (r["lr1"] - r["lr0"]), r["lr1"] + 0.2 * (r["lr1"] - r["lr0"]), 7):
            for v in (-0.5, -0.1, 0.0, 0.1, 0.5):
                V = v * r["L0"] * m.actuator_gainprm[i, 6]
                g = mujoco.mju_muscleGain(L, V, m.actuator_lengthrange[i], m.actuator_acc0[i], m.actuator_gainprm[i, :9])
                b = mujoco.mju_muscleBias(L, m.actuator_lengthrange[i], m.actuator_acc0[i], m.actuator_biasprm[i, :9])
                Ln = r["r0"] + (L - r["lr0"]) / r["L0"]
                mine_g = -r["F0"] * mj_fl(Ln, r["lmin"], r["lmax"]) * mj_fv(v, r["fvmax"])
                mine_b = -r["F0"] * mj_fp(Ln, r["lmax"], r["fpmax"])
                err = max(err, abs(g - mine_g), abs(b - mine_b))
    return err


def diff_stats(a, b, rows, fa=None):
    """Joint-angle and force differences of run b against run a (same time grid)."""
    dq = b["q"] - a["q"]
    fa = a["f"] if fa is None else fa
    df = b["f"] - fa
    F0 = np.array([r["F0"] for r in rows])
    out = dict(
        q_max=np.abs(dq).max(axis=0), q_rms=np.sqrt((dq ** 2).mean(axis=0)),
        q_range=a["q"].max(axis=0) - a["q"].min(axis=0),
        f_rms=np.sqrt((df ** 2).mean(axis=0)), f_max=np.abs(df).max(axis=0),
        f_peak=np.abs(fa).max(axis=0), F0=F0)
    peak = np.maximum(out["f_peak"], 1e-9)
    out["f_rms_pct_peak"] = 100 * out["f_rms"] / peak
    out["f_rms_pct_F0"] = 100 * out["f_rms"] / F0
    # sum of all muscle forces (a global figure)
    out["sum_f_rms_pct"] = 100 * np.sqrt(((df.sum(1)) ** 2).mean()) / np.sqrt((fa.sum(1) ** 2).mean())
    return out


# --------------------------------------------------------------------------- plots
def plots(runs, halving, outdir, rep=None, fstat=None, rep0=None):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    sty = {"native": ("k", "-", "MuJoCo native muscle (rigid tendon)"),
           "rigid": ("tab:blue", "--", "FMU, tendonModel = 2 (rigid)"),
           "elastic": ("tab:red", "-", "FMU, tendonModel = 1 (elastic)")}
    fig, axs = plt.subplots(len(JOINTS), 1, figsize=(9, 2.0 * len(JOINTS)), sharex=True)
    for ax, j in zip(axs, range(len(JOINTS))):
        for v, r in runs.items():
            col, ls, lab = sty[v]
            ax.plot(r["t"], r["q"][:, j], color=col, ls=ls, lw=1.2, label=lab)
        ax.set_ylabel(JOINTS[j] + "\n[deg]", fontsize=8)
        ax.grid(alpha=0.3)
    axs[0].legend(fontsize=7, loc="upper right")
    axs[-1].set_xlabel("time [s]")
    fig.suptitle("MyoLeg, pelvis fixed, gait-like excitation: joint angles")
    fig.tight_layout(); fig.savefig(outdir / "joint_angles.png", dpi=110); plt.close(fig)

    names = runs["native"]["names"]

    def muscle_forces(title, filename, draw):
        """A panel per muscle of PLOT_MUSCLES; draw(ax, j) plots muscle j's forces."""
        fig, axs = plt.subplots(4, 2, figsize=(11, 9), sharex=True)
        for ax, n in zip(axs.flat, PLOT_MUSCLES):
            draw(ax, names.index(n))
            ax.set_title(n, fontsize=9); ax.grid(alpha=0.3); ax.set_ylabel("force [N]", fontsize=8)
        axs[0, 0].legend(fontsize=7)
        for ax in axs[-1]:
            ax.set_xlabel("time [s]")
        fig.suptitle(title)
        fig.tight_layout(); fig.savefig(outdir / filename, dpi=110); plt.close(fig)

    def closed_loop(ax, j):
        for v, r in runs.items():
            col, ls, lab = sty[v]
            ax.plot(r["t"], r["f"][:, j], color=col, ls=ls, lw=1.1, label=lab)
    muscle_forces("Muscle (tendon) forces, closed loop", "forces.png", closed_loop)

    if rep is not None:
        nat = runs["native"]

        def open_loop(ax, j):
            ax.plot(nat["t"], nat["f"][:, j], "k-", lw=1.2, label="MuJoCo native")
            ax.plot(rep["t"], rep["f"][:, j], "--", color="tab:blue", lw=1.1, label="FMU rigid, same kinematics")
            ax.plot(nat["t"], fstat[:, j], "-", color="0.6", lw=0.9, label="MuJoCo native, rate 0")
            ax.plot(rep0["t"], rep0["f"][:, j], ":", color="tab:green", lw=1.3, label="FMU rigid, rate 0")
        muscle_forces("Open loop: FMU (rigid) driven by the native run's lengths and rates",
                      "open_loop_forces.png", open_loop)

    if halving:
        fig, axs = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
        ref = halving[-1]
        for r in halving[:-1]:
            dq = r["q"] - ref["q"]
            axs[0].plot(r["t"], np.abs(dq).max(axis=1), label="H = %g ms vs %g ms" % (1e3 * r["H"], 1e3 * ref["H"]))
            df = r["f"] - ref["f"]
            axs[1].plot(r["t"], np.abs(df).max(axis=1), label="H = %g ms vs %g ms" % (1e3 * r["H"], 1e3 * ref["H"]))
        axs[0].set_ylabel("max |joint angle diff| [deg]"); axs[1].set_ylabel("max |force diff| [N]")
        axs[0].set_yscale("log"); axs[1].set_yscale("log")
        for ax in axs:
            ax.grid(alpha=0.3); ax.legend(fontsize=8)
        axs[1].set_xlabel("time [s]")
        fig.suptitle("Communication-step error, elastic FMU (MuJoCo dt = %g ms)" % (1e3 * ref["dt"]))
        fig.tight_layout(); fig.savefig(outdir / "step_halving.png", dpi=110); plt.close(fig)


# --------------------------------------------------------------------------- commands
def cmd_table(args):
    m = compile_model(load_native(), 0.002)
    rows = mapping(m, 1 if args.force_velocity == "thesis" else 2)
    write_table(rows, args.out)
    write_mapping_csv(rows, Path(args.out).with_suffix(".mapping.csv"))
    print("myoleg: %d muscles -> %s (forceVelocityLaw %d, k = %.3f, Se = %.3f, FV fit RMS %.3f; "
          "worst FL fit RMS %.3f (%s))" % (
        len(rows), args.out, rows[0]["law"], rows[0]["k"], rows[0]["se"], rows[0]["fv_rms"],
        max(r["fl_rms"] for r in rows),
        max(rows, key=lambda r: r["fl_rms"])["name"]))
    for r in rows:
        if r["offset"] > 0:
            print("myoleg: %s: derived LTs = %.4f m <= 0; FMU gets LTs = %.3f m and totalLength + %.4f m"
                  % (r["name"], r["LTs_mj"], r["LTs"], r["offset"]))


def sign_check(rows):
    """ctrl = -FT on a force actuator gives the same joint torques as the native muscle force."""
    names = [r["name"] for r in rows]
    mn = compile_model(load_native(), 0.002); dn = mujoco.MjData(mn)
    mf = compile_model(to_force_actuators(load_native(), names), 0.002); df = mujoco.MjData(mf)
    ids = [mujoco.mj_name2id(mn, mujoco.mjtObj.mjOBJ_ACTUATOR, n) for n in names]
    dn.act[mn.actuator_actadr[ids]] = 0.5
    mujoco.mj_forward(mn, dn)
    fn = dn.actuator_force[ids].copy()
    df.ctrl[ids] = fn
    mujoco.mj_forward(mf, df)
    err = np.abs(df.qfrc_actuator - dn.qfrc_actuator).max()
    return fn.max(), err, np.abs(dn.qfrc_actuator).max()


def md_table(header, rows_):
    out = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    out += ["| " + " | ".join(r) + " |" for r in rows_]
    return out


def force_summary(st, names):
    j1 = int(np.argmax(st["f_rms_pct_peak"])); j2 = int(np.argmax(st["f_rms_pct_F0"]))
    return ["%.2f" % np.median(st["f_rms_pct_peak"]), "%.1f (%s)" % (st["f_rms_pct_peak"][j1], names[j1]),
            "%.2f" % np.median(st["f_rms_pct_F0"]), "%.2f (%s)" % (st["f_rms_pct_F0"][j2], names[j2]),
            "%.2f" % st["sum_f_rms_pct"]]


def cmd_run(args):
    out = Path(args.outdir); out.mkdir(parents=True, exist_ok=True)
    m = compile_model(load_native(), 0.002)
    rows = mapping(m)
    names = [r["name"] for r in rows]
    cerr = check_curves(m, rows)
    fmax, err, qmax = sign_check(rows)
    print("myoleg: MuJoCo curves re-implemented to %.2e N of mju_muscleGain/Bias" % cerr)
    print("myoleg: sign check: native muscle forces <= %.3g N (negative = pulling); force actuators "
          "with ctrl = those forces reproduce qfrc_actuator to %.2e N(m) (max %.3g)" % (fmax, err, qmax))
    if fmax > 0 or err > 1e-6 * max(1.0, qmax) or cerr > 1e-6:
        raise MyoLegError("sign convention or curve check failed")
    T, dt = args.duration, args.dt
    runs = {}
    for v in ("native", "rigid", "elastic"):
        runs[v] = simulate(v, args.fmu, rows, T, dt, fmi=args.fmi)
        write_run_csv(runs[v], out / ("%s.csv" % v), every=max(1, int(round(0.005 / dt))))
        print("myoleg: %-7s T = %.1f s, wall %.2f s, real-time factor %.2f" % (v, T, runs[v]["wall"], runs[v]["rtf"]))
    # open loop: the FMU (rigid) driven by the native run's lengths and rates (and with rate 0)
    rep = simulate("rigid", args.fmu, rows, T, dt, fmi=args.fmi, replay=runs["native"])
    rep0 = simulate("rigid", args.fmu, rows, T, dt, fmi=args.fmi, replay=runs["native"], static=True)
    fstat = native_static_force(runs["native"], rows)
    # sensitivity: the same pattern on a co-contracted leg (BASE 0.3, full amplitudes)
    global BASE, AMP_SCALE
    saved = BASE, AMP_SCALE
    BASE, AMP_SCALE = 0.3, 1.0
    cc = {v: simulate(v, args.fmu, rows, T, dt, fmi=args.fmi) for v in ("native", "rigid")}
    BASE, AMP_SCALE = saved
    ccs = diff_stats(cc["native"], cc["rigid"], rows)
    halving, halving_r = [], []
    if not args.no_halving:
        for H in (2 * dt, dt, dt / 2):
            halving.append(simulate("elastic", args.fmu, rows, args.halving_duration, dt / 2, H=H, fmi=args.fmi))
            halving_r.append(simulate("rigid", args.fmu, rows, args.halving_duration, dt / 2, H=H, fmi=args.fmi))
            print("myoleg: halving H = %g ms, RTF elastic %.2f, rigid %.2f" % (1e3 * H, halving[-1]["rtf"], halving_r[-1]["rtf"]))
        nat = [simulate("native", args.fmu, rows, args.halving_duration, dt_) for dt_ in (dt, dt / 2)]
    nr = diff_stats(runs["native"], runs["rigid"], rows)
    er = diff_stats(runs["rigid"], runs["elastic"], rows)
    ol = diff_stats(runs["native"], rep, rows)
    ol0 = diff_stats(runs["native"], rep0, rows, fa=fstat)
    with open(out / "muscles.csv", "w", newline="") as f:
        wr = csv.writer(f)
        wr.writerow(["muscle", "F0", "LTs_over_LMopt", "peak_native", "rms_rigid_vs_native", "rms_pct_peak_rigid_vs_native",
                     "rms_openloop_rigid_vs_native", "rms_openloop_static_rigid_vs_native",
                     "peak_rigid", "peak_elastic", "rms_elastic_vs_rigid", "rms_pct_peak_elastic_vs_rigid",
                     "max_elastic_vs_rigid"])
        for j, r in enumerate(rows):
            wr.writerow([r["name"], "%.1f" % r["F0"], "%.2f" % (r["LTs"] / r["L0"]),
                         "%.1f" % nr["f_peak"][j], "%.2f" % nr["f_rms"][j], "%.2f" % nr["f_rms_pct_peak"][j],
                         "%.2f" % ol["f_rms"][j], "%.2f" % ol0["f_rms"][j],
                         "%.1f" % er["f_peak"][j], "%.1f" % np.abs(runs["elastic"]["f"][:, j]).max(),
                         "%.2f" % er["f_rms"][j], "%.2f" % er["f_rms_pct_peak"][j], "%.2f" % er["f_max"][j]])
    with open(out / "joints.csv", "w", newline="") as f:
        wr = csv.writer(f)
        wr.writerow(["joint", "range_native_deg", "max_rigid_vs_native_deg", "rms_rigid_vs_native_deg",
                     "max_elastic_vs_rigid_deg", "rms_elastic_vs_rigid_deg"])
        for j, n in enumerate(JOINTS):
            wr.writerow([n, "%.2f" % nr["q_range"][j], "%.3f" % nr["q_max"][j], "%.3f" % nr["q_rms"][j],
                         "%.3f" % er["q_max"][j], "%.3f" % er["q_rms"][j]])
    L = ["# MyoLeg closed loop: report", "",
         "myo_sim %s, mujoco %s, %d muscles, pelvis fixed, contacts off, T = %g s (first %g s constant "
         "excitation %g), MuJoCo dt = %g ms, communication step H = dt (one doStep per MuJoCo step), FMI %s." % (
             myo_sim.__version__, mujoco.__version__, len(rows), T, T_SETTLE, BASE, 1e3 * dt, args.fmi), "",
         "MuJoCo curve re-implementation vs mju_muscleGain/Bias: %.1e N; sign check: qfrc_actuator equal to %.1e." % (cerr, err), ""]
    L += md_table(["run", "wall [s]", "real-time factor"], [[v, "%.2f" % r["wall"], "%.2f" % r["rtf"]] for v, r in runs.items()])
    L += ["", "Joint angles (closed loop):", ""]
    L += md_table(["joint", "range native [deg]", "max rigid-native", "RMS rigid-native", "max elastic-rigid", "RMS elastic-rigid"],
                  [[n, "%.1f" % nr["q_range"][j], "%.2f" % nr["q_max"][j], "%.2f" % nr["q_rms"][j],
                    "%.2f" % er["q_max"][j], "%.2f" % er["q_rms"][j]] for j, n in enumerate(JOINTS)])
    L += ["", "Co-contracted variant (excitation base 0.3, amplitudes x2), FMU rigid vs native: max joint-angle "
          "difference %s deg, RMS %s deg (joints as above); force RMS median %.1f %% of peak, sum %.1f %%." % (
              "/".join("%.1f" % x for x in ccs["q_max"]), "/".join("%.1f" % x for x in ccs["q_rms"]),
              np.median(ccs["f_rms_pct_peak"]), ccs["sum_f_rms_pct"])]
    L += ["", "Forces: RMS difference over the run per muscle, in % of that muscle's peak force in the reference "
          "run and in % of F0; 'sum' is the RMS difference of the sum of all 80 forces relative to its RMS.", ""]
    L += md_table(["comparison", "median % peak", "max % peak (muscle)", "median % F0", "max % F0 (muscle)", "sum %"],
                  [["closed loop: FMU rigid vs native"] + force_summary(nr, names),
                   ["open loop (native kinematics): FMU rigid vs native"] + force_summary(ol, names),
                   ["open loop, rate 0 (FL, FP, F0, LTs only): FMU rigid vs native"] + force_summary(ol0, names),
                   ["closed loop: FMU elastic vs FMU rigid"] + force_summary(er, names)])
    big = np.argsort(-nr["f_peak"])
    L += ["", "The 12 muscles with the largest native peak force (RMS differences in N, % of peak in brackets):", ""]
    L += md_table(["muscle", "peak native [N]", "rigid-native closed", "rigid-native open loop", "open loop rate 0",
                   "elastic-rigid closed", "LTs/LMopt"],
                  [[names[j], "%.0f" % nr["f_peak"][j], "%.1f (%.1f)" % (nr["f_rms"][j], nr["f_rms_pct_peak"][j]),
                    "%.1f (%.1f)" % (ol["f_rms"][j], ol["f_rms_pct_peak"][j]),
                    "%.1f (%.1f)" % (ol0["f_rms"][j], ol0["f_rms_pct_peak"][j]),
                    "%.1f (%.1f)" % (er["f_rms"][j], er["f_rms_pct_peak"][j]), "%.2f" % (rows[j]["LTs"] / rows[j]["L0"])]
                   for j in big[:12]])
    if halving:
        L += ["", "Step halving (T = %g s, MuJoCo dt = %g ms for all, force held between communication points):" % (
            args.halving_duration, 1e3 * dt / 2), ""]
        hr = []
        for v, hv in (("elastic", halving), ("rigid", halving_r)):
            for a, b in zip(hv[:-1], hv[1:]):
                hr.append([v, "%g vs %g" % (1e3 * a["H"], 1e3 * b["H"]), "%.4f" % np.abs(a["q"] - b["q"]).max(),
                           "%.4f" % np.sqrt(((a["q"] - b["q"]) ** 2).mean()), "%.2f" % np.abs(a["f"] - b["f"]).max(),
                           "%.3f" % np.sqrt(((a["f"] - b["f"]) ** 2).mean()), "%.2f" % a["rtf"]])
            hr.append([v, "%g" % (1e3 * hv[-1]["H"]), "", "", "", "", "%.2f" % hv[-1]["rtf"]])
        L += md_table(["variant", "H [ms]", "max joint-angle diff [deg]", "RMS joint-angle diff [deg]",
                       "max force diff [N]", "RMS force diff [N]", "RTF"], hr)
        L += ["", "MuJoCo's own time-step error for scale (native, dt %g ms vs %g ms): max joint-angle diff %.4f deg, "
              "max force diff %.2f N." % (1e3 * dt, 1e3 * dt / 2, np.abs(nat[0]["q"] - nat[1]["q"][::2]).max(),
                                         np.abs(nat[0]["f"] - nat[1]["f"][::2]).max())]
    (out / "report.md").write_text("\n".join(L) + "\n")
    print("\n".join(L))
    plots(runs, halving, out, rep, fstat, rep0)
    print("myoleg: results in %s" % out)


def cmd_errors(args):
    m = compile_model(load_native(), 0.002)
    rows = mapping(m)
    ok = True
    # 1. a muscle name mismatch: the MuJoCo side renamed
    bad = [dict(r) for r in rows]
    bad[5]["name"] = bad[5]["name"] + "_renamed"
    try:
        MuscleSetFMU(args.fmu, [r["name"] for r in bad], bad, 2).close()
        print("myoleg errors: name mismatch NOT refused"); ok = False
    except MyoLegError as e:
        print("myoleg errors: refused as expected: %s" % e)
    # 2. a length outside the FMU's range (soleus_r stretched by 0.3 m from t = 0.1 s)
    j = [r["name"] for r in rows].index("soleus_r")

    def hook(t, L):
        if t >= 0.1:
            L = L.copy(); L[j] += 0.3
        return L
    try:
        simulate("rigid", args.fmu, rows, 0.2, 0.002, length_hook=hook)
        print("myoleg errors: out-of-range length NOT refused"); ok = False
    except MyoLegError as e:
        print("myoleg errors: refused as expected: %s" % e)
    return 0 if ok else 1


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="cmd", required=True)
    a = sub.add_parser("table"); a.add_argument("out")
    a.add_argument("--force-velocity", choices=["eccentricSaturating", "thesis"], default="eccentricSaturating",
                   help="law 2 (default; k and Se fitted, fvmax carried) or the thesis' law 1 (k fitted)")
    a = sub.add_parser("run"); a.add_argument("fmu"); a.add_argument("outdir")
    a.add_argument("--duration", type=float, default=9.0); a.add_argument("--fmi", choices=["2", "3"], default="2")
    a.add_argument("--no-halving", action="store_true"); a.add_argument("--dt", type=float, default=0.0005)
    a.add_argument("--halving-duration", type=float, default=5.0)
    a = sub.add_parser("errors"); a.add_argument("fmu")
    args = p.parse_args(argv)
    for k in ("out", "fmu", "outdir"):
        if hasattr(args, k):
            setattr(args, k, str(Path(getattr(args, k)).resolve()))
    # MuJoCo writes MUJOCO_LOG.TXT (myo_sim's attach warning) into the working directory
    work = Path(__file__).resolve().parents[2] / "target" / "myoleg"
    work.mkdir(parents=True, exist_ok=True)
    os.chdir(work)
    try:
        if args.cmd == "table":
            cmd_table(args)
        elif args.cmd == "run":
            cmd_run(args)
        else:
            return cmd_errors(args)
    except MyoLegError as e:
        print("myoleg: error: %s" % e, file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
