"""HillMuscle from Python: Hill-type musculotendon FMUs (FMI 2.0 and 3.0 Co-Simulation).

- :func:`single_fmu` -- the HillMuscle FMU (one musculotendon unit), from the wheel;
- :func:`package_set` -- a muscle-set FMU (many units in one FMU) from an OpenSim model
  (.osim) or a TOML muscle table, in about a second, with the prebuilt set library;
- :func:`musculotendon_lengths` -- a model's musculotendon lengths and rates over a
  motion (needs OpenSim 4.6's ``opensim`` package);
- :func:`muscle_parameters` -- every muscle's parameters in an FMU, as a DataFrame;
- :func:`simulate` -- runs an FMU over a lengths table with the project's own
  co-simulation master (the Rust ``harness``), returning a pandas DataFrame.

The native part (``hillmuscle._native``) is the project's Rust code: the package tool's
set packaging and the master, so both tools give the same FMUs and the same runs. No
Rust toolchain is needed at run time. User guide: docs/python.md in the repository.
"""

from ._fmu import package_set, single_fmu
from ._lengths import musculotendon_lengths
from ._sim import muscle_parameters, simulate

__version__ = "0.1.0"
__all__ = ["single_fmu", "package_set", "musculotendon_lengths", "muscle_parameters", "simulate"]
