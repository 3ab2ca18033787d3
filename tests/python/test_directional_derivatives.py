"""Directional (and FMI 3 adjoint) derivatives of the FMU against two independent
references: the hand-derived partials of tests/python/reference.py (me_jacobian,
cs_jacobian) and central finite differences through the FMU's own set/get of the knowns
(SetContinuousStates for the states, SetReal for the inputs).

Model Exchange: unknowns tendonForce, muscleLength, tendonLength, muscleActivation,
muscleVelocity (= der(muscleLength)), activationRate (= der(activationState)); knowns the
four inputs and the two states. Co-Simulation: the outputs with respect to the inputs at
the current state. Random states in the smooth part of the laws (away from LT = LTs,
LM = LMopt, u = a and the regularised regions), both tendon models, both activation
modes, the default (brachialis) and a random muscle, FMI 2 and FMI 3.

Error metric per (unknown, known) entry: |J_fmu - J_ref| / max(|J_ref|, 1e-9 s), with s
the entry's natural scale (F0, LMopt, vmax, 1/tau_act over LMopt, vmax, 1), so that a
structural zero is checked absolutely. Limits: 1e-8 against the analytic partials (both
are closed forms: round-off and cancellation only), 2e-5 against central differences
(truncation (h/l)^2/6 with h = 1e-4 of the tendon's stretch at F0 for lengths, plus
round-off). The table of the worst errors is printed at the end of the module."""

from __future__ import annotations

from collections import defaultdict

import numpy as np
import pytest
from fmpy.fmi1 import FMICallException

import cases
import hillfmu
import hillme
import reference as R

LIMIT_ANALYTIC = 1e-11
LIMIT_FD = 1e-6
N_STATES = 6

_table = defaultdict(lambda: [0.0, 0.0])  # (iface, unknown, known) -> [vs analytic, vs FD]
_zero = defaultdict(float)  # iface -> max scaled |J_fmu| where the reference is 0


@pytest.fixture(scope="module", autouse=True)
def error_table(request, figures):
    yield
    if not _table:
        return
    lines = ["", "directional derivatives: max relative error per (unknown, known) "
             "over states, modes, muscles and FMI versions",
             f"{'interface':6s} {'unknown':17s} {'known':16s} {'vs analytic':>12s} {'vs FD':>10s}"]
    for (iface, u, k), (ea, ef) in sorted(_table.items()):
        lines.append(f"{iface:6s} {u:17s} {k:16s} {ea:12.2e} {ef:10.2e}")
    for iface, z in sorted(_zero.items()):
        lines.append(f"{iface}: structural zeros (reference 0): max scaled |J_fmu| = {z:.1e}")
    text = "\n".join(lines)
    figures_table = {f"{i}/{u}/{k}": dict(vs_analytic=ea, vs_fd=ef)
                     for (i, u, k), (ea, ef) in _table.items()}
    figures["directional-derivative-errors"] = figures_table
    capman = request.config.pluginmanager.get_plugin("capturemanager")
    if capman is not None:  # past pytest's output capture, so that -q shows it too
        with capman.global_and_fixture_disabled():
            print(text)
    else:
        print(text)


def _scales(p: R.Params):
    tau = p.tau_act
    s = dict(tendonForce=p.F0, muscleLength=p.LMopt, tendonLength=p.LMopt,
             muscleActivation=1.0, muscleVelocity=p.vmax, activationRate=1.0 / tau,
             totalLength=p.LMopt, totalLengthRate=p.vmax, activation=1.0, excitation=1.0,
             activationState=1.0)
    return s


def _steps(p: R.Params):
    """Central-difference steps per known."""
    m = R.Muscle(p)
    dl = 1e-4 * (m.LT0 - p.LTs)
    return dict(totalLength=dl, muscleLength=dl, totalLengthRate=1e-5 * m.beta,
                activation=1e-6, excitation=1e-6, activationState=1e-6)


def _rel(got, want, unknowns, knowns, p):
    s = _scales(p)
    floor = np.array([[1e-9 * s[u] / s[k] for k in knowns] for u in unknowns])
    return np.abs(got - want) / np.maximum(np.abs(want), floor)


