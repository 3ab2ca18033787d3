"""The muscle-set FMU (Gait10dof18musc, OpenSim's 18-muscle gait model): each muscle
equals a single HillMuscle FMU with the same parameters, bit for bit, in both tendon
models and both activation-dynamics modes; bad input names the muscle; the state of
the set round-trips and a HillMuscle state is refused."""

from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from fmpy.fmi1 import FMICallException
from fmpy.validation import validate_fmu

import hillfmu
from conftest import FMU_DIR, VERSIONS, _require

SET = "Gait10dof18musc"
# three muscles of different shape: long-tendon plantarflexor, a knee extensor, a biarticular one
MUSCLES = ("soleus_r", "vasti_l", "rect_fem_r")
PARAMS = ("maxIsometricForce", "optimalMuscleLength", "tendonSlackLength",
          "tendonStrainAtMaxForce", "tendonShapeFactor", "maxContractionVelocity",
          "hillCurvature", "forceLengthCenter", "forceLengthWidth", "passiveC1", "passiveC2",
          "activationTimeConstant", "deactivationTimeConstant", "forceVelocityLaw",
          "eccentricForceMax", "eccentricShapeFactor", "fiberDamping", "pennationAngleAtOptimal")
OUTS = ("tendonForce", "muscleLength", "tendonLength", "muscleActivation", "muscleVelocity",
        "activeForce", "passiveForce", "dampingForce", "pennationAngle")


@pytest.fixture(params=VERSIONS)
def versions(request):
    v = request.param
    return (_require(FMU_DIR / v / f"{SET}.fmu"), _require(FMU_DIR / v / "HillMuscle.fmu"))


def inputs(t, lm_opt, lts, k):
    """A stretch around LMopt + LTs (phase-shifted per muscle) and an excitation burst."""
    w = 2 * math.pi * 2.0
    amp = 0.1 * lm_opt
    l = lm_opt + lts + amp * math.sin(w * t + k)
    ldot = amp * w * math.cos(w * t + k)
    u = 1.0 if 0.05 <= t < 0.2 else 0.1
    return l, ldot, u


def _cpu_flags():
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("flags"):
                return set(line.split(":", 1)[1].split())
    except OSError:
        pass
    return set()


# the set's chunk paths (HILLMUSCLE_ISA, read at instantiation; docs/batched.md) and the
# CPU flags each needs
ISAS = {"off": set(), "scalar": set(), "avx2": {"avx2", "fma"}, "avx512": {"avx512f"}}


