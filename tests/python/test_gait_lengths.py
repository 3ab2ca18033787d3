"""The committed musculotendon lengths of the gait experiment
(data/opensim/Gait10dof18musc/walk_lengths.csv) recomputed with OpenSim 4.6.

Runs only where `opensim` imports: `bash scripts/gait-lengths.sh --check` (its own
venv with opensim==4.6; scripts/test.sh runs it as scripts/test.d/50-gait-opensim.sh).
The project's test venv (.venv) has no OpenSim: there the test is skipped, unless
GAIT_REQUIRE_OPENSIM=1 makes the missing module an error.
"""

import importlib.util
import os
import sys

import pytest

HERE = os.path.dirname(__file__)
sys.path.insert(0, os.path.join(HERE, "..", "..", "scripts"))

if os.environ.get("GAIT_REQUIRE_OPENSIM") != "1":
    pytest.importorskip("opensim")
    pytest.importorskip("scipy")

import gait_lengths  # noqa: E402


def committed():
    with open(gait_lengths.LENGTHS) as f:
        lines = [l for l in f.read().splitlines() if not l.startswith("#")]
    names = lines[0].split(",")
    rows = [[float(x) for x in l.split(",")] for l in lines[1:]]
    return names, rows


def test_opensim_version_is_pinned():
    import opensim

    assert opensim.__version__.startswith("4.6")


def test_frames_recomputed_with_opensim_match_the_csv():
    names, rows = committed()
    lt = gait_lengths.Lengths()
    assert len(lt.names) == 18
    assert names[1:] == [
        f"{m}.{v}" for m in lt.names for v in ("totalLength", "totalLengthRate")
    ]
    assert len(rows) == len(lt.time) == 151
    for i in (0, 37, 75, 112, 150):
        t = rows[i][0]
        assert abs(t - lt.time[i]) < 1e-8
        ls, vs = lt.at(t)
        for k, m in enumerate(lt.names):
            assert abs(ls[k] - rows[i][1 + 2 * k]) < 2e-9, (m, t)
            assert abs(vs[k] - rows[i][2 + 2 * k]) < 2e-7, (m, t)


def test_rates_are_the_derivative_of_the_lengths():
    # Independent of the spline: the OpenSim lengthening speed agrees with a central
    # difference of OpenSim's lengths at +-0.5 ms.
    lt = gait_lengths.Lengths()
    for t in (0.4, 1.0, 1.7):
        (l0, _), (l1, _) = lt.at(t - 5e-4), lt.at(t + 5e-4)
        _, v = lt.at(t)
        for k, m in enumerate(lt.names):
            fd = (l1[k] - l0[k]) / 1e-3
            assert abs(fd - v[k]) < 1e-4 + 1e-3 * abs(v[k]), (m, t, fd, v[k])


def test_rotational_coordinates_are_converted_from_degrees():
    header, names, data = gait_lengths.read_sto(gait_lengths.MOTION)
    assert gait_lengths.in_degrees(header, gait_lengths.MOTION)
    lt = gait_lengths.Lengths()
    knee = dict((c.getName(), s) for c, s in lt.coords)["knee_angle_r"]
    j = names.index("knee_angle_r")
    assert abs(knee(data[10, 0]) - data[10, j] * 3.141592653589793 / 180) < 1e-12
    tx = dict((c.getName(), s) for c, s in lt.coords)["pelvis_tx"]
    assert abs(tx(data[10, 0]) - data[10, names.index("pelvis_tx")]) < 1e-12
