"""The one-command workflow `bash scripts/gait.sh` (docs/gait.md) on a model and motion
that are not the committed experiment's: OpenSim's Gait2354 (54 Thelen muscles) with its
pipeline's walking trial, CMC's excitations and forces (data/opensim/Gait2354, README
there); and its refusals (unsupported muscles, bad data), each a named error.

Needs OpenSim: run by `bash scripts/gait-lengths.sh --check` in its own venv (scripts/test.sh
runs it as scripts/test.d/50-gait-opensim.sh); skipped elsewhere unless
GAIT_REQUIRE_OPENSIM=1.
"""

import csv
import os
import re
import statistics
import subprocess

import pytest

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
G2354 = os.path.join(ROOT, "data", "opensim", "Gait2354")
G10 = os.path.join(ROOT, "data", "opensim", "Gait10dof18musc")

if os.environ.get("GAIT_REQUIRE_OPENSIM") != "1":
    pytest.importorskip("opensim")


def gait(*args):
    r = subprocess.run(["bash", os.path.join(ROOT, "scripts", "gait.sh"), *args],
                       capture_output=True, text=True, timeout=900)
    return r


def gait_refused(tmp_path, message, *args):
    """gait.sh with `args` (writing under tmp_path) fails, naming `message` on stderr."""
    r = gait(*args, "--out", str(tmp_path / "out"))
    assert r.returncode != 0
    assert message in r.stderr, r.stderr


def osim_f0(path):
    """max_isometric_force per muscle, read from the .osim text (not by the code under test)."""
    text = open(path).read()
    out = {}
    for m in re.finditer(r'<(\w*Muscle\w*) name="([^"]+)">(.*?)</\1>', text, re.S):
        f = re.search(r"<max_isometric_force>\s*([^<]+)</max_isometric_force>", m.group(3))
        out[m.group(2)] = float(f.group(1))
    return out


@pytest.fixture(scope="module")
def g2354(tmp_path_factory):
    out = tmp_path_factory.mktemp("g2354")
    r = gait("--model", os.path.join(G2354, "subject01_simbody_adjusted.osim"),
             "--motion", os.path.join(G2354, "subject01_walk1_ik.mot"),
             "--excitations", os.path.join(G2354, "subject01_walk1_controls.sto"),
             "--forces", os.path.join(G2354, "subject01_walk1_Actuation_force.sto"),
             "--out", str(out))
    assert r.returncode == 0, r.stdout + r.stderr
    rows = list(csv.DictReader(open(out / "report.csv")))
    return out, rows, r.stdout


def test_gait2354_report_has_every_muscle_with_its_f0(g2354):
    out, rows, _ = g2354
    f0 = osim_f0(os.path.join(G2354, "subject01_simbody_adjusted.osim"))
    assert len(f0) == 54
    assert [r["muscle"] for r in rows] == list(f0)
    # a slack muscle carries nothing (measured: vas_int_l's elastic unit over the window)
    assert sum(float(r["peakFT_elastic"]) > 0 for r in rows) >= 50
    for r in rows:
        assert float(r["F0"]) == f0[r["muscle"]]
        for k in ("peakFT_elastic", "peakFT_rigid"):
            assert float(r[k]) >= 0, (r["muscle"], k)
        # law 1 at CMC's low excitations can leave a muscle slack all along (add_mag2_r)
        for k in ("peakFT_elastic_law1", "peakFT_rigid_law1"):
            assert float(r[k]) >= 0, (r["muscle"], k)


def test_gait2354_forces_follow_cmc_and_stay_physiological(g2354):
    _, rows, _ = g2354
    # CMC's Thelen muscles and HillMuscle (law 2) driven by CMC's excitations along the
    # same paths: the force histories correlate (median measured 0.947) and no muscle
    # exceeds the eccentric plateau (1.8 F0; measured <= 1.07 F0).
    corr = [float(r["corr_elastic_cmc"]) for r in rows]
    assert statistics.median(corr) > 0.85
    for r in rows:
        f0 = float(r["F0"])
        assert float(r["peakFT_elastic"]) < 1.8 * f0, r["muscle"]
        assert float(r["peakFT_rigid"]) < 1.8 * f0, r["muscle"]
    rms = [float(r["rms_elastic_cmc_N"]) / float(r["F0"]) for r in rows]
    assert statistics.median(rms) < 0.03


