"""Collision model after Lee et al. (2011): approaching pairs closer than ``alpha_c l0``
exchange normal momentum with a restitution coefficient (default 0.2). Keeps particles from
clustering when the pressure gradient is too weak to separate them."""
from __future__ import annotations

import numpy as np

from . import _jit


def apply(state, rows, neighbors, distance: float, restitution: float, dt: float):
    """Update ``state.u`` and ``state.x`` of ``rows`` in place."""
    u_new = state.u.copy()
    x_new = state.x.copy()
    _jit.collide(rows, state.x, state.u, state.kind, neighbors.indptr, neighbors.indices,
                 neighbors.period, distance, restitution, dt, u_new, x_new)
    state.u[rows] = u_new[rows]
    state.x[rows] = x_new[rows]
