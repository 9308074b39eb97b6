"""mpsimplicit: Moving Particle Semi-implicit simulation of free-surface hydraulic flows.

Three layers of API:

- one line: ``mpsimplicit.run("dam-break", out="run1", l0=0.004, t_end=1.0)``
- model + simulation: ``model, config = mpsimplicit.cases.build("hydrostatic")``, then
  ``Simulation(model, t_end=1.0, output_interval=0.05, path="out.h5").run()``
- pieces: :mod:`mpsimplicit.operators`, :mod:`mpsimplicit.pressure.implicit` (assemble, solve)
"""
from __future__ import annotations

import os

# BLAS threads that busy-wait after a dot product steal both cores from the Numba loops
# (measured on 2 cores: explicit-term kernels 2x slower). The linear algebra here is sparse,
# so one BLAS thread loses nothing. Set before NumPy loads; an explicit setting wins.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("MKL_NUM_THREADS", "1")

from pathlib import Path  # noqa: E402

from . import cases  # noqa: E402
from ._version import __version__  # noqa: E402
from .boundaries import Boundaries  # noqa: E402
from .errors import BlowUpError  # noqa: E402
from .io import read  # noqa: E402
from .model import Model  # noqa: E402
from .options import Options  # noqa: E402
from .parameters import ConfigError  # noqa: E402
from .simulation import Simulation  # noqa: E402


def run(case: str, out=None, progress: bool = False, **overrides):
    """Build case ``case`` with parameter ``overrides``, run it and return the
    :class:`~mpsimplicit.io.Results` (or the finished :class:`Simulation` when ``out`` is
    None). Output goes to ``out/<case>.h5``."""
    model, config = cases.build(case, **overrides)
    path = None if out is None else Path(out) / f"{case}.h5"
    sim = Simulation(model, config["t_end"], config["output_interval"], path=path, case=case,
                     config=config, progress=progress).run()
    return sim if path is None else read(path)


__all__ = ["run", "read", "Model", "Boundaries", "Options", "Simulation", "BlowUpError",
           "ConfigError", "__version__"]
