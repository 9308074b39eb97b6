"""Wall + dummy particles: dummy pressure and the bounce of particles that crossed a wall.

Dummy particles copy the pressure of their nearest wall particle (``ParticleState.
dummy_source``, found once when the walls are generated); they never enter the PPE.
"""
from __future__ import annotations

import numpy as np

from ..particles import DUMMY
from ..physics import _jit


def copy_dummy_pressure(state):
    """``p_dummy = p_nearest_wall``."""
    d = np.flatnonzero((state.kind == DUMMY) & (state.dummy_source >= 0))
    state.p[d] = state.p[state.dummy_source[d]]


class PlaneWalls:
    """Planes the fluid may not cross (built by the geometry generators)."""

    def __init__(self, planes, dim: int, depth: float):
        self.point = np.array([p.point for p in planes], dtype=float).reshape(-1, dim)
        self.normal = np.array([p.normal for p in planes], dtype=float).reshape(-1, dim)
        self.lo = np.array([p.lo for p in planes], dtype=float).reshape(-1, dim)
        self.hi = np.array([p.hi for p in planes], dtype=float).reshape(-1, dim)
        #: (P, d) tangential velocity of each wall surface (zeros: walls at rest)
        self.velocity = np.array([p.velocity if p.velocity is not None else [0.0] * dim
                                  for p in planes], dtype=float).reshape(-1, dim)
        un = np.einsum("ij,ij->i", self.velocity, self.normal)
        if np.any(np.abs(un) > 1e-12 * (1.0 + np.abs(self.velocity).max(initial=0.0))):
            raise ValueError("a wall plane's velocity must lie along the plane (its normal "
                             "component moves the wall, which planes cannot)")
        #: (P,) free-slip planes (the tangential part of the wall extension dropped)
        self.slip = np.array([bool(p.slip) for p in planes], dtype=np.bool_)
        self.depth = float(depth)

    def bounce(self, state, rows, restitution: float):
        """Mirror the particles of ``rows`` that crossed a plane, in place."""
        if self.point.shape[0]:
            _jit.bounce(rows, state.x, state.u, self.point, self.normal, self.lo, self.hi,
                        self.depth, restitution)
