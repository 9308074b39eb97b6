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


def detect(kind, n_star, count, n0: float, count0: int, beta: float, beta_count: float):
    """Boolean (N,) flags; dummy particles are never surface (they are not in the PPE)."""
    low_density = n_star < beta * n0
    few = count < beta_count * count0
    return low_density & few & (kind != DUMMY)
