"""Run one SSP package in an external master and write the recorded outputs as JSON
{"time": [...], "instance.variable": [...]} (tests/python/test_ssp.py, docs/ssp.md).

    python run_ssp.py MASTER FILE.ssp H STOP TABLES.json OUTPUTS.json OUT.json
    MASTER = ecos | libcosim | fmpy

TABLES.json: {"time": [...], "instance.variable": [...]} -- the package's CSV input
tables, which SSP 1.0 cannot express as a signal source (docs/ssp.md): every master sets
them at each communication point t before the step, sampled as cosim samples them
(linear interpolation, the later of two rows at one time, held outside).

Every row is the state at the END of a step of length H from t_k = k H (k = 0, 1, ...):
"time" holds t_k + H. Run in a subprocess so that a native crash fails one test.
"""

from __future__ import annotations

import bisect
import json
import sys
import tempfile
import zipfile
from pathlib import Path


class Tables:
    def __init__(self, d: dict):
        self.t = d.get("time", [])
        self.cols = {k: v for k, v in d.items() if k != "time"}

    def at(self, t: float) -> dict:
        """cosim's Table::value: linear, the later row at a jump, held outside."""
        out, ts = {}, self.t
        for k, y in self.cols.items():
            if len(ts) == 1 or t <= ts[0]:
                out[k] = y[0]
            elif t >= ts[-1]:
                out[k] = y[-1]
            else:
                i = bisect.bisect_right(ts, t) - 1
                t0, t1 = ts[i], ts[i + 1]
                out[k] = y[i + 1] if t1 <= t0 else y[i] + (t - t0) / (t1 - t0) * (y[i + 1] - y[i])
        return out


def ssd_name(ssp: str) -> str:
    from lxml import etree
    with zipfile.ZipFile(ssp) as z:
        return etree.fromstring(z.read("SystemStructure.ssd")).get("name")


def run_ecos(ssp, h, n, tables, outputs):
    from ecospy import EcosLib, EcosSimulation
    EcosLib.set_log_level("err")
    ident = lambda name: "::".join(name.split(".", 1))  # noqa: E731
    rows = {k: [] for k in ["time"] + outputs}
    with EcosSimulation(ssp_path=ssp, step_size=h) as sim:
        # ecos applies a parameter set by name: all components' sets carry the system's.
        if not sim.init(0.0, ssd_name(ssp)):
            raise RuntimeError("ecos init: " + EcosLib.get_last_error())
        for k in range(n):
            for name, v in tables.at(k * h).items():
                sim.set_real(ident(name), v)
            sim.step()
            rows["time"].append((k + 1) * h)
            for o in outputs:
                rows[o].append(sim.get_real(ident(o)))
        sim.terminate()
    return rows


def run_libcosim(ssp, h, n, tables, outputs):
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimManipulator import CosimManipulator
    from libcosimpy.CosimObserver import CosimObserver
    log_output_level(CosimLogLevel.ERROR)
    step_ns = round(h * 1e9)
    ex = CosimExecution.from_ssp_file(ssp_path=ssp, step_size=step_ns)
    refs = {}
    for info in ex.slave_infos():
        i = info.index
        for v in ex.slave_variables(i):
            refs[f"{info.name.decode()}.{v.name.decode()}"] = (i, v.reference)
    manip = CosimManipulator.create_override()
    ex.add_manipulator(manipulator=manip)
    obs = CosimObserver.create_last_value()
    ex.add_observer(observer=obs)
    rows = {k: [] for k in ["time"] + outputs}
    for k in range(n):
        for name, v in tables.at(k * h).items():
            i, r = refs[name]
            manip.slave_real_values(i, [r], [float(v)])
        if not ex.step():
            raise RuntimeError(f"libcosim step {k} failed")
        rows["time"].append((k + 1) * h)
        for o in outputs:
            i, r = refs[o]
            rows[o].append(obs.last_real_values(slave_index=i, variable_references=[r])[0])
    return rows


def run_fmpy(ssp, h, n, tables, outputs):
    """fmpy.ssp.simulate_ssp with four adapters: the parameter sets bound to components
    are merged into the one set it takes, and applied to the component whose name is
    the parameter's prefix up to the dot (fmpy matches the bare prefix: component a0
    would take a05's parameters); the table inputs are set on the component
    before its doStep (it feeds only system-level inputs); before the first step the
    connected inputs get the sources' initial values (fmpy starts every connector at
    0.0, and HillMuscle refuses totalLength = 0)."""
    import fmpy.ssp.simulation as sim
    from fmpy.ssp.ssd import ParameterSet, find_components, read_ssd

    ssd = read_ssd(ssp, validate=True)
    merged = ParameterSet(name="all")
    for c in find_components(ssd.system):
        for b in c.parameterBindings:
            for ps in b.parameterValues:
                for p in ps.parameters:
                    p.name = f"{c.name}.{p.name}"
                    merged.parameters.append(p)
    original, get_connections, set_parameters = sim.do_step, sim.get_connections, \
        sim.set_parameters

    def parameters(component, parameter_set):
        for p in parameter_set.parameters:
            inst, var = p.name.split(".", 1)
            if inst == component.name:
                sim.set_value(component, var, p.value)
    links, started = [], []

    def connections(system):
        links.extend(get_connections(system))
        return links

    def do_step(component, time, step_size):
        if not started:
            started.append(True)
            for a, b in links:
                b.value = sim.get_value(a.parent, a.name)
        for name, v in tables.at(time).items():
            inst, var = name.split(".", 1)
            if inst == component.name:
                sim.set_value(component, var, v)
        original(component, time, step_size)

    sim.do_step, sim.get_connections, sim.set_parameters = do_step, connections, parameters
    try:
        # the stop time half a step early: fmpy adds up its time and could take one more
        r = sim.simulate_ssp(ssp, stop_time=(n - 0.5) * h, step_size=h, parameter_set=merged)
    finally:
        sim.do_step, sim.get_connections = original, get_connections
        sim.set_parameters = set_parameters
    # fmpy's row k holds time t_k and the values after the step from t_k
    rows = {"time": [float(t) + h for t in r["time"]]}
    for o in outputs:
        rows[o] = [float(x) for x in r[o]]
    return rows


MASTERS = {"ecos": run_ecos, "libcosim": run_libcosim, "fmpy": run_fmpy}


def main(argv):
    master, ssp, h, stop, tables, outputs, out = argv[1:8]
    h, stop = float(h), float(stop)
    n = round(stop / h)
    rows = MASTERS[master](ssp, h, n, Tables(json.loads(Path(tables).read_text())),
                           json.loads(Path(outputs).read_text()))
    Path(out).write_text(json.dumps(rows))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
