"""Runs an FMU over a lengths table with the project's co-simulation master."""

import math
import numbers
import warnings
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

import numpy as np

from ._native_loader import native


def _pandas():
    # Imported on use: `import hillmuscle.opensim_data` (the gait workflow's venv has no
    # pandas) must not need it.
    import pandas

    return pandas

TENDON = {"elastic": 1, "rigid": 2}
# Recorded per muscle when the FMU has them: the outputs and the main locals.
RECORD = [
    "tendonForce", "muscleLength", "tendonLength", "muscleVelocity", "tendonVelocity",
    "activeForce", "passiveForce", "dampingForce", "muscleActivation", "pennationAngle",
    "totalLength", "totalLengthRate",
]


def _model_variables(fmu):
    """The <ModelVariables> element of an FMU's modelDescription.xml, and the root."""
    try:
        with zipfile.ZipFile(fmu) as z:
            root = ET.fromstring(z.read("modelDescription.xml"))
    except (OSError, zipfile.BadZipFile, KeyError, ET.ParseError) as e:
        raise ValueError(f"{fmu}: not an FMU with a readable modelDescription.xml ({e})") from None
    mv = root.find("ModelVariables")
    if mv is None:
        raise ValueError(f"{fmu}: modelDescription.xml has no ModelVariables")
    return root, mv


def fmu_variables(fmu):
    """(fmiVersion, {variable name: causality}) of an FMU's modelDescription.xml."""
    root, mv = _model_variables(fmu)
    variables = {v.get("name"): v.get("causality", "local") for v in mv if v.get("name")}
    return root.get("fmiVersion", ""), variables


def _start(v):
    """A variable's numeric start value (FMI 3: on the variable; FMI 2: on its type
    element), or None."""
    start = v.get("start")
    if start is None:
        start = next((c.get("start") for c in v if c.get("start") is not None), None)
    try:
        return None if start is None else float(start)
    except ValueError:
        return None


def muscle_parameters(fmu):
    """The parameters of every muscle of a HillMuscle FMU, as its modelDescription.xml
    gives them (start values): one row per muscle (``HillMuscle`` for the single FMU),
    one column per parameter (``maxIsometricForce``, ``optimalMuscleLength``,
    ``tendonSlackLength``, ``pennationAngleAtOptimal``, ...; enumerations as their
    integer values).

    Raises FileNotFoundError for a missing file, ValueError for a file that is no
    HillMuscle FMU.
    """
    fmu = Path(fmu)
    if not fmu.is_file():
        raise FileNotFoundError(f"muscle_parameters: no FMU file {str(fmu)!r}")
    _, mv = _model_variables(fmu)
    causality = {v.get("name"): v.get("causality", "local") for v in mv}
    prefixes = fmu_muscles(causality)
    rows = {}
    for v in mv:
        name = v.get("name", "")
        if causality[name] != "parameter":
            continue
        p = next((p for p in prefixes if p and name.startswith(p)), "")
        if p == "" and prefixes != [""]:
            continue
        value = _start(v)
        if value is not None:
            rows.setdefault(_label(p), {})[name[len(p):]] = value
    return _pandas().DataFrame.from_dict(rows, orient="index")


def fmu_muscles(variables):
    """The variable-name prefixes of the FMU's muscles: ``"<muscle>."`` for each input
    ``<muscle>.totalLength`` of a set FMU, ``""`` for the single HillMuscle FMU."""
    prefixes = [
        n[: -len("totalLength")]
        for n, c in variables.items()
        if c == "input" and (n == "totalLength" or n.endswith(".totalLength"))
    ]
    if not prefixes:
        raise ValueError("the FMU has no totalLength input: not a HillMuscle FMU")
    return prefixes


def _label(prefix):
    return prefix[:-1] if prefix else "HillMuscle"


def _column(frame, name, what):
    try:
        x = np.asarray(frame[name], dtype=np.float64)
    except (TypeError, ValueError) as e:
        raise ValueError(f"{what}: column {name!r} is not numeric ({e})") from None
    if x.ndim != 1:
        raise ValueError(f"{what}: column {name!r} is not one-dimensional")
    return x


