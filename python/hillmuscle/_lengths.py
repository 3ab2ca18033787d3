"""Musculotendon lengths from an OpenSim model and a motion (OpenSim 4.6)."""

from pathlib import Path

OPENSIM_HINT = (
    "pip install opensim==4.6 scipy (OpenSim 4.6's wheel: CPython 3.11 on manylinux "
    "x86-64), or `pip install 'hillmuscle[opensim]'`, or conda install -c opensim-org opensim"
)


def _require(module, why):
    try:
        return __import__(module)
    except ImportError as e:
        raise ModuleNotFoundError(
            f"hillmuscle.musculotendon_lengths needs the package {module!r} ({why}), "
            f"which is not installed: {OPENSIM_HINT}",
            name=module,
        ) from e


def musculotendon_lengths(model, motion, muscles=None):
    """Musculotendon lengths and lengthening speeds of a model's muscles at a motion's
    frames, computed by OpenSim: the input of :func:`simulate`.

    The motion's coordinates (degrees converted when the header says ``inDegrees=yes``)
    are set on the model at every frame, with speeds from the derivative of a not-a-knot
    cubic spline through each coordinate, then each muscle's path length and lengthening
    speed are read (``Muscle.getLength``, ``getLengtheningSpeed``): the rate is OpenSim's
    own, consistent with the length. The code is :class:`hillmuscle.opensim_data.Lengths`.

    Parameters
    ----------
    model : str or os.PathLike
        The OpenSim model (.osim).
    motion : str or os.PathLike
        An OpenSim motion (.mot/.sto, e.g. inverse kinematics); every column must be a
        coordinate of the model.
    muscles : list of str, optional
        The muscles (default: every Muscle of the model).

    Returns
    -------
    pandas.DataFrame
        ``time``, then ``<muscle>.totalLength`` (m) and ``<muscle>.totalLengthRate`` (m/s)
        for each muscle.

    Raises
    ------
    FileNotFoundError
        `model` or `motion` does not exist.
    ModuleNotFoundError
        (an ImportError) ``opensim`` or ``scipy`` is not installed; the message says how to
        install them.
    ValueError
        Motion columns the model lacks, unknown muscles, a malformed motion file.
    """
    for what, p in (("model", model), ("motion", motion)):
        if not Path(p).is_file():
            raise FileNotFoundError(f"musculotendon_lengths: no {what} file {str(p)!r}")
    _require("opensim", "OpenSim 4.6's Python API computes the muscle paths")
    _require("scipy", "the coordinate splines")
    import pandas as pd

    from .opensim_data import Lengths

    lengths = Lengths(str(model), str(motion), muscles)
    time, length, rate = lengths.frames()
    columns = {"time": time}
    for j, m in enumerate(lengths.names):
        columns[f"{m}.totalLength"] = length[:, j]
        columns[f"{m}.totalLengthRate"] = rate[:, j]
    return pd.DataFrame(columns)