@pytest.mark.parametrize("tendon", [1, 2])
@pytest.mark.parametrize("dynamics", [1, 2])
@pytest.mark.parametrize("law", [1, 2])
@pytest.mark.parametrize("isa", list(ISAS))
def test_each_muscle_equals_a_single_hill_muscle(versions, tendon, dynamics, law, isa,
                                                 monkeypatch):
    if not ISAS[isa] <= _cpu_flags():
        pytest.skip(f"this CPU has no {isa}")
    monkeypatch.setenv("HILLMUSCLE_ISA", isa)
    set_path, single_path = versions
    singles = {m: hillfmu.Instance(single_path) for m in MUSCLES}
    # the set last: fmpy's FMI 2 logger proxy calls the logger registered last
    s = hillfmu.Instance(set_path, logging_on=True)
    s.enter_init(tolerance=None)
    p = {m: s.get(*[f"{m}.{n}" for n in PARAMS]) for m in MUSCLES}
    for m in MUSCLES:
        p[m][f"{m}.forceVelocityLaw"] = law
    s.set(relativeTolerance=1e-8)
    # every muscle of the set in the configuration under test, so that the chunks hold
    # the compared muscles (rect_fem_r, soleus_r, vasti_l: muscles 4, 7, 14 of 18)
    every = [v[:-len(".tendonModel")] for v in s.vr if v.endswith(".tendonModel")]
    for m in every:
        s.set(**{f"{m}.tendonModel": tendon, f"{m}.activationDynamics": dynamics,
                 f"{m}.forceVelocityLaw": law})
    for k, m in enumerate(MUSCLES):
        one = singles[m]
        one.enter_init(tolerance=None)
        one.set(relativeTolerance=1e-8, tendonModel=tendon, activationDynamics=dynamics,
                **{n: p[m][f"{m}.{n}"] for n in PARAMS})
        s.set(**{f"{m}.tendonModel": tendon, f"{m}.activationDynamics": dynamics,
                 f"{m}.forceVelocityLaw": law})
        lm_opt, lts = p[m][f"{m}.optimalMuscleLength"], p[m][f"{m}.tendonSlackLength"]
        l, ldot, u = inputs(0.0, lm_opt, lts, k)
        one.set(totalLength=l, totalLengthRate=ldot, activation=u, excitation=u)
        s.set(**{f"{m}.totalLength": l, f"{m}.totalLengthRate": ldot, f"{m}.activation": u,
                 f"{m}.excitation": u})
        one.exit_init()
    s.exit_init()
    s.fmu.setDebugLogging(True, ["logSolver"])
    h, n = 1e-3, 300
    worst = 0.0
    for j in range(n):
        t = j * h
        for k, m in enumerate(MUSCLES):
            lm_opt, lts = p[m][f"{m}.optimalMuscleLength"], p[m][f"{m}.tendonSlackLength"]
            l, ldot, u = inputs(t, lm_opt, lts, k)
            singles[m].set(totalLength=l, totalLengthRate=ldot, activation=u, excitation=u)
            s.set(**{f"{m}.totalLength": l, f"{m}.totalLengthRate": ldot,
                     f"{m}.activation": u, f"{m}.excitation": u})
            singles[m].do_step(t, h)
        s.do_step(t, h)
        for m in MUSCLES:
            a = singles[m].get(*OUTS)
            b = s.get(*[f"{m}.{o}" for o in OUTS])
            for o in OUTS:
                x, y = a[o], b[f"{m}.{o}"]
                assert np.float64(x).tobytes() == np.float64(y).tobytes(), (m, o, t, x, y)
                if o == "tendonForce":
                    worst = max(worst, abs(x))
    assert worst > 10.0, "the muscles produced force"
    # the path under test took the steps: the set's logSolver lines say how many muscles
    # went through chunks (elastic tendon, activation input) and on which path
    lines = [m for (_st, c, m) in s.messages if c == "logSolver"]
    # rigid tendons with the activation input integrate nothing: no solver line
    assert len(lines) == (0 if (tendon, dynamics) == (2, 1) else n)
    laned = sum(int(m.split("; ")[1].split(" in chunks")[0]) for m in lines)
    if isa == "off":
        assert all(m.endswith("(chunks off)") for m in lines)
    else:
        assert all(m.endswith(f"({isa})") for m in lines)
    # chunks of 8; a last chunk of fewer than 4 takes the scalar path (MIN_LANES)
    n_set = len(every)
    chunked = 8 * (n_set // 8) + (n_set % 8 if n_set % 8 >= 4 else 0)
    if isa == "off" or (tendon, dynamics) != (1, 1):
        assert laned == 0, laned
    else:
        # most steps in chunks; the rest on the scalar path: steps that need more than one
        # attempt (law 2 at relativeTolerance 1e-8: 86 % in chunks, the steps across v = 0
        # redone up to it, docs/solver.md "Kinks")
        assert 0.8 * n * chunked < laned <= n * chunked, (laned, chunked)
    for i in [s, *singles.values()]:
        i.free()


def test_set_interface(versions):
    set_path, _ = versions
    assert validate_fmu(set_path) == []
    r = subprocess.run([str(Path(sys.executable).parent / "fmutool"), "-input", set_path,
                        "-check"], capture_output=True, text=True, timeout=300)
    out = r.stdout + r.stderr
    assert r.returncode == 0, out
    assert not [l for l in out.splitlines() if "ERROR" in l or "FATAL" in l], out
    assert "No semantic error" in out, out
    s = hillfmu.Instance(set_path)
    s.enter_init()
    names = [v.name for v in s.md.modelVariables]
    assert "relativeTolerance" in names and "time" in names
    muscles = sorted({n.split(".")[0] for n in names if "." in n})
    assert len(muscles) == 18, muscles
    for m in muscles:
        for n in ("totalLength", "totalLengthRate", "activation", "excitation", *OUTS, *PARAMS,
                  "tendonModel", "activationDynamics"):
            assert f"{m}.{n}" in names, (m, n)
    # soleus_r as in subject01.osim (docs/muscle-set.md)
    assert s.get("soleus_r.maxIsometricForce")["soleus_r.maxIsometricForce"] == 5137.0
    # each tendonForce depends on its own inputs and (Model Exchange) its own states only
    ft = next(u for u in s.md.outputs if u.variable.name == "soleus_r.tendonForce")
    deps = {d.name for d in ft.dependencies}
    assert deps == {"soleus_r.totalLength", "soleus_r.totalLengthRate", "soleus_r.activation",
                    "soleus_r.muscleLength", "soleus_r.activationState"}
    s.free()


def test_bad_input_names_the_muscle_and_changes_nothing(versions):
    set_path, _ = versions
    s = hillfmu.Instance(set_path)
    s.initialize()
    before = s.get("soleus_r.activation", "gastroc_l.activation")
    with pytest.raises(FMICallException):
        s.set_real_vr([s.vr["gastroc_l.activation"], s.vr["soleus_r.activation"]], [0.5, 1.5])
    assert "soleus_r.activation" in s.errors_text()
    assert s.get("soleus_r.activation", "gastroc_l.activation") == before
    s.free()


def test_set_state_round_trip_and_foreign_state_refused(versions):
    set_path, single_path = versions
    s = hillfmu.Instance(set_path)
    s.initialize(inputs={"soleus_r.activation": 1.0})
    for j in range(20):
        s.do_step(j * 1e-3, 1e-3)
    blob = s.serialize(s.get_state())
    ref = s.get("soleus_r.tendonForce")
    for j in range(20, 40):
        s.do_step(j * 1e-3, 1e-3)
    s.set_state(s.deserialize(blob))
    assert s.get("soleus_r.tendonForce") == ref
    one = hillfmu.Instance(single_path)
    one.initialize()
    foreign = one.serialize(one.get_state())
    with pytest.raises(FMICallException):
        s.deserialize(foreign)
    # fmpy's FMI 2 logger proxy is process-wide: the message may reach the instance
    # created last (seen here), so both are searched
    assert "another model" in s.errors_text() + one.errors_text()
    for i in (s, one):
        i.free()


def _edited_copy(src: Path, dst: Path, edit):
    """A copy of the FMU `src` with its resources/muscles.toml changed by `edit(text)`
    (None: the file left out)."""
    import zipfile
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(dst, "w") as zout:
        for item in zin.infolist():
            data = zin.read(item.filename)
            if item.filename == "resources/muscles.toml":
                text = edit(data.decode())
                if text is None:
                    continue
                data = text.encode()
            zout.writestr(item, data)
    return dst


def _instantiation_messages(path: Path):
    """Instantiates `path`; (succeeded, the logged messages)."""
    inst = hillfmu.Instance.__new__(hillfmu.Instance)
    try:
        inst.__init__(str(path), logging_on=True)
    except Exception:
        return False, " | ".join(m[2] for m in inst.messages)
    inst.free()
    return True, ""


@pytest.mark.parametrize("fmi", VERSIONS)
def test_missing_or_altered_muscle_table_is_refused_by_name(fmi, tmp_path):
    src = _require(FMU_DIR / fmi / f"{SET}.fmu")
    # the table as packaged: instantiates
    ok, _ = _instantiation_messages(_edited_copy(src, tmp_path / "same.fmu", lambda t: t))
    assert ok
    # one number changed: the table's hash no longer gives the instantiation token
    changed = _edited_copy(src, tmp_path / "changed.fmu",
                           lambda t: t.replace("maxIsometricForce = 5137", "maxIsometricForce = 6000", 1))
    ok, msg = _instantiation_messages(changed)
    assert not ok
    assert "muscles.toml" in msg and "does not belong to this FMU" in msg, msg
    # no table at all
    ok, msg = _instantiation_messages(_edited_copy(src, tmp_path / "none.fmu", lambda t: None))
    assert not ok
    assert "cannot read the muscle table" in msg, msg
