"""A pressure reference for a domain that fluid fills (no free surface).

In a closed box full of fluid (two fluids in a box, a filled channel) no particle is on a
free surface, and the PPE with walls all round is a Neumann problem: its pressure is
defined up to a constant, and it is solvable only for a source of zero sum. The fluid
particle nearest the reference point holds ``p = 0`` (the level the pressure is measured
from), the source has its mean taken off, and negative pressures are kept.
"""
from __future__ import annotations

import numpy as np

from ..particles import FLUID
from .interface import BoundaryCondition


class PressureReference(BoundaryCondition):
    """The reference point ``point`` (d,) [m] of a filled domain (module docstring)."""

    NAME = "pressure_reference"
    SURFACE = True

    def __init__(self, point):
        self.point = np.asarray(point, dtype=float)

    def dirichlet_rows(self, ctx, density):
        s = ctx.state
        surface = np.zeros(s.n, dtype=bool)
        cand = np.flatnonzero(s.kind == FLUID)
        d2 = ((s.x[cand] - self.point) ** 2).sum(axis=1)
        surface[cand[np.argmin(d2)]] = True
        return surface, None

    def at_start(self, ctx):
        return np.zeros(ctx.state.n, dtype=bool)

    @staticmethod
    def clip(p):
        return p

    @staticmethod
    def compatible_source(b):
        # the constant is the Neumann problem's null vector; the held particle then sets
        # the level and is no sink
        return b - b.mean()
