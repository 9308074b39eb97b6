"""A moving wall: a group of wall and dummy particles in rigid translation at a prescribed
velocity ``U(t)``, with the wall planes of its surface.

Each step, before the prediction, the group and its planes move by ``dt U(t + dt/2)``
(the midpoint rule: exact for a velocity linear in time) and take the velocity ``U(t +
dt)``, so the next step's viscous term sees the wall where it is and as fast as it is
then: the wall particles' own velocity (``wall_velocity = "zero"``) and the planes'
velocity in the no-slip extension of Morris et al. (``"no_slip"``), which takes any
velocity, along the plane or across it. The bounce reverses the normal velocity relative
to the plane's, and the collision model sees the wall particles' velocity, so fluid is
pushed ahead of a wall moving into it. The time step keeps the wall's CFL number below
``cfl``: ``dt <= cfl l0 / |U|``.

This is the start of moving walls and gates (the geometry issue): a piston, a sliding
lid, a wavemaker paddle in translation. Rotation, walls driven by the fluid's force and
the opening of gates are not built.
"""
from __future__ import annotations

from typing import Callable

import numpy as np

from ..parameters import ConfigError
from ..particles import FLUID
from .interface import BoundaryCondition


class MovingWall(BoundaryCondition):
    """A rigid wall group in prescribed translation (module docstring).

    ids : the ids of its wall and dummy particles; velocity : ``U(t)`` [m/s], a function
    of the time [s] returning ``d`` components, or a constant vector; planes : the indices
    (in the case's list of planes) of the wall planes that move with it.
    """

    NAME = "moving_wall"

    def __init__(self, ids, velocity: Callable | tuple, planes=()):
        self.ids = np.unique(np.asarray(ids, dtype=np.int64))
        self._velocity = velocity if callable(velocity) else (
            lambda t, v=np.asarray(velocity, dtype=float): v)
        self.planes = np.asarray(planes, dtype=np.int64)
        self._walls = None

    def velocity(self, t: float) -> np.ndarray:
        """``U(t)`` (d,) [m/s]."""
        return np.asarray(self._velocity(float(t)), dtype=float)

    def rows(self, state) -> np.ndarray:
        """The group's particles in the current order."""
        return np.flatnonzero(np.isin(state.id, self.ids))

    def bind(self, model):
        s = model.state
        rows = self.rows(s)
        if rows.size != self.ids.size:
            raise ConfigError(f"a moving wall names {self.ids.size - rows.size} particle ids "
                              f"the case does not have")
        if np.any(s.kind[rows] == FLUID):
            raise ConfigError("a moving wall's particles must be wall or dummy particles "
                              "(the fluid moves by the momentum equation)")
        if self.planes.size and (self.planes.min() < 0
                                 or self.planes.max() >= model.walls.count):
            raise ConfigError(f"a moving wall names planes {self.planes.tolist()}; the case "
                              f"has {model.walls.count} (indices from 0)")
        u = self.velocity(model.time)
        if u.shape != (s.dim,):
            raise ConfigError(f"a moving wall's velocity has {u.size} components; this "
                              f"case is {s.dim}D")
        self._walls = model.walls
        self._set_velocity(s, rows, u)

    def _set_velocity(self, state, rows, u):
        state.u[rows] = u
        self._walls.velocity[self.planes] = u

    def drive(self, ctx):
        s = ctx.state
        rows = self.rows(s)
        step = ctx.dt * self.velocity(ctx.t + 0.5 * ctx.dt)
        s.x[rows] += step
        self._walls.move(self.planes, step, self.velocity(ctx.t + ctx.dt))
        s.u[rows] = self.velocity(ctx.t + ctx.dt)

    def time_step_limit(self, model) -> float:
        speed = float(np.linalg.norm(self.velocity(model.time)))
        return model.time_options.cfl * model.l0 / speed if speed > 0 else np.inf

    def checkpoint(self) -> dict:
        w = self._walls
        return {"point": w.point[self.planes], "lo": w.lo[self.planes],
                "hi": w.hi[self.planes], "velocity": w.velocity[self.planes]}

    def restore(self, saved: dict):
        w = self._walls
        for key in ("point", "lo", "hi", "velocity"):
            if key in saved:
                getattr(w, key)[self.planes] = saved[key]