def _record(iface, unknowns, knowns, J, J_ref, J_fd, p):
    ea = _rel(J, J_ref, unknowns, knowns, p)
    ef = _rel(J, J_fd, unknowns, knowns, p)
    s = _scales(p)
    for i, u in enumerate(unknowns):
        for j, k in enumerate(knowns):
            if J_ref[i, j] == 0.0:
                _zero[iface] = max(_zero[iface], abs(J[i, j]) * s[k] / s[u])
                continue
            e = _table[iface, u, k]
            e[0] = max(e[0], float(ea[i, j]))
            e[1] = max(e[1], float(ef[i, j]))
    return float(ea.max()), float(ef.max())


def _muscles(path):
    p0 = cases.base_params(path)
    return {"default": p0, "random4": R.random_params(4, p0)}


def _random_state(p, rng, tendon, dynamics):
    """(x, inputs) in the smooth, unregularised part of the laws."""
    m = R.Muscle(p)
    while True:
        lam = rng.choice([rng.uniform(0.75, 0.97), rng.uniform(1.03, 1.3)])
        LM = lam * p.LMopt
        a = rng.uniform(0.1, 0.95)
        aS = rng.uniform(0.1, 0.95)
        u = rng.uniform(0.02, 0.98)
        if abs(u - aS) < 0.05:
            continue
        v = rng.uniform(-0.3 * p.vmax, 0.5 * m.beta)
        L = LM + p.LTs * (1 + rng.uniform(0.1, 1.2) * p.eps0) if tendon == 1 else LM + p.LTs
        inputs = dict(totalLength=L, totalLengthRate=v, activation=a, excitation=u)
        try:
            vals = R.me_values(m, (LM, aS), inputs, tendon, dynamics)
            R.me_jacobian(m, (LM, aS), inputs, tendon, dynamics)
        except R.SingularRegion:
            continue
        if vals["tendonForce"] < 0.02 * p.F0:
            continue
        return (LM, aS), inputs


def _params(p, tendon, dynamics):
    return dict(p.fmu_values(), **p.activation_values(), tendonModel=tendon,
                activationDynamics=dynamics)


def _me_fd(inst, x, inputs, p):
    """Central differences of the ME unknowns through SetContinuousStates / SetReal."""
    h = _steps(p)
    J = np.empty((len(R.ME_UNKNOWNS), len(R.ME_KNOWNS)))

    def unknowns():
        v = inst.get(*R.ME_UNKNOWNS)
        return np.array([v[n] for n in R.ME_UNKNOWNS])

    for j, k in enumerate(R.ME_KNOWNS):
        col = []
        for sgn in (1.0, -1.0):
            if k in R.ME_STATES:
                xx = list(x)
                xx[R.ME_STATES.index(k)] += sgn * h[k]
                inst.set_states(xx)
            else:
                inst.set(**{k: inputs[k] + sgn * h[k]})
            col.append(unknowns())
            inst.set_states(x)
            inst.set(**inputs)
        J[:, j] = (col[0] - col[1]) / (2 * h[k])
    return J


@pytest.fixture
def dd_path(fmu_path):
    hillme.require_me(fmu_path)
    return hillme.require_directional(fmu_path, "ModelExchange")


