"""hillmuscle, installed from its wheel into a clean venv: the FMUs, the set packaging
(against the package tool's own output), simulation against forces computed here from
the model's equations and parameters (docs/model.md section 1), and the errors."""

import math
import sys
import time
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import hillmuscle
from conftest import MOTION, REPO, SUBJECT01, model_description, start_values


def test_imported_from_the_installed_wheel():
    here = Path(hillmuscle.__file__).resolve()
    assert Path(sys.prefix).resolve() in here.parents, here
    assert REPO.resolve() / "python" not in here.parents, here
    assert (here.parent / "opensim_data.py").is_file()


@pytest.mark.parametrize("version", [2, 3])
def test_single_fmu_is_a_valid_fmu(version):
    path = hillmuscle.single_fmu(fmi_version=version)
    assert isinstance(path, Path) and path.suffix == ".fmu" and path.is_file()
    assert hillmuscle.single_fmu(version) == path  # the cached file, once
    root = ET.fromstring(model_description(path))
    assert root.get("fmiVersion") == f"{version}.0"
    cs = root.find("CoSimulation")
    assert cs is not None and cs.get("modelIdentifier") == "HillMuscle"
    platform = {2: "linux64", 3: "x86_64-linux"}[version]
    with zipfile.ZipFile(path) as z:
        assert z.testzip() is None
        assert f"binaries/{platform}/HillMuscle.so" in z.namelist()
    names = {v.get("name") for v in root.find("ModelVariables")}
    assert {"totalLength", "totalLengthRate", "activation", "tendonForce"} <= names


@pytest.mark.parametrize("version", [2, 3])
def test_single_fmu_is_the_package_tools(version):
    """The same modelDescription.xml as the package tool's target/fmu (the wheel embeds
    what `cargo run --release -p package` wrote)."""
    ref = REPO / f"target/fmu/fmi{version}/HillMuscle.fmu"
    if not ref.is_file():
        pytest.skip(f"{ref} not packaged")
    assert model_description(hillmuscle.single_fmu(version)) == model_description(ref)


@pytest.mark.parametrize("version", [2, 3])
def test_package_set_is_the_package_tools(version, subject01_sets, reference_dir):
    """subject01.osim: 18 muscles, and every zip entry (modelDescription.xml first) the
    bytes of `cargo run --release -p package -- --muscles subject01.osim --name X`."""
    path = subject01_sets[version]
    assert path.name == "X.fmu" and path.is_file()
    root = ET.fromstring(model_description(path))
    assert root.get("fmiVersion") == f"{version}.0"
    muscles = [v.get("name")[: -len(".totalLength")] for v in root.find("ModelVariables")
               if v.get("name").endswith(".totalLength") and v.get("causality") == "input"]
    assert len(muscles) == 18, muscles
    ref = reference_dir / f"fmi{version}/X.fmu"
    assert model_description(path) == model_description(ref)
    with zipfile.ZipFile(path) as a, zipfile.ZipFile(ref) as b:
        assert a.namelist() == b.namelist()
        for n in a.namelist():
            assert a.read(n) == b.read(n), n


def test_package_set_takes_seconds_and_names_the_file(tmp_path):
    t = time.perf_counter()
    path = hillmuscle.package_set(SUBJECT01, out_dir=tmp_path)
    assert time.perf_counter() - t < 10
    assert path == tmp_path / "subject01.fmu"


def isometric(L, seconds=0.2, step=1e-3):
    t = np.arange(0.0, seconds + step / 2, step)
    return pd.DataFrame({"time": t, "totalLength": np.full_like(t, L),
                         "totalLengthRate": np.zeros_like(t)})


def tendon_force(p, LT):
    """(4.6) of docs/model.md."""
    LTs, e0, JT, F0 = (p["tendonSlackLength"], p["tendonStrainAtMaxForce"],
                       p["tendonShapeFactor"], p["maxIsometricForce"])
    if LT < LTs:
        return 0.0
    return F0 / (math.exp(JT) - 1) * (math.exp(JT * (LT - LTs) / (LTs * e0)) - 1)


def fiber_force(p, LM, a=1.0):
    """Isometric: F0 fL(LM) a (3.35, 3.7) plus the parallel element (4.9)."""
    fl = math.exp(-((LM - p["forceLengthCenter"]) ** 2) / (2 * p["forceLengthWidth"] ** 2))
    lam = LM / p["optimalMuscleLength"]
    fpe = 0.0
    if lam >= 1:
        fpe = (2 * p["passiveC1"] * lam / p["optimalMuscleLength"] * (lam**2 - 1)
               * math.exp(p["passiveC2"] * (lam**2 - 1) ** 2))
    return p["maxIsometricForce"] * fl * a + fpe


