"""What a boundary condition is: the hooks the step calls on every one.

A boundary condition (a periodic axis, an outflow section, an inflow buffer, a level
outlet, a moving wall) implements any of these hooks; the defaults do nothing. The
:class:`~.collection.Boundaries` of a model calls them in the order the step writes out
(``time_integration/semi_implicit.py``):

- ``bind(model)``: once, when the model is built: check its rules, and take from the
  model what it acts on (its particles, its wall planes);
- ``held(state)``: the fluid particles it moves itself instead of the momentum
  equation (a buffer's), as an (N,) mask, or None;
- ``drive(ctx)``: before the prediction, move what it moves (its held particles, its
  wall particles) over the step;
- ``dirichlet(state, mask, values)``: after the free surface is found, add its rows to
  the PPE's Dirichlet rows ``mask`` (N,) and their known pressures to ``values`` (None
  while every Dirichlet pressure is zero); returns ``values``;
- ``after_step(ctx)``: at the step's end, put particles back where they belong (wrap a
  periodic axis, mirror a particle that crossed back through an inlet);
- ``leaving(state)``: the particles to remove (N,) mask, or None;
- ``recycle(ids)``: take the ids of the removed particles (True: taken);
- ``inject(ctx)``: the particles to add (a ``ParticleState``), or None;
- ``checkpoint()`` / ``restore(saved)``: its own state between steps (a dict of arrays
  and numbers);
- ``counters()``: its particle counts for a run's summary.

A condition with ``SURFACE = True`` (the pressure reference of a filled domain) takes
the place of the free surface: it provides ``dirichlet_rows``, ``at_start``, ``clip``
and ``compatible_source`` (``boundaries/free_surface.py``).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass
class Dirichlet:
    """The PPE's Dirichlet rows of a step: ``mask`` (N,) bool and their known pressures
    ``values`` (N,) [Pa] (None: all zero)."""

    mask: np.ndarray
    values: np.ndarray | None = None

    def hold(self, p):
        """Set the Dirichlet particles of ``p`` (N,) that have a positive known pressure
        (the others hold the zero that ``p`` already has there)."""
        if self.values is not None:
            held = self.values > 0.0
            p[held] = self.values[held]


def add_dirichlet(state, mask, values, held, pressure):
    """Add the particles ``held`` (N,) to the Dirichlet rows ``mask`` with the known
    pressures ``pressure(y)`` of their heights (last axis); returns ``values``."""
    mask |= held
    values = np.zeros(state.n) if values is None else values
    values[held] = pressure(state.x[held, -1])
    return values


class BoundaryCondition:
    """The hooks of a boundary condition, doing nothing (module docstring)."""

    #: its name in ``boundaries/registry.py``
    NAME = ""
    #: whether it replaces the free surface (module docstring)
    SURFACE = False

    def bind(self, model):
        """Check that it can run with ``model`` (raise ``ConfigError``) and take what it
        acts on."""

    def held(self, state) -> np.ndarray | None:
        return None

    def drive(self, ctx):
        """Move what this condition moves over ``ctx.dt``."""

    def dirichlet(self, state, mask, values):
        return values

    def after_step(self, ctx):
        """Put particles back where they belong."""

    def leaving(self, state) -> np.ndarray | None:
        return None

    def recycle(self, ids) -> bool:
        return False

    def inject(self, ctx):
        return None

    def checkpoint(self) -> dict:
        return {}

    def restore(self, saved: dict):
        """Continue from :meth:`checkpoint`'s dict."""

    def counters(self) -> dict:
        return {}

    def time_step_limit(self, model) -> float:
        return np.inf