@pytest.mark.parametrize("tendon", [1, 2])
@pytest.mark.parametrize("dynamics", [1, 2])
def test_model_exchange_jacobian(dd_path, tendon, dynamics, figures):
    worst = [0.0, 0.0]
    for label, p in _muscles(dd_path).items():
        m = R.Muscle(p)
        rng = np.random.default_rng(11 * tendon + dynamics)
        with hillme.MEInstance(dd_path, logging_on=True) as inst:
            inst.initialize(_params(p, tendon, dynamics),
                            dict(totalLength=p.LMopt + p.LTs, activation=0.5, excitation=0.5))
            for i in range(N_STATES):
                x, inputs = _random_state(p, rng, tendon, dynamics)
                inst.set_time(0.01 * (i + 1))
                inst.set_states(x)
                inst.set(**inputs)
                before = hillme.bits(np.concatenate([inst.states(), inst.derivatives()]))
                J = inst.jacobian(R.ME_UNKNOWNS, R.ME_KNOWNS)
                after = hillme.bits(np.concatenate([inst.states(), inst.derivatives()]))
                assert before == after, "getDirectionalDerivative changed the instance"
                J_ref = R.me_jacobian(m, x, inputs, tendon, dynamics)
                J_fd = _me_fd(inst, x, inputs, p)
                ea, ef = _record("ME", R.ME_UNKNOWNS, R.ME_KNOWNS, J, J_ref, J_fd, p)
                worst = [max(worst[0], ea), max(worst[1], ef)]
                assert ea <= LIMIT_ANALYTIC and ef <= LIMIT_FD, (
                    f"{label} tendon {tendon} dynamics {dynamics} x = {x}, inputs = {inputs}:\n"
                    f"FMU\n{J}\nanalytic\n{J_ref}\nFD\n{J_fd}")
                # a subset, in another order, with a seed combining two knowns
                unk = ["activationRate", "tendonForce", "muscleVelocity"]
                kn = ["activationState", "totalLength"]
                d = inst.directional(unk, kn, [0.3, -2.0])
                iu = [R.ME_UNKNOWNS.index(n) for n in unk]
                ik = [R.ME_KNOWNS.index(n) for n in kn]
                assert np.allclose(d, J[np.ix_(iu, ik)] @ [0.3, -2.0], rtol=1e-12,
                                   atol=1e-12 * p.F0 / p.LMopt)
    key = f"{'fmi2' if 'fmi2' in dd_path else 'fmi3'}/dd-ME/tendon{tendon}-dyn{dynamics}"
    figures[key] = dict(max_rel_vs_analytic=worst[0], max_rel_vs_fd=worst[1])
    print(f"\n{key}: max rel error vs analytic {worst[0]:.2e}, vs FD {worst[1]:.2e}")


@pytest.fixture
def cs_dd_path(fmu_path):
    return hillme.require_directional(fmu_path, "CoSimulation")


@pytest.mark.parametrize("tendon", [1, 2])
@pytest.mark.parametrize("dynamics", [1, 2])
def test_co_simulation_jacobian(cs_dd_path, tendon, dynamics, figures):
    worst = [0.0, 0.0]
    for label, p in _muscles(cs_dd_path).items():
        m = R.Muscle(p)
        h = _steps(p)
        rng = np.random.default_rng(5 * tendon + dynamics)
        with hillfmu.Instance(cs_dd_path, logging_on=True) as inst:
            inst.initialize(dict(_params(p, tendon, dynamics), relativeTolerance=1e-10),
                            dict(totalLength=p.LMopt + p.LTs, activation=0.4, excitation=0.4))
            for i in range(N_STATES):
                # move the state: a few steps at other inputs
                _, drive = _random_state(p, rng, tendon, dynamics)
                inst.set(**drive)
                for j in range(3):
                    inst.do_step(0.003 * (3 * i + j), 0.003)
                lm = inst.get("muscleLength")["muscleLength"]
                aS = inst.get("muscleActivation")["muscleActivation"]
                x, inputs = _random_state(p, rng, tendon, dynamics)
                if tendon == 1:  # the state LM is what it is: inputs around it
                    inputs["totalLength"] = lm + (inputs["totalLength"] - x[0])
                    try:
                        R.velocity_partials(m, lm, inputs["totalLength"], inputs["activation"])
                    except R.SingularRegion:
                        continue
                inst.set(**inputs)
                if tendon == 2:
                    lm = inst.get("muscleLength")["muscleLength"]
                    assert lm == pytest.approx(inputs["totalLength"] - p.LTs, abs=1e-15)
                if dynamics == 2:
                    a_now = inst.get("muscleActivation")["muscleActivation"]
                    assert a_now == aS
                out0 = hillme.bits(list(inst.outputs().values()))
                J = hillme.jacobian(inst, R.CS_UNKNOWNS, R.CS_KNOWNS)
                assert hillme.bits(list(inst.outputs().values())) == out0
                try:
                    J_ref = R.cs_jacobian(m, lm, aS, inputs, tendon, dynamics)
                except R.SingularRegion:
                    continue
                J_fd = np.empty_like(J)
                for j, k in enumerate(R.CS_KNOWNS):
                    col = []
                    for sgn in (1.0, -1.0):
                        inst.set(**{k: inputs[k] + sgn * h[k]})
                        v = inst.get(*R.CS_UNKNOWNS)
                        col.append(np.array([v[n] for n in R.CS_UNKNOWNS]))
                        inst.set(**inputs)
                    J_fd[:, j] = (col[0] - col[1]) / (2 * h[k])
                ea, ef = _record("CS", R.CS_UNKNOWNS, R.CS_KNOWNS, J, J_ref, J_fd, p)
                worst = [max(worst[0], ea), max(worst[1], ef)]
                assert ea <= LIMIT_ANALYTIC and ef <= LIMIT_FD, (
                    f"{label} tendon {tendon} dynamics {dynamics} LM = {lm}, a = {aS}, "
                    f"inputs = {inputs}:\nFMU\n{J}\nanalytic\n{J_ref}\nFD\n{J_fd}")
    key = f"{'fmi2' if 'fmi2' in cs_dd_path else 'fmi3'}/dd-CS/tendon{tendon}-dyn{dynamics}"
    figures[key] = dict(max_rel_vs_analytic=worst[0], max_rel_vs_fd=worst[1])
    print(f"\n{key}: max rel error vs analytic {worst[0]:.2e}, vs FD {worst[1]:.2e}")