def elastic_equilibrium(p, L):
    """FT of the static equilibrium FT(LT) = F(L - LT), by bisection (no pennation)."""
    lo, hi = p["tendonSlackLength"], L - 0.5 * p["optimalMuscleLength"]
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if tendon_force(p, mid) < fiber_force(p, L - mid):
            lo = mid
        else:
            hi = mid
    return tendon_force(p, 0.5 * (lo + hi))


@pytest.mark.parametrize("version", [2, 3])
@pytest.mark.parametrize("tendon", ["elastic", "rigid"])
def test_isometric_hold_gives_F0(version, tendon):
    """L = LTs + LMopt held, a = 1: FT = F0 rigid (LM = LMopt); elastic, the static
    equilibrium (the tendon stretches, LM a little below LMopt), within 0.2 % of F0."""
    fmu = hillmuscle.single_fmu(version)
    p = start_values(fmu)
    F0 = p["maxIsometricForce"]
    L = p["tendonSlackLength"] + p["optimalMuscleLength"]
    out = hillmuscle.simulate(fmu, isometric(L), activation=1.0, tendon=tendon)
    assert list(out["time"][:2]) == pytest.approx([0.0, 1e-3])
    assert len(out) == 201 and out["time"].iloc[-1] == pytest.approx(0.2)
    ft = out["tendonForce"].to_numpy()
    assert np.all(np.isfinite(ft))
    expected = F0 if tendon == "rigid" else elastic_equilibrium(p, L)
    assert ft == pytest.approx(np.full_like(ft, expected), rel=1e-6)
    assert abs(ft[-1] - F0) < 2e-3 * F0
    assert out["muscleActivation"].to_numpy() == pytest.approx(1.0)
    total = out["muscleLength"] + out["tendonLength"]
    assert total.to_numpy() == pytest.approx(L, rel=1e-9)


@pytest.mark.parametrize("version", [2, 3])
def test_set_rigid_isometric_every_muscle(version, subject01_sets):
    """Each of the 18 muscles held at L = LTs + LMopt cos(alpha0), rigid, a = 1: LM = LMopt,
    alpha = alpha0, FT = F0 fL(LMopt) cos(alpha0) (pennation, docs/model.md section 6),
    from the parameters in the set's modelDescription.xml."""
    fmu = subject01_sets[version]
    p = start_values(fmu)
    muscles = [n[: -len(".totalLength")] for n in p if n.endswith(".totalLength")]
    t = np.arange(0.0, 0.05 + 5e-4, 1e-3)
    cols, expected = {"time": t}, {}
    for m in muscles:
        q = {k[len(m) + 1:]: v for k, v in p.items() if k.startswith(m + ".")}
        a0 = q["pennationAngleAtOptimal"]
        cols[f"{m}.totalLength"] = np.full_like(t, q["tendonSlackLength"]
                                                + q["optimalMuscleLength"] * math.cos(a0))
        cols[f"{m}.totalLengthRate"] = np.zeros_like(t)
        expected[m] = fiber_force(q, q["optimalMuscleLength"]) * math.cos(a0)
    out = hillmuscle.simulate(fmu, pd.DataFrame(cols), activation=1.0, tendon="rigid")
    for m in muscles:
        assert out[f"{m}.tendonForce"].to_numpy() == pytest.approx(expected[m], rel=1e-6), m


def test_set_moving_length_dict_activation_and_excitation(subject01_sets):
    """A made-up sinusoidal stretch with its exact rate; per-muscle activation (dict)
    and the same run driven by a constant excitation (activation dynamics at its steady
    state): the same forces; the recorded length is the table's, held to first order."""
    fmu = subject01_sets[2]
    p = start_values(fmu)
    muscles = [n[: -len(".totalLength")] for n in p if n.endswith(".totalLength")]
    t = np.arange(0.0, 0.3 + 5e-4, 1e-3)
    cols = {"time": t}
    for m in muscles:
        L0 = p[f"{m}.tendonSlackLength"] + p[f"{m}.optimalMuscleLength"]
        A = 0.05 * p[f"{m}.optimalMuscleLength"]
        cols[f"{m}.totalLength"] = L0 + A * np.sin(2 * np.pi * 2 * t)
        cols[f"{m}.totalLengthRate"] = A * 2 * np.pi * 2 * np.cos(2 * np.pi * 2 * t)
    lengths = pd.DataFrame(cols)
    act = hillmuscle.simulate(fmu, lengths, activation={m: 0.7 for m in muscles})
    exc = hillmuscle.simulate(fmu, lengths, excitation=0.7)
    frame = pd.DataFrame({"time": [0.0, 1.0], **{m: [0.7, 0.7] for m in muscles}})
    by_frame = hillmuscle.simulate(fmu, lengths, activation=frame)
    assert by_frame.equals(act)
    for m in muscles:
        ft = act[f"{m}.tendonForce"].to_numpy()
        assert np.all(np.isfinite(ft)) and ft.max() > 0, m
        assert exc[f"{m}.tendonForce"].to_numpy() == pytest.approx(ft, rel=1e-6, abs=1e-9)
        # the FMU's length at t_(k+1) is its first-order hold from t_k: L_k + (dL/dt)_k h
        L, rate = cols[f"{m}.totalLength"], cols[f"{m}.totalLengthRate"]
        held = act[f"{m}.totalLength"].to_numpy()
        assert held[0] == pytest.approx(L[0], rel=1e-12)
        assert held[1:] == pytest.approx(L[:-1] + rate[:-1] * 1e-3, rel=1e-12)
        assert exc[f"{m}.muscleActivation"].to_numpy() == pytest.approx(0.7)


