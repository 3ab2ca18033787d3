"""The HillMuscle FMU and muscle-set FMUs."""

import hashlib
import os
import tempfile
import warnings
from pathlib import Path

from ._native_loader import native

_VERSIONS = (2, 3)


def _check_version(fmi_version):
    if fmi_version not in _VERSIONS or isinstance(fmi_version, bool):
        raise ValueError(f"fmi_version={fmi_version!r}: 2 or 3")
    return int(fmi_version)


def cache_dir():
    """Where :func:`single_fmu` writes the FMU: ``$HILLMUSCLE_CACHE_DIR``, else
    ``$XDG_CACHE_HOME/hillmuscle``, else ``~/.cache/hillmuscle``."""
    if os.environ.get("HILLMUSCLE_CACHE_DIR"):
        return Path(os.environ["HILLMUSCLE_CACHE_DIR"])
    base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(base) / "hillmuscle"


def _write_once(path, data):
    """Writes `data` to `path` unless it already holds exactly these bytes (atomic:
    a temporary file in the same folder, then a rename)."""
    if path.is_file() and path.read_bytes() == data:
        return
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=path.name, suffix=".part")
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def single_fmu(fmi_version=2):
    """The HillMuscle FMU (one musculotendon unit, the brachialis of the thesis by
    default) for FMI 2.0 or 3.0 Co-Simulation (and Model Exchange).

    The FMU's bytes are embedded in the extension (exactly what ``cargo run --release -p
    package`` wrote when the wheel was built); the first call writes them to
    ``<cache>/python/<version>-<hash>/fmi<N>/HillMuscle.fmu`` (see :func:`cache_dir`) and
    later calls return the same file (rewritten if it was changed).

    Parameters
    ----------
    fmi_version : int
        2 or 3.

    Returns
    -------
    pathlib.Path
        The .fmu file. Its variables have no muscle prefix (``totalLength``,
        ``tendonForce``, ...).
    """
    v = _check_version(fmi_version)
    data = native().single_fmu_bytes(v)
    from . import __version__

    tag = f"{__version__}-{hashlib.sha256(data).hexdigest()[:16]}"
    path = cache_dir() / "python" / tag / f"fmi{v}" / "HillMuscle.fmu"
    _write_once(path, data)
    return path


def package_set(
    model, name=None, out_dir=".", fmi_version=2, force_velocity="eccentric-saturating",
    skip_unsupported=False, verbose=False,
):
    """Packages a muscle-set FMU: every muscle of an OpenSim model (.osim) or a TOML
    muscle table as one HillMuscle unit, all in one FMU.

    This is the package tool's ``--muscles FILE --name ID`` (``cargo run --release -p
    package``), with the same Rust functions: the set's modelDescription.xml (the set's
    own variables plus each muscle's ``<muscle>.<variable>``), its HTML documentation (the
    mapping report) and ``resources/muscles.toml`` around the prebuilt set library, which
    reads the muscles at instantiation. No compiler runs; it takes about a second.

    Parameters
    ----------
    model : str or os.PathLike
        An OpenSim model (``.osim``; Thelen2003Muscle, Millard2012EquilibriumMuscle, ...)
        or a TOML muscle table (docs/muscle-set.md).
    name : str, optional
        The FMU's model identifier (a C identifier); default: the file's stem made one
        (``my-leg.osim`` -> ``my_leg``).
    out_dir : str or os.PathLike
        Folder of the FMU (created if needed); the file is ``out_dir/<name>.fmu``.
    fmi_version : int
        2 or 3.
    force_velocity : str
        ``"eccentric-saturating"`` (law 2, with the OpenSim model's eccentric plateau,
        curvature and damping; the default) or ``"thesis"`` (law 1); the package tool's
        ``--force-velocity``. A TOML table carries its own law.
    skip_unsupported : bool
        Leave the muscles of unsupported OpenSim classes out of the set (a warning lists
        them) instead of refusing the model (the package tool's ``--skip-unsupported``).
        Forces that are no muscles are never in a set; a warning lists them too.
    verbose : bool
        Print the mapping report (how each OpenSim parameter was mapped).

    Returns
    -------
    pathlib.Path
        The .fmu file.

    Raises
    ------
    FileNotFoundError
        `model` does not exist.
    ValueError
        A bad name, version or law, or a model the packager refuses (the message says why,
        e.g. an unsupported muscle class).
    """
    model = Path(model)
    if not model.is_file():
        raise FileNotFoundError(f"package_set: no muscle file {str(model)!r}")
    v = _check_version(fmi_version)
    if name is not None and not isinstance(name, str):
        raise ValueError(f"package_set: name={name!r} is not a string")
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    try:
        path, _muscles, report, skipped = native().package_set(
            str(model), name, str(out), v, str(force_velocity), bool(skip_unsupported)
        )
    except ValueError as e:
        if "--skip-unsupported" not in str(e):
            raise
        raise ValueError(f"{e} (here: package_set(..., skip_unsupported=True))") from None
    if skipped:
        warnings.warn(f"package_set: {skipped.rstrip()}", UserWarning, stacklevel=2)
    if verbose:
        print(report)
    return Path(path)