def _check_adjoint(inst, unknowns, knowns, p, rng):
    J = hillme.jacobian(inst, unknowns, knowns)
    A = np.empty_like(J)
    for i in range(len(unknowns)):
        e = np.zeros(len(unknowns))
        e[i] = 1.0
        A[i, :] = hillme.adjoint(inst, unknowns, knowns, e)
    s = _scales(p)
    scale = np.array([[s[u] / s[k] for k in knowns] for u in unknowns])
    err = float(np.max(np.abs(A - J) / np.maximum(np.abs(J), 1e-12 * scale)))
    assert err <= 1e-13, f"adjoint rows are not the directional columns' transpose:\n{A}\n{J}"
    # random seeds: v^T (J w) = (v^T J) w
    for _ in range(3):
        v = rng.normal(size=len(unknowns))
        w = rng.normal(size=len(knowns))
        lhs = v @ hillme.directional(inst, unknowns, knowns, w)
        rhs = hillme.adjoint(inst, unknowns, knowns, v) @ w
        assert lhs == pytest.approx(rhs, rel=1e-12, abs=1e-12 * p.F0 / p.LMopt)
    return err


@pytest.mark.parametrize("tendon", [1, 2])
@pytest.mark.parametrize("dynamics", [1, 2])
def test_adjoint_is_transpose(fmi3_path, tendon, dynamics):
    hillme.require_me(fmi3_path)
    attrs = hillme.interface_attributes(fmi3_path)
    for iface in ("ModelExchange", "CoSimulation"):
        assert attrs[iface].get("providesAdjointDerivatives") == "true", iface
    p = cases.base_params(fmi3_path)
    rng = np.random.default_rng(tendon + 10 * dynamics)
    with hillme.MEInstance(fmi3_path, logging_on=True) as inst:
        inst.initialize(_params(p, tendon, dynamics), dict(totalLength=p.LMopt + p.LTs))
        for i in range(3):
            x, inputs = _random_state(p, rng, tendon, dynamics)
            inst.set_states(x)
            inst.set(**inputs)
            _check_adjoint(inst, R.ME_UNKNOWNS, R.ME_KNOWNS, p, rng)
    with hillfmu.Instance(fmi3_path, logging_on=True) as cs:
        cs.initialize(_params(p, tendon, dynamics), dict(totalLength=p.LMopt + p.LTs + 0.002,
                                                         activation=0.7, excitation=0.7))
        cs.do_step(0.0, 0.01)
        _check_adjoint(cs, R.CS_UNKNOWNS, R.CS_KNOWNS, p, rng)


def test_declared_capabilities(fmu_path):
    hillme.require_me(fmu_path)
    attrs = hillme.interface_attributes(fmu_path)
    key = ("providesDirectionalDerivative" if "fmi2" in fmu_path
           else "providesDirectionalDerivatives")
    for iface in ("ModelExchange", "CoSimulation"):
        assert attrs[iface].get(key) == "true", (iface, attrs[iface])


def test_illegal_directional_derivative_refused(dd_path):
    """An unknown value reference, or a parameter as known, is refused with a message."""
    p = cases.base_params(dd_path)
    with hillme.MEInstance(dd_path, logging_on=True) as inst:
        inst.initialize({}, dict(totalLength=p.LMopt + p.LTs, activation=0.5))
        x = inst.states()
        for unknowns, knowns, what in [([10], [9999], "9999"), ([9999], [1], "9999"),
                                       ([10], [110], "110")]:
            inst.messages.clear()
            with pytest.raises(FMICallException) as e:
                inst.fmu.getDirectionalDerivative(unknowns, knowns, [1.0])
            assert e.value.status == hillme.FMI_ERROR
            text = "\n".join(m for (st, _c, m) in inst.messages if st >= hillme.FMI_ERROR)
            assert what in text or "maxIsometricForce" in text, text
        assert hillme.bits(inst.states()) == hillme.bits(x)
        inst.derivatives()


