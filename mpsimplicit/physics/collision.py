"""Collision model after Lee et al. (2011): approaching pairs closer than ``alpha_c l0``
exchange normal momentum with a restitution coefficient (default 0.2). Keeps particles from
clustering when the pressure gradient is too weak to separate them."""
from __future__ import annotations

import numpy as np

from . import _jit


def apply(state, rows, neighbors, distance: float, restitution: float, dt: float):
    """Update ``state.u`` and ``state.x`` of ``rows`` in place."""
    rows = np.asarray(rows).astype(np.uint32, copy=False)
    u_new = np.empty_like(state.u)      # only the rows are written and read back
    x_new = np.empty_like(state.x)
    _jit.collide(rows, state.x, state.u, state.kind, neighbors.indptr, neighbors.indices,
                 neighbors.period, distance, restitution, dt, u_new, x_new,
                 neighbors.row_scratch())
    _jit.copy_rows(rows, u_new, state.u)
    _jit.copy_rows(rows, x_new, state.x)
