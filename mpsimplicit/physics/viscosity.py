"""Laminar viscosity: ``a = nu <lap u>`` with the Koshizuka Laplacian (Koshizuka & Oka 1996).

The wall velocity seen by the Laplacian is a named choice (``wall_velocity``):

- ``"no_slip"`` (default): Morris, Fox & Zhu (1997), J. Comput. Phys. 136:214-226. For each
  fluid particle, a wall or dummy particle at depth ``d_j`` behind its wall plane carries
  ``-(d_j / d_i) u_i``, ``d_i`` the fluid particle's distance to that plane (at least
  ``l0/2``): the velocity extends linearly through zero at the wall surface, so the no-slip
  condition holds at the wall and not half a spacing behind it.
- ``"zero"``: wall and dummy particles at rest (the original MPS): no slip effectively at the
  first wall layer, ``l0/2`` behind the wall surface.
"""
from __future__ import annotations

import numpy as np

from .. import operators as ops
from . import _jit

WALL_VELOCITY = ("no_slip", "zero")


def acceleration(geom, u, nu, weight, c_lap, rows, out, kind=None, walls=None,
                 wall_velocity: str = "zero", d_min: float = 0.0, lap_kind: int = 0,
                 lap_coef: float | None = None):
    """Write ``nu <lap u>`` into ``out`` for ``rows``. ``walls`` (``PlaneWalls``) and
    ``kind`` are needed for ``wall_velocity = "no_slip"``. ``nu`` is a number, or an (N,)
    array (laminar plus turbulent viscosity) for the variable-coefficient Laplacian
    ``sum_j nu_ij (u_j - u_i) K_ij`` with the harmonic mean ``nu_ij``. ``lap_kind`` and
    ``lap_coef``: the Laplacian variant and its lattice coefficient."""
    n, d = geom.x.shape
    coef = 2.0 * d / (c_lap.lam * c_lap.n0) if lap_coef is None else float(lap_coef)
    variable = np.ndim(nu) > 0
    mu = np.asarray(nu, dtype=float) if variable else np.zeros(1)
    if wall_velocity == "no_slip" and walls is not None and walls.point.shape[0]:
        _jit.viscous_no_slip(np.asarray(rows, dtype=np.int64), geom.x, u, kind, geom.indptr,
                             geom.indices, geom.period, c_lap.re, weight.code, int(lap_kind),
                             coef, walls.point, walls.normal, float(d_min), mu, variable, out)
    else:
        ops.laplacian(geom, u, weight, c_lap, rows=rows, out=out, kind=lap_kind, coef=coef,
                      mu=mu if variable else None)
    if not variable:
        out[rows] *= nu
    return out
