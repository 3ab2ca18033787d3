"""The native extension, imported on first use, so that the pure-Python modules
(``hillmuscle.opensim_data``) also import from a source tree without a build."""


def native():
    """The ``hillmuscle._native`` module (an ImportError saying how to build it)."""
    try:
        from . import _native
    except ImportError as e:
        raise ImportError(
            "hillmuscle's native extension (hillmuscle._native) is not built: install the "
            "package with `pip install ./python` from a HillMuscle checkout "
            f"(docs/python.md); {e}"
        ) from e
    return _native
