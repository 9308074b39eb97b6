"""A prescribed-level outlet: a buffer past the outlet section holding a tailwater level.

A subcritical open channel is controlled from downstream: its depth is set by what holds
the water at the end (a weir, a gate, the tailwater), and a free outfall draws it down.
This outlet holds a level instead. The fluid particles past the section ``x = position``
(axis 0, the flow along +x) form the outlet buffer:

- they keep the streamwise velocity they had when they entered it, with no vertical
  velocity, and move with it (a zero-gradient outflow); the momentum equation does not
  move them;
- they hold the hydrostatic pressure of the tailwater level, ``rho g_n (y_top - y)`` below
  ``y_top = bed + depth - l0/2`` (the row that holds ``p = 0``, as a free-surface
  particle would) and zero above, as Dirichlet values of the PPE;
- an outflow section ``length`` further on removes them (to the inflow's storage).

Water upstream deeper than the level meets a pressure below its own hydrostatic one and
is drawn out faster; water shallower meets more and is held back, so the level is what
the channel sees at its end. Particles in the buffer are ordinary fluid in every
neighbour sum, as an inflow buffer's are (``boundaries/inflow.py``).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..particles import FLUID
from .interface import BoundaryCondition, add_dirichlet


@dataclass(frozen=True)
class LevelOutlet(BoundaryCondition):
    """The outlet buffer (module docstring).

    position : x of the outlet section [m]; bed : y of the bed there [m]; depth : the
    tailwater depth [m]; length : the buffer's length along x [m] (at least the largest
    kernel radius); l0 : the spacing [m]; rho : density [kg/m^3]; gravity_normal :
    gravity's component normal to the bed [m/s^2]."""

    position: float
    bed: float
    depth: float
    length: float
    l0: float
    rho: float
    gravity_normal: float

    NAME = "level_outlet"

    def __post_init__(self):
        if not (self.depth > 0 and self.length > 0):
            raise ValueError("a level outlet needs depth > 0 and length > 0")

    @property
    def end(self) -> float:
        """Where the buffer's particles are removed (an ``Outflow`` section) [m]."""
        return self.position + self.length

    def downstream(self, state) -> np.ndarray:
        """Boolean (N,): the fluid particles past the section (the buffer)."""
        return (state.kind == FLUID) & (state.x[:, 0] >= self.position)

    def pressure(self, y) -> np.ndarray:
        """The tailwater's hydrostatic pressure at heights ``y``, zero above its top row."""
        top = self.bed + self.depth - 0.5 * self.l0
        return self.rho * self.gravity_normal * np.maximum(top - np.asarray(y), 0.0)

    def drive_rows(self, state, rows, dt: float):
        """Move the buffer particles ``rows`` on along x at their streamwise velocity."""
        state.u[rows, 1:] = 0.0
        state.x[rows, 0] += dt * state.u[rows, 0]

    # -- the boundary condition's hooks ----------------------------------------------------
    def held(self, state):
        return self.downstream(state)

    def drive(self, ctx):
        self.drive_rows(ctx.state, np.flatnonzero(self.downstream(ctx.state)), ctx.dt)

    def dirichlet(self, state, mask, values):
        return add_dirichlet(state, mask, values, self.downstream(state), self.pressure)
