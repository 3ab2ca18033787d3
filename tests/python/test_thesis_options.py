"""The FMU options the thesis' runs use: initialisation from a given tendon force, the
rigid tendon held at its initial loaded length (docs/model.md §3), and the cubic clutch
law (3.27) (docs/clutch-law.md)."""

from __future__ import annotations

import math

import pytest
from fmpy.fmi1 import FMICallException

import hillfmu


def test_initial_tendon_force_is_the_force_after_initialisation(fmu_path):
    with hillfmu.Instance(fmu_path) as m:
        m.initialize(params={"initialization": 2, "initialTendonForce": 120.0},
                     inputs={"activation": 0.4})
        o = m.get("tendonForce", "muscleLength", "tendonLength", "totalLength")
        assert abs(o["tendonForce"] - 120.0) < 1e-9 * 120.0
        assert abs(o["muscleLength"] + o["tendonLength"] - o["totalLength"]) < 1e-15


def test_initial_tendon_force_beyond_the_tendon_is_refused_by_name(fmu_path):
    with hillfmu.Instance(fmu_path) as m:
        m.enter_init()
        # F0 stretches the default tendon to LT0 = 19.43 mm: longer than L = 19 mm
        m.set(initialization=2, initialTendonForce=289.0, totalLength=0.019)
        with pytest.raises(FMICallException):
            m.exit_init()
        assert "initialTendonForce" in m.errors_text()
    with hillfmu.Instance(fmu_path) as m:
        m.enter_init()
        with pytest.raises(FMICallException):
            m.set(initialTendonForce=-1.0)
        assert "initialTendonForce" in m.errors_text()


def test_rigid_tendon_held_at_its_initial_loaded_length(fmu_path):
    with hillfmu.Instance(fmu_path) as m:
        m.initialize(params={"tendonModel": 2, "rigidTendonLength": 2},
                     inputs={"activation": 1.0})
        lt0 = m.get("tendonLength")["tendonLength"]
        assert lt0 > 0.01845 + 1e-4, lt0
        for k in range(50):
            m.set(totalLength=0.14145 - 1e-4 * k, totalLengthRate=-0.1)
            m.do_step(k * 1e-3, 1e-3)
        o = m.get("tendonLength", "muscleLength", "totalLength")
        assert o["tendonLength"] == lt0
        assert o["muscleLength"] == o["totalLength"] - lt0


@pytest.mark.parametrize("tendon", [1, 2])
def test_cubic_clutch_changes_only_the_clutch_and_damper_forces(fmu_path, tendon):
    runs = {}
    for law in (1, 2):
        with hillfmu.Instance(fmu_path) as m:
            m.initialize(params={"clutchLaw": law, "tendonModel": tendon},
                         inputs={"activation": 1.0})
            rows = []
            for k in range(200):
                t = k * 1e-3
                w = 2 * math.pi * 3.0
                L = 0.14145 + 0.004 * math.sin(w * t)
                Ld = 0.004 * w * math.cos(w * t)
                m.set(totalLength=L, totalLengthRate=Ld)
                m.do_step(t, 1e-3)
                rows.append(m.get("tendonForce", "muscleLength", "muscleVelocity",
                                  "activeForce", "passiveForce", "dampingForce"))
            runs[law] = rows
    vmax = 1.23
    moved = 0.0
    for lin, cub in zip(runs[1], runs[2]):
        # the evolution law is the same: state and tendon force bit for bit
        assert cub["tendonForce"] == lin["tendonForce"]
        assert cub["muscleLength"] == lin["muscleLength"]
        # FM_cubic = F0 fL a (1 + v/vmax)^3 = FM_linear (1 + v/vmax)^2
        r = 1.0 + lin["muscleVelocity"] / vmax
        assert abs(cub["activeForce"] - lin["activeForce"] * r * r) <= 1e-9 * max(1.0, lin["activeForce"])
        assert abs(cub["dampingForce"] - (cub["tendonForce"] - cub["passiveForce"] - cub["activeForce"])) < 1e-9
        moved = max(moved, abs(cub["activeForce"] - lin["activeForce"]))
    assert moved > 1.0, "the muscle moved enough for the laws to differ"
