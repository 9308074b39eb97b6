"""Periodic axes: positions wrap into ``[lo, lo + L)``; the neighbour search uses
minimum-image distances so pairs are seen across the seam."""
from __future__ import annotations

import numpy as np

from .interface import BoundaryCondition


def wrap(x, period, lo):
    """Wrap positions in place on every axis with ``period > 0``."""
    for k in np.flatnonzero(period > 0):
        x[:, k] = lo[k] + np.mod(x[:, k] - lo[k], period[k])


class Periodic(BoundaryCondition):
    """Periodic axes: ``period`` (d,) the period length of each axis (0: not periodic),
    ``lo`` (d,) the start of each periodic interval [m]."""

    NAME = "periodic"

    def __init__(self, period, lo=None):
        self.period = np.asarray(period, dtype=float)
        self.lo = np.zeros_like(self.period) if lo is None else np.asarray(lo, dtype=float)

    def after_step(self, ctx):
        wrap(ctx.state.x, self.period, self.lo)
