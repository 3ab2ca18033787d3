"""Serialised FMU states of one build loaded into another: the FMU-state layout check.

    .venv/bin/python scripts/state-compat.py OLD_FMU_DIR [NEW_FMU_DIR]

OLD_FMU_DIR/NEW_FMU_DIR hold fmi2/ and fmi3/ with the packaged FMUs (NEW defaults to
target/fmu; build an older commit with `cargo run --release -p package -- --out DIR`).
For every model and FMI version: run 50 steps in one build, serialise, load the state
into the other build, run 50 more steps in both directions, and compare every Float64
output and local bit for bit with the build that ran all 100 steps itself.
"""
import pathlib
import shutil
import sys
import tempfile

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
from fmpy.fmi3 import FMU3Slave

INPUTS = {
    "HillMuscle": {"totalLength": 0.14, "totalLengthRate": 0.01, "activation": 1.0},
    "Limb": {"tendonForce": 150.0},
    "HangingLoad": {"tendonForce": 130.0},
}


def instance(fmu_path, fmi, tmp):
    md = read_model_description(fmu_path)
    unzip = extract(fmu_path, unzipdir=tempfile.mkdtemp(dir=tmp))
    cls = FMU2Slave if fmi == "fmi2" else FMU3Slave
    token = md.guid
    s = cls(guid=token, unzipDirectory=unzip, modelIdentifier=md.coSimulation.modelIdentifier,
            instanceName="x")
    s.instantiate()
    return md, s


def start(md, s, fmi, model):
    vrs = {v.name: v.valueReference for v in md.modelVariables}
    if fmi == "fmi2":
        s.setupExperiment(startTime=0.0)
        s.enterInitializationMode()
    else:
        s.enterInitializationMode(startTime=0.0)
    for n, x in INPUTS[model].items():
        s.setReal([vrs[n]], [x]) if fmi == "fmi2" else s.setFloat64([vrs[n]], [x])
    s.exitInitializationMode()


def reals(md, s, fmi):
    """{name: value} of the Float64 outputs and locals."""
    vs = [v for v in md.modelVariables
          if v.type in ("Real", "Float64") and v.causality in ("output", "local")]
    vrs = [v.valueReference for v in vs]
    xs = s.getReal(vrs) if fmi == "fmi2" else s.getFloat64(vrs)
    return {v.name: x for v, x in zip(vs, xs)}


def steps(s, t0, n, h=1e-3):
    for k in range(n):
        s.doStep(currentCommunicationPoint=t0 + k * h, communicationStepSize=h)


def main():
    old = pathlib.Path(sys.argv[1])
    new = pathlib.Path(sys.argv[2] if len(sys.argv) > 2 else "target/fmu")
    tmp = tempfile.mkdtemp()
    failures = 0
    try:
        for fmi in ("fmi2", "fmi3"):
            for model in INPUTS:
                for (a_dir, a_name), (b_dir, b_name) in (((old, "old"), (new, "new")),
                                                         ((new, "new"), (old, "old"))):
                    mda, a = instance(str(a_dir / fmi / f"{model}.fmu"), fmi, tmp)
                    mdb, b = instance(str(b_dir / fmi / f"{model}.fmu"), fmi, tmp)
                    start(mda, a, fmi, model)
                    steps(a, 0.0, 50)
                    st = a.getFMUState() if fmi == "fmi3" else a.getFMUstate()
                    blob = (a.serializeFMUState(st) if fmi == "fmi3" else a.serializeFMUstate(st))
                    sb = (b.deserializeFMUState(blob) if fmi == "fmi3" else b.deSerializeFMUstate(blob))
                    b.setFMUState(sb) if fmi == "fmi3" else b.setFMUstate(sb)
                    steps(a, 0.05, 50)
                    steps(b, 0.05, 50)
                    ra, rb = reals(mda, a, fmi), reals(mdb, b, fmi)
                    common = sorted(set(ra) & set(rb))  # a variable may change type
                    same = all(np.float64(ra[n]).tobytes() == np.float64(rb[n]).tobytes()
                               for n in common)
                    failures += not same
                    print(f"{fmi} {model:12s} {a_name} -> {b_name}: {len(blob)} bytes, "
                          f"{len(common)} variables {'bit-identical' if same else 'DIFFERENT'}")
                    for s in (a, b):
                        s.terminate()
                        s.freeInstance()
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    sys.exit(1 if failures else 0)


if __name__ == "__main__":
    main()
