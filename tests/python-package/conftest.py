"""The hillmuscle package's tests (scripts/test.d/85-python-package.sh): they import
hillmuscle from the wheel installed in a clean venv, never from python/ in the checkout.

Environment (set by the script):
  HILLMUSCLE_REPO               the checkout (the data files)
  HILLMUSCLE_PACKAGE_REFERENCE  the package tool's `--muscles subject01.osim --name X`
                                output (fmi2/X.fmu, fmi3/X.fmu)
  HILLMUSCLE_CACHE_DIR          single_fmu's cache (under target/)
"""

import os
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

import pytest

REPO = Path(os.environ.get("HILLMUSCLE_REPO", Path(__file__).resolve().parents[2]))
SUBJECT01 = REPO / "data/opensim/Gait10dof18musc/subject01.osim"
MOTION = REPO / "data/opensim/Gait10dof18musc/subject01_walk_IK.mot"


def model_description(fmu):
    with zipfile.ZipFile(fmu) as z:
        return z.read("modelDescription.xml")


def start_values(fmu):
    """{variable: start value as float} of every variable with a numeric start."""
    root = ET.fromstring(model_description(fmu))
    out = {}
    for v in root.find("ModelVariables"):
        start = v.get("start")
        if start is None:  # FMI 2: on the type element (<Real start=...>, <Enumeration ...>)
            start = next((c.get("start") for c in v if c.get("start") is not None), None)
        if start is not None:
            try:
                out[v.get("name")] = float(start)
            except ValueError:
                pass
    return out


@pytest.fixture(scope="session")
def reference_dir():
    d = os.environ.get("HILLMUSCLE_PACKAGE_REFERENCE")
    if not d:
        pytest.fail("HILLMUSCLE_PACKAGE_REFERENCE is not set (run scripts/test.d/85-python-package.sh)")
    return Path(d)


@pytest.fixture(scope="session")
def subject01_sets(tmp_path_factory):
    """{2: path, 3: path}: subject01.osim packaged by hillmuscle.package_set as X."""
    import hillmuscle

    out = tmp_path_factory.mktemp("sets")
    return {v: hillmuscle.package_set(SUBJECT01, name="X", out_dir=out / f"fmi{v}", fmi_version=v)
            for v in (2, 3)}