def test_reference_partials_against_reference_differences():
    """The hand-derived partials of reference.py against central differences of the
    reference's own laws (no FMU): the reference is checked before it judges the FMU."""
    for p in (R.Params(), R.random_params(4, R.Params())):
        m = R.Muscle(p)
        h = _steps(p)
        rng = np.random.default_rng(1)
        for tendon in (1, 2):
            for dynamics in (1, 2):
                for _ in range(5):
                    x, inputs = _random_state(p, rng, tendon, dynamics)
                    J = R.me_jacobian(m, x, inputs, tendon, dynamics)
                    F = np.empty_like(J)
                    for j, k in enumerate(R.ME_KNOWNS):
                        vals = []
                        for sgn in (1.0, -1.0):
                            xx, ii = list(x), dict(inputs)
                            if k in R.ME_STATES:
                                xx[R.ME_STATES.index(k)] += sgn * h[k]
                            else:
                                ii[k] += sgn * h[k]
                            v = R.me_values(m, xx, ii, tendon, dynamics)
                            vals.append(np.array([v[n] for n in R.ME_UNKNOWNS]))
                        F[:, j] = (vals[0] - vals[1]) / (2 * h[k])
                    err = _rel(F, J, R.ME_UNKNOWNS, R.ME_KNOWNS, p).max()
                    assert err <= LIMIT_FD, (tendon, dynamics, x, inputs, J, F)


def test_muscle_set_partials(fmu_path):
    """Gait10dof18musc: each muscle's partials are HillMuscle's (analytic reference), and a
    muscle's unknowns do not depend on another muscle's knowns."""
    from conftest import FMU_DIR, _require
    path = _require(FMU_DIR / ("fmi2" if "fmi2" in fmu_path else "fmi3") / "Gait10dof18musc.fmu")
    hillme.require_me(path)
    hillme.require_directional(path, "ModelExchange")
    md = hillfmu.model_description(path)
    by = {v.name: v for v in md.modelVariables}
    names = dict(R.PARAM_NAMES, **R.ACTIVATION_PARAM_NAMES)
    muscles = ("soleus_r", "vasti_l")
    rng = np.random.default_rng(2)
    with hillme.MEInstance(path, logging_on=True) as inst:
        # the scipy reference implements the thesis' law without pennation; law 2 and
        # pennation are checked against differences in crates/hill-physics/tests
        law1 = {f"{m}.forceVelocityLaw": 1 for m in muscles}
        flat = {f"{m}.pennationAngleAtOptimal": 0.0 for m in muscles}
        inst.initialize(dict(**{f"{m}.activationDynamics": 2 for m in muscles}, **law1, **flat), {})
        x = inst.states()
        order = [d.variable.derivative.name for d in md.derivatives]
        states = {}
        for m in muscles:
            p = R.Params(**{attr: float(by[f"{m}.{n}"].start) for n, attr in names.items()})
            xs, inputs = _random_state(p, rng, 1, 2)
            states[m] = (p, xs, inputs)
            for i, s in enumerate(R.ME_STATES):
                x[order.index(f"{m}.{s}")] = xs[i]
            inst.set(**{f"{m}.{k}": v for k, v in inputs.items()})
        inst.set_states(x)
        for m in muscles:
            p, xs, inputs = states[m]
            other = [o for o in muscles if o != m][0]
            unknowns = [f"{m}.{u}" for u in R.ME_UNKNOWNS]
            J = hillme.jacobian(inst, unknowns, [f"{m}.{k}" for k in R.ME_KNOWNS])
            J_ref = R.me_jacobian(R.Muscle(p), xs, inputs, 1, 2)
            err = _rel(J, J_ref, R.ME_UNKNOWNS, R.ME_KNOWNS, p).max()
            assert err <= LIMIT_ANALYTIC, (m, err, J, J_ref)
            cross = hillme.jacobian(inst, unknowns, [f"{other}.{k}" for k in R.ME_KNOWNS])
            assert np.all(cross == 0.0), (m, other, cross)
