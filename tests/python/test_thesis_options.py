"""The FMU options the thesis' runs use: initialisation from a given tendon force and the
rigid tendon held at its initial loaded length (docs/model.md §3)."""

from __future__ import annotations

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
