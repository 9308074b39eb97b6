"""Wall + dummy particles: dummy pressure, the planes of the walls and the bounce of
particles that crossed one.

Dummy particles copy the pressure of their nearest wall particle (``ParticleState.
dummy_source``, found once when the walls are generated); they never enter the PPE. The
wall planes (``particles.Plane``, from the geometry generators) carry what the wall
models need: a point, the unit normal into the fluid, the box where a plane applies, the
velocity of its surface and whether it is free-slip. A moving wall
(``boundaries/moving_wall.py``) moves its planes with its particles.
"""
from __future__ import annotations

import numpy as np

from ..particles import DUMMY
from . import _jit


def copy_dummy_pressure(state):
    """``p_dummy = p_nearest_wall``."""
    d = np.flatnonzero((state.kind == DUMMY) & (state.dummy_source >= 0))
    state.p[d] = state.p[state.dummy_source[d]]


class PlaneWalls:
    """Planes the fluid may not cross (built by the geometry generators).

    point, normal, lo, hi : (P, d) a point of each plane, its unit normal into the
    fluid, and the box where it applies; velocity : (P, d) the velocity of each wall
    surface (zeros: at rest); slip : (P,) free-slip planes; depth : how far behind a
    plane a particle is still bounced back [m].
    """

    def __init__(self, planes, dim: int, depth: float):
        self.point = np.array([p.point for p in planes], dtype=float).reshape(-1, dim)
        self.normal = np.array([p.normal for p in planes], dtype=float).reshape(-1, dim)
        self.lo = np.array([p.lo for p in planes], dtype=float).reshape(-1, dim)
        self.hi = np.array([p.hi for p in planes], dtype=float).reshape(-1, dim)
        #: (P, d) velocity of each wall surface (zeros: walls at rest)
        self.velocity = np.array([p.velocity if p.velocity is not None else [0.0] * dim
                                  for p in planes], dtype=float).reshape(-1, dim)
        un = np.einsum("ij,ij->i", self.velocity, self.normal)
        if np.any(np.abs(un) > 1e-12 * (1.0 + np.abs(self.velocity).max(initial=0.0))):
            raise ValueError("a wall plane's velocity must lie along the plane (its normal "
                             "component moves the wall: use a moving wall, "
                             "boundaries/moving_wall.py)")
        #: (P,) free-slip planes (the tangential part of the wall extension dropped)
        self.slip = np.array([bool(p.slip) for p in planes], dtype=np.bool_)
        self.depth = float(depth)

    @property
    def count(self) -> int:
        return int(self.point.shape[0])

    def bounce(self, state, rows, restitution: float):
        """Mirror the particles of ``rows`` that crossed a plane, in place; the normal
        velocity relative to the plane's is reversed (times ``restitution``)."""
        if self.point.shape[0]:
            _jit.bounce(rows, state.x, state.u, self.point, self.normal, self.lo, self.hi,
                        self.velocity, self.depth, restitution)

    def move(self, planes, displacement, velocity):
        """Translate the planes ``planes`` (indices) by ``displacement`` (d,) [m], their
        boxes with them, and give them the surface ``velocity`` (d,) [m/s]."""
        planes = np.asarray(planes, dtype=np.int64)
        self.point[planes] += displacement
        self.lo[planes] += displacement
        self.hi[planes] += displacement
        self.velocity[planes] = velocity