# ---- errors: Python exceptions naming the thing, never a crash ---------------------

def test_missing_files(tmp_path):
    with pytest.raises(FileNotFoundError, match="nothere.osim"):
        hillmuscle.package_set(tmp_path / "nothere.osim")
    with pytest.raises(FileNotFoundError, match="nothere.fmu"):
        hillmuscle.simulate(tmp_path / "nothere.fmu", isometric(0.14), activation=1)
    with pytest.raises(FileNotFoundError, match="nothere.mot"):
        hillmuscle.musculotendon_lengths(SUBJECT01, tmp_path / "nothere.mot")


def test_bad_arguments(tmp_path):
    fmu = hillmuscle.single_fmu(2)
    with pytest.raises(ValueError, match="tendon='stiff'"):
        hillmuscle.simulate(fmu, isometric(0.14), activation=1, tendon="stiff")
    with pytest.raises(ValueError, match="fmi_version=4"):
        hillmuscle.single_fmu(4)
    with pytest.raises(ValueError, match="fmi_version=1"):
        hillmuscle.package_set(SUBJECT01, out_dir=tmp_path, fmi_version=1)
    with pytest.raises(ValueError, match='"2leg"'):
        hillmuscle.package_set(SUBJECT01, name="2leg", out_dir=tmp_path)
    with pytest.raises(ValueError, match="exactly one of activation"):
        hillmuscle.simulate(fmu, isometric(0.14))
    with pytest.raises(ValueError, match=r"activation of HillMuscle: 1\.5"):
        hillmuscle.simulate(fmu, isometric(0.14), activation=1.5)
    with pytest.raises(ValueError, match="step="):
        hillmuscle.simulate(fmu, isometric(0.14), activation=1, step=0)
    with pytest.raises(ValueError, match="no variable 'noSuchParameter'"):
        hillmuscle.simulate(fmu, isometric(0.14), activation=1,
                            parameters={"noSuchParameter": 1})
    bad = isometric(0.14)
    bad.loc[5, "totalLength"] = float("nan")
    with pytest.raises(ValueError, match="totalLength: value NaN at row 5"):
        hillmuscle.simulate(fmu, bad, activation=1)
    not_a_model = tmp_path / "leg.osim"
    not_a_model.write_text("<OpenSimDocument>no model</OpenSimDocument>")
    with pytest.raises(ValueError, match="leg.osim"):
        hillmuscle.package_set(not_a_model, out_dir=tmp_path)
    not_an_fmu = tmp_path / "x.fmu"
    not_an_fmu.write_text("not a zip")
    with pytest.raises(ValueError, match="x.fmu"):
        hillmuscle.simulate(not_an_fmu, isometric(0.14), activation=1)


def test_fmu_errors_carry_the_fmu_log():
    """A length the FMU refuses: RuntimeError with the FMU's own reason, not a crash."""
    fmu = hillmuscle.single_fmu(2)
    with pytest.raises(RuntimeError, match=r"(?s)fmi2SetReal.*value -0\.1 is below min 0"):
        hillmuscle.simulate(fmu, isometric(-0.1), activation=1)
    with pytest.raises(RuntimeError, match="(?s)ExitInitializationMode.*shortest feasible length"):
        hillmuscle.simulate(fmu, isometric(0.01), activation=1)


TINY = """<?xml version="1.0" encoding="UTF-8" ?>
<OpenSimDocument Version="40000">
<Model name="tiny">
<ForceSet name="forceset">
<objects>
<Thelen2003Muscle name="ok">
  <max_isometric_force>100</max_isometric_force>
  <optimal_fiber_length>0.1</optimal_fiber_length>
  <tendon_slack_length>0.2</tendon_slack_length>
</Thelen2003Muscle>
<Schutte1993Muscle_Deprecated name="ecrl"><max_isometric_force>1</max_isometric_force></Schutte1993Muscle_Deprecated>
<McKibbenActuator name="pneu"><thread_stiffness>1</thread_stiffness></McKibbenActuator>
</objects>
</ForceSet>
</Model>
</OpenSimDocument>
"""


