"""The free surface: which particles hold the PPE's Dirichlet pressure, and what value.

A fluid or wall particle is on the free surface when ``n*_i < beta n0`` (Koshizuka & Oka
1996) **and** it has fewer than ``beta_count * N0`` neighbours within the number-density
radius (the auxiliary count test of Tanaka & Masunaga 2010, with ``N0`` the lattice count).
The count test keeps interior particles whose number density dips transiently (expanding
flow) from being set to zero pressure. ``beta_count = 1`` disables it in effect (any
particle lacking a lattice neighbour may be surface).

Its pressure is zero, or with ``surface_pressure = "hydrostatic"`` the hydrostatic
pressure of the half spacing above it (:func:`hydrostatic_surface_values`). Negative
pressures are clipped at the surface's level. A domain that fluid fills has no free
surface: a pressure reference (``boundaries/pressure_reference.py``) takes its place.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import operators as ops
from ..parameters import Parameter as P
from ..particles import DUMMY
from . import _jit


def detect(kind, n_star, count, n0: float, count0: int, beta: float, beta_count: float):
    """Boolean (N,) flags; dummy particles are never surface (they are not in the PPE)."""
    low_density = n_star < beta * n0
    few = count < beta_count * count0
    return low_density & few & (kind != DUMMY)


def hydrostatic_surface_values(x, indptr, indices, period, surface, re: float, force,
                               depth: float, rho) -> np.ndarray:
    """(N,) Dirichlet pressures for ``surface_pressure = "hydrostatic"``: on each surface
    particle the hydrostatic pressure of the layer ``depth`` (half a spacing) that lies
    between it and the free surface, ``rho_i depth max(0, -f . n_i)``, zero elsewhere.

    A surface particle's centre lies about half a spacing inside the fluid, so ``p = 0``
    there puts the zero of the pressure that far below the surface, and every pressure
    beneath it is short by ``rho g l0 / 2`` (first order in ``l0``). This is the
    ghost-fluid method's way with a Dirichlet condition off the nodes (Gibou, Fedkiw,
    Cheng & Kang 2002, J. Comput. Phys. 176: the known value moved to the node by a
    linear extrapolation, which keeps the matrix symmetric), with the hydrostatic
    gradient ``rho f`` for the extrapolation: right where the surface is in hydrostatic
    balance (films, channels, tanks, slow flows), not where it is in free fall (jets,
    spray), whose true surface gradient is smaller. ``n_i`` is minus the sum of the unit
    vectors to the neighbours within ``re``."""
    rows = np.flatnonzero(surface).astype(np.int64)
    vals = np.zeros(rows.size)
    f = np.zeros(3)
    f[:len(force)] = force
    rho = np.broadcast_to(np.asarray(rho, dtype=np.float64), (x.shape[0],))
    _jit.hydrostatic_surface_values(rows, x, indptr, indices, period, float(re), f,
                                    float(depth), np.ascontiguousarray(rho), vals)
    out = np.zeros(x.shape[0])
    out[rows] = vals
    return out


@dataclass(frozen=True)
class FreeSurface:
    """The free surface (module docstring): ``beta``, ``beta_count`` and the Dirichlet
    value ``surface_pressure``."""

    beta: float = 0.97
    beta_count: float = 0.85
    surface_pressure: str = "zero"

    PARAMETERS = (
        P("beta", "float", 0.97, "-", "free surface if n* < beta n0", 0.0, 1.0,
          low_open=True, group="pressure"),
        P("beta_count", "float", 0.85, "-",
          "auxiliary test: surface only if neighbour count < beta_count N0", 0.0, 1.0,
          low_open=True, group="pressure"),
        P("surface_pressure", "str", "zero", "-",
          "Dirichlet pressure of the free-surface particles (implicit): zero, or "
          "hydrostatic (the hydrostatic pressure of the half spacing above them, rho l0/2 "
          "max(0, -f.n): the zero of p then lies at the surface, not half a spacing below "
          "it; for surfaces in hydrostatic balance, not for spray; docs/method.md)",
          choices=("zero", "hydrostatic"), group="pressure"),
    )

    def detect(self, model, n_star, count):
        c = model.c_density
        return detect(model.state.kind, n_star, count, c.n0, c.count, self.beta,
                      self.beta_count)

    def dirichlet_rows(self, ctx, density):
        """``(mask, values)`` of the free surface at the predicted positions: its
        particles, and their pressures (None: zero)."""
        m = ctx.model
        surface = self.detect(m, density.n_star, density.count)
        if self.surface_pressure == "zero":
            return surface, None
        nl = m.neighbors
        return surface, hydrostatic_surface_values(
            m.state.x, nl.indptr, nl.indices, m.period, surface, m.c_density.re,
            m.body_force, 0.5 * m.l0, m.multiphase.density(ctx))

    def at_start(self, ctx):
        """The free-surface particles at the current positions (N,) bool."""
        m = ctx.model
        n, count = ops.density_and_count(m.geometry(), m.weight, m.c_density.re)
        return self.detect(m, n, count)

    @staticmethod
    def clip(p):
        """Negative pressures are clipped at the free surface's level."""
        return np.maximum(p, 0.0)

    @staticmethod
    def compatible_source(b):
        return b