def _lengths_table(lengths, prefixes):
    """(time, names, columns) of the length inputs; a ValueError naming every muscle
    of the FMU that has no totalLength/totalLengthRate column."""
    if not hasattr(lengths, "__getitem__") or not hasattr(lengths, "keys"):
        raise ValueError("lengths: a pandas.DataFrame (or a dict of columns) with a time column")
    keys = set(lengths.keys())
    if "time" not in keys:
        raise ValueError("lengths: no 'time' column")
    missing = [
        _label(p) for p in prefixes
        if f"{p}totalLength" not in keys or f"{p}totalLengthRate" not in keys
    ]
    if missing:
        need = "'totalLength' and 'totalLengthRate'" if prefixes == [""] else (
            "'<muscle>.totalLength' and '<muscle>.totalLengthRate'")
        raise ValueError(
            f"lengths: no {need} columns for muscle(s) {missing} of the FMU "
            f"(the table's columns: {sorted(map(str, keys))[:20]})"
        )
    time = _column(lengths, "time", "lengths")
    names, columns = [], []
    for p in prefixes:
        for v in ("totalLength", "totalLengthRate"):
            names.append(p + v)
            columns.append(_column(lengths, p + v, "lengths"))
    return time, names, columns


def _drive_values(value, prefixes, time, what):
    """{prefix: array on `time`} from a number, a 1-D array on `time`, or a dict per
    muscle of numbers or arrays."""
    def one(v, label):
        if isinstance(v, numbers.Real) and not isinstance(v, bool):
            return np.full(len(time), float(v))
        x = np.asarray(v, dtype=np.float64)
        if x.shape != time.shape:
            raise ValueError(
                f"{what} of {label}: {x.shape[0] if x.ndim else 'a scalar'} values for "
                f"{len(time)} times of the lengths table"
            )
        return x

    if isinstance(value, dict):
        by_name = {_label(p): p for p in prefixes}
        unknown = [k for k in value if k not in by_name]
        absent = [m for m in by_name if m not in value]
        if unknown or absent:
            raise ValueError(
                f"{what}: the dict must name every muscle of the FMU once; "
                f"missing {absent}, unknown {unknown}"
            )
        return {by_name[k]: one(v, k) for k, v in value.items()}
    x = one(value, "every muscle")
    return {p: x for p in prefixes}


def _drive_frame(frame, prefixes, what):
    """(time, {prefix: array}) from a DataFrame with a time column and one column per
    muscle, named ``<muscle>`` or ``<muscle>.<what>`` (``<what>`` for the single FMU)."""
    if "time" not in frame.columns:
        raise ValueError(f"{what}: a DataFrame needs a 'time' column")
    out, absent = {}, []
    for p in prefixes:
        names = [f"{p}{what}"] + ([p[:-1]] if p else [])
        found = [n for n in names if n in frame.columns]
        if not found:
            absent.append(_label(p))
            continue
        out[p] = _column(frame, found[0], what)
    if absent:
        raise ValueError(f"{what}: no column for muscle(s) {absent} of the FMU")
    return _column(frame, "time", what), out


def _drive_table(value, prefixes, time, what):
    """The activation or excitation input table (time, names, columns), values in [0, 1]."""
    if isinstance(value, _pandas().DataFrame):
        t, cols = _drive_frame(value, prefixes, what)
    else:
        t, cols = time, _drive_values(value, prefixes, time, what)
    for p, x in cols.items():
        bad = ~((x >= 0.0) & (x <= 1.0))
        if bad.any():
            k = int(np.argmax(bad))
            raise ValueError(f"{what} of {_label(p)}: {x[k]} at row {k} is outside [0, 1]")
    return t, [p + what for p in cols], list(cols.values())


def _f64(x):
    return np.ascontiguousarray(x, dtype=np.float64).tobytes()