def test_package_set_unsupported_muscles(tmp_path):
    """An unsupported muscle class is a ValueError naming it (file and line); with
    skip_unsupported=True it is left out and listed in a warning, as is the actuator."""
    osim = tmp_path / "tiny.osim"
    osim.write_text(TINY)
    with pytest.raises(ValueError, match='tiny.osim:11: Schutte1993Muscle_Deprecated "ecrl"'):
        hillmuscle.package_set(osim, out_dir=tmp_path)
    two = tmp_path / "two.osim"
    two.write_text(TINY.replace('<McKibbenActuator', '<RigidTendonMuscle name="rt"><max_isometric_force>1'
                                '</max_isometric_force></RigidTendonMuscle>\n<McKibbenActuator'))
    with pytest.raises(ValueError, match=r"ecrl .*rt .*skip_unsupported=True"):
        hillmuscle.package_set(two, out_dir=tmp_path)
    with pytest.warns(UserWarning, match=r"(?s)ecrl \(Schutte1993Muscle_Deprecated, line 11\).*pneu \(McKibbenActuator"):
        path = hillmuscle.package_set(osim, out_dir=tmp_path, skip_unsupported=True)
    assert list(hillmuscle.muscle_parameters(path).index) == ["ok"]


def test_lengths_missing_a_muscle(subject01_sets):
    fmu = subject01_sets[3]
    p = start_values(fmu)
    muscles = [n[: -len(".totalLength")] for n in p if n.endswith(".totalLength")]
    t = np.arange(0.0, 0.01, 1e-3)
    cols = {"time": t}
    for m in muscles:
        cols[f"{m}.totalLength"] = np.full_like(t, p[f"{m}.totalLength"])
        cols[f"{m}.totalLengthRate"] = np.zeros_like(t)
    del cols["soleus_r.totalLengthRate"]
    del cols["tib_ant_l.totalLength"]
    with pytest.raises(ValueError, match=r"\['soleus_r', 'tib_ant_l'\]"):
        hillmuscle.simulate(fmu, pd.DataFrame(cols), activation=0.5)
    with pytest.raises(ValueError, match=r"missing \['soleus_r'\]"):
        full = dict(cols, **{"soleus_r.totalLengthRate": 0 * t,
                             "tib_ant_l.totalLength": cols["tib_ant_l.totalLengthRate"] + 0.3})
        hillmuscle.simulate(fmu, pd.DataFrame(full),
                            activation={m: 0.5 for m in muscles if m != "soleus_r"})
    single = hillmuscle.single_fmu(2)
    with pytest.raises(ValueError, match="'totalLength' and 'totalLengthRate'"):
        hillmuscle.simulate(single, pd.DataFrame({"time": t, "totalLength": 0.14 + 0 * t}),
                            activation=1)


def test_musculotendon_lengths_names_opensim_when_absent():
    try:
        import opensim  # noqa: F401
    except ImportError:
        pass
    else:
        pytest.skip("opensim is installed in this venv")
    with pytest.raises(ImportError, match="'opensim'") as e:
        hillmuscle.musculotendon_lengths(SUBJECT01, MOTION)
    assert e.value.name == "opensim"
    assert "pip install opensim==4.6" in str(e.value)


def test_musculotendon_lengths_with_opensim(tmp_path):
    """With opensim installed (not in the clean venv: skipped there): subject01's 18
    muscles over its walk, end to end into a set FMU run. The rate is OpenSim's own
    lengthening speed, consistent with the length (a central difference of L agrees)."""
    pytest.importorskip("opensim")
    lengths = hillmuscle.musculotendon_lengths(SUBJECT01, MOTION)
    assert lengths.columns[0] == "time" and len(lengths.columns) == 1 + 2 * 18
    t = lengths["time"].to_numpy()
    L = lengths["soleus_r.totalLength"].to_numpy()
    rate = lengths["soleus_r.totalLengthRate"].to_numpy()
    fd = (L[2:] - L[:-2]) / (t[2:] - t[:-2])
    assert np.max(np.abs(fd - rate[1:-1])) < 0.05 * np.max(np.abs(rate))
    fmu = hillmuscle.package_set(SUBJECT01, name="Walk", out_dir=tmp_path)
    out = hillmuscle.simulate(fmu, lengths, activation=0.2, tendon="elastic")
    assert out["time"].iloc[-1] == pytest.approx(t[-1])
    assert np.all(np.isfinite(out.filter(like=".tendonForce").to_numpy()))