def test_gait2354_figures_and_files(g2354):
    out, _, stdout = g2354
    # 54 muscles: three pages of 24 panels and the summary figure, PNG and SVG
    for f in ("gait", "gait-1", "gait-2", "gait-3"):
        assert (out / f"{f}.png").stat().st_size > 50_000
        assert (out / f"{f}.svg").stat().st_size > 10_000
    assert not (out / "gait-4.png").exists()
    md = (out / "report.md").read_text()
    assert "| soleus_r |" in md and "| tib_ant_l |" in md
    lengths = (out / "lengths.csv").read_text().splitlines()
    assert lengths[2].startswith("time,glut_med1_r.totalLength,glut_med1_r.totalLengthRate")
    assert len(lengths) == 3 + 73  # two comment lines, the header, the IK frames
    assert "23 other column(s) ignored" in stdout  # CMC's reserve actuators


def schutte_model(tmp_path, muscles):
    """Gait10dof18musc with `muscles` turned into a class the reader does not support and a
    coordinate actuator added."""
    text = open(os.path.join(G10, "subject01.osim")).read()
    for m in muscles:
        text, n = re.subn(
            rf'<Millard2012EquilibriumMuscle name="{m}">(.*?)</Millard2012EquilibriumMuscle>',
            rf'<Schutte1993Muscle_Deprecated name="{m}">\1</Schutte1993Muscle_Deprecated>',
            text, flags=re.S)
        assert n == 1
    i = text.index("<objects>", text.index("<ForceSet"))
    text = (text[:i] + '<objects>\n<CoordinateActuator name="hip_motor"><coordinate>'
            "hip_flexion_r</coordinate><optimal_force>100</optimal_force></CoordinateActuator>"
            + text[i + len("<objects>"):])
    path = tmp_path / "model.osim"
    path.write_text(text)
    return str(path)


def test_unsupported_muscles_are_all_named(tmp_path):
    model = schutte_model(tmp_path, ["vasti_r", "soleus_l"])
    r = gait("--model", model, "--motion", os.path.join(G10, "subject01_walk_IK.mot"),
             "--out", str(tmp_path / "out"))
    assert r.returncode != 0
    err = r.stdout + r.stderr
    assert "muscles of unsupported classes" in err, err
    assert "vasti_r (Schutte1993Muscle_Deprecated" in err and "soleus_l (Schutte1993" in err, err


def test_skip_unsupported_lists_them_and_runs_the_rest(tmp_path):
    model = schutte_model(tmp_path, ["vasti_r", "soleus_l"])
    out = tmp_path / "out"
    r = gait("--model", model, "--motion", os.path.join(G10, "subject01_walk_IK.mot"),
             "--activation", "0.2", "--skip-unsupported", "--out", str(out))
    assert r.returncode == 0, r.stdout + r.stderr
    assert "vasti_r (Schutte1993Muscle_Deprecated" in r.stdout
    assert "hip_motor (CoordinateActuator" in r.stdout
    rows = list(csv.DictReader(open(out / "report.csv")))
    names = [x["muscle"] for x in rows]
    assert len(names) == 16 and "vasti_r" not in names and "soleus_l" not in names
    # a constant excitation 0.2 and no reference: forces positive, no correlation
    assert all(float(x["peakFT_elastic"]) > 0 for x in rows)
    assert all(x["corr_elastic_cmc"].lower() == "nan" for x in rows)
    assert (out / "gait.png").exists() and not (out / "gait-1.png").exists()


def test_motion_column_the_model_lacks_is_named(tmp_path):
    src = open(os.path.join(G10, "subject01_walk_IK.mot")).read().splitlines()
    i = next(k for k, l in enumerate(src) if l.strip() == "endheader")
    src[i + 1] += "\twrist_flexion"
    src[i + 2:] = [l + "\t0" for l in src[i + 2:] if l.strip()]
    mot = tmp_path / "walk.mot"
    mot.write_text("\n".join(src) + "\n")
    gait_refused(tmp_path, "['wrist_flexion'] name no coordinate of the model",
                 "--model", os.path.join(G10, "subject01.osim"), "--motion", str(mot))


def test_muscle_missing_in_the_excitations_is_named(tmp_path):
    # Gait10dof18musc's muscles against Gait2354's CMC controls: other names
    gait_refused(tmp_path, "no excitation column for muscle(s) ['hamstrings_r'",
                 "--model", os.path.join(G10, "subject01.osim"),
                 "--motion", os.path.join(G10, "subject01_walk_IK.mot"),
                 "--excitations", os.path.join(G2354, "subject01_walk1_controls.sto"))


def test_run_outside_the_excitations_is_named(tmp_path):
    gait_refused(tmp_path, "excitations.csv: covers 0.83 .. 1.19 s, the run needs 0.5 .. ",
                 "--model", os.path.join(G2354, "subject01_simbody_adjusted.osim"),
                 "--motion", os.path.join(G2354, "subject01_walk1_ik.mot"),
                 "--excitations", os.path.join(G2354, "subject01_walk1_controls.sto"),
                 "--start", "0.5")
