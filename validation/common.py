"""Shared pieces of the validation cases: metrics, the check record, running a case."""
from __future__ import annotations

import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

import mpsimplicit
from mpsimplicit import cases
from mpsimplicit.compare import rrmse  # noqa: F401  (the seed's metric, one definition)
from mpsimplicit.simulation import Simulation


def max_error(sim, ref, scale=None) -> float:
    """Largest ``|sim - ref|`` over ``scale`` (default: the largest ``|ref|``)."""
    sim, ref = np.asarray(sim, float), np.asarray(ref, float)
    scale = np.max(np.abs(ref)) if scale is None else scale
    return float(np.max(np.abs(sim - ref)) / scale)


@dataclass
class Check:
    """One metric of one run. ``threshold`` is asserted when ``asserted`` (the implicit
    solver in the full suite, or the quick-subset guard); otherwise reported only."""

    case: str
    variant: str
    run: str            # e.g. "L/l0 = 40", "t = 0.02 s"
    metric: str
    value: float
    threshold: float | None
    asserted: bool

    @property
    def passed(self) -> bool | None:
        if self.threshold is None:
            return None
        return bool(np.isfinite(self.value) and self.value <= self.threshold)

    def row(self) -> dict:
        d = asdict(self)
        d["passed"] = self.passed
        return d


def run_case(name: str, out: Path, variant: str, **overrides):
    """Run case ``name`` with ``pressure = variant``; returns ``(Results, wall_s, steps)``."""
    model, config = cases.build(name, pressure=variant, **overrides)
    path = Path(out) / f"{name}.h5"
    t0 = time.perf_counter()
    sim = Simulation(model, config["t_end"], config["output_interval"], path=path, case=name,
                     config=config).run()
    return mpsimplicit.read(path), time.perf_counter() - t0, sim.steps


def pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


VARIANT_STYLE = {"implicit": "-", "weakly_compressible": "--"}
