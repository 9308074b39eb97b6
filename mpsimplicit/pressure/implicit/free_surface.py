"""Free-surface detection for the PPE's Dirichlet rows.

A fluid or wall particle is on the free surface when ``n*_i < beta n0`` (Koshizuka & Oka
1996) **and** it has fewer than ``beta_count * N0`` neighbours within the number-density
radius (the auxiliary count test of Tanaka & Masunaga 2010, with ``N0`` the lattice count).
The count test keeps interior particles whose number density dips transiently (expanding
flow) from being set to zero pressure. ``beta_count = 1`` disables it in effect (any
particle lacking a lattice neighbour may be surface).
"""
from __future__ import annotations

import numpy as np

from ...particles import DUMMY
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