def simulate(
    fmu, lengths, activation=None, excitation=None, tendon="elastic", step=1e-3,
    parameters=None,
):
    """Runs a HillMuscle FMU (the single FMU or a set FMU) over a table of musculotendon
    lengths and rates with the project's co-simulation master (tools/cosim's Rust
    ``harness``, which every experiment of the project uses).

    Coupling: a fixed communication step `step` from the table's first to its last time.
    At every communication point ``t_k`` (and in initialization mode at ``t0``, where the
    FMU starts from the static equilibrium) each input is set to its table's linear
    interpolation at ``t_k``: ``totalLength`` and ``totalLengthRate`` from `lengths` (the
    rate always from the table, never estimated), and the activation or excitation.
    Inside the step the FMU holds ``L(t) = L(t_k) + dL/dt(t_k) (t - t_k)`` (first-order
    hold) and the activation or excitation constant.

    Parameters
    ----------
    fmu : str or os.PathLike
        A HillMuscle FMU, FMI 2.0 or 3.0 (:func:`single_fmu`, :func:`package_set`).
    lengths : pandas.DataFrame
        ``time`` (s, increasing) and, per muscle of the FMU, ``<muscle>.totalLength`` (m)
        and ``<muscle>.totalLengthRate`` (m/s); ``totalLength``, ``totalLengthRate`` for
        the single FMU (no prefix). Columns of other muscles are ignored.
    activation : float, array, dict or pandas.DataFrame
        The activation in [0, 1] (activation dynamics off): a number for every muscle, an
        array on the lengths' times, a dict ``{muscle: number or array}`` naming every
        muscle, or a DataFrame with ``time`` and one column per muscle (``<muscle>`` or
        ``<muscle>.activation``; ``activation`` for the single FMU) on its own times
        (held beyond them; the run spans the lengths' times).
    excitation : same forms as `activation`
        The excitation in [0, 1], activation dynamics on. Exactly one of the two.
    tendon : str
        ``"elastic"`` or ``"rigid"`` (``tendonModel`` 1 or 2).
    step : float
        The communication step (s).
    parameters : dict, optional
        Start values by name, ``{"soleus_r.maxIsometricForce": 3000}``.

    Returns
    -------
    pandas.DataFrame
        ``time``, then per muscle ``<muscle>.tendonForce``, ``.muscleLength``,
        ``.tendonLength``, ``.muscleVelocity``, ``.tendonVelocity``, ``.activeForce``,
        ``.passiveForce``, ``.dampingForce``, ``.muscleActivation``, ``.pennationAngle``,
        ``.totalLength``, ``.totalLengthRate`` (no prefix for the single FMU).

    Raises
    ------
    FileNotFoundError
        No file `fmu`.
    ValueError
        A bad tendon, step or parameter; lengths without some muscle's columns (all
        named); activations outside [0, 1]; an FMU that is no HillMuscle FMU.
    RuntimeError
        An FMU call failed (with the FMU's log; its warnings are RuntimeWarnings).
    """
    fmu = Path(fmu)
    if not fmu.is_file():
        raise FileNotFoundError(f"simulate: no FMU file {str(fmu)!r}")
    if tendon not in TENDON:
        raise ValueError(f"simulate: tendon={tendon!r}: 'elastic' or 'rigid'")
    if not (isinstance(step, numbers.Real) and math.isfinite(step) and step > 0):
        raise ValueError(f"simulate: step={step!r} must be a positive number of seconds")
    if (activation is None) == (excitation is None):
        raise ValueError(
            "simulate: give exactly one of activation= (activation dynamics off) and "
            "excitation= (first-order activation dynamics)"
        )
    tables, starts, record = _run_inputs(fmu, lengths, activation, excitation, tendon,
                                         parameters)
    out_names, out_time, out_columns, log = native().simulate(
        str(fmu), tables, starts, float(step), record
    )
    for line in log:
        warnings.warn(f"{fmu.name}: {line}", RuntimeWarning, stacklevel=2)
    data = {"time": np.frombuffer(out_time, dtype=np.float64)}
    for n, c in zip(out_names, out_columns):
        data[n] = np.frombuffer(c, dtype=np.float64)
    return _pandas().DataFrame(data)


def _run_inputs(fmu, lengths, activation, excitation, tendon, parameters):
    """The native run's input tables, start values and recorded variables."""
    _, variables = fmu_variables(fmu)
    prefixes = fmu_muscles(variables)
    time, names, columns = _lengths_table(lengths, prefixes)
    what = "activation" if excitation is None else "excitation"
    drive = activation if excitation is None else excitation
    dt, dnames, dcolumns = _drive_table(drive, prefixes, time, what)
    tables = [(_f64(time), names, [_f64(c) for c in columns]),
              (_f64(dt), dnames, [_f64(c) for c in dcolumns])]
    starts = []
    for p in prefixes:
        starts.append((p + "tendonModel", str(TENDON[tendon])))
        starts.append((p + "activationDynamics", "1" if excitation is None else "2"))
    for k, v in (parameters or {}).items():
        if k not in variables:
            raise ValueError(f"simulate: parameters: the FMU has no variable {k!r}")
        starts.append((k, str(v)))
    record = [p + r for p in prefixes for r in RECORD if p + r in variables]
    return tables, starts, record
