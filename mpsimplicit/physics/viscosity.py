"""Laminar viscosity: ``a = nu <lap u>`` with the Koshizuka Laplacian (Koshizuka & Oka 1996).

The wall velocity seen by the Laplacian is a named choice (``wall_velocity``):

- ``"no_slip"`` (default): Morris, Fox & Zhu (1997), J. Comput. Phys. 136:214-226. For each
  fluid particle, a wall or dummy particle at depth ``d_j`` behind its wall plane carries
  ``-(d_j / d_i) u_i``, ``d_i`` the fluid particle's distance to that plane (at least
  ``l0/2``): the velocity extends linearly through zero at the wall surface, so the no-slip
  condition holds at the wall and not half a spacing behind it.
- ``"zero"``: wall and dummy particles at rest (the original MPS): no slip effectively at the
  first wall layer, ``l0/2`` behind the wall surface.

The wall stress is a second named choice (``wall_friction``, with ``no_slip`` walls):

- ``"laminar"`` (default): the viscous stress of the linear profile, ``nu u_t / d``. It is
  right when the spacing resolves the wall layer (Poiseuille), and far too small when it
  does not: in a turbulent flow (a dam break, Re ~ 1e5) the stress of the unresolved
  boundary layer is about ten times that of a linear profile over ``l0/2``.
- ``"log_law"``: the wall function of Launder & Spalding (1974), Comput. Methods Appl.
  Mech. Eng. 3:269-289, for a smooth wall. Across a wall plane, fluid particle ``i`` at
  distance ``d_i`` with tangential speed ``u_t`` uses the wall viscosity
  ``nu_w = max(nu_i, u_tau^2 d_i / u_t)``, ``u_tau`` from ``u+ = ln(E y+) / kappa``
  (``kappa = 0.41``, ``E = 9.8``) when ``y+ = u_tau d_i / nu > 11.53``; in the viscous
  sublayer ``nu_w = nu`` and the laminar treatment is unchanged. So the wall pair terms
  carry the log-law stress ``u_tau^2`` instead of ``nu u_t / d_i``; no constant is fitted.
"""
from __future__ import annotations

import numpy as np

from .. import operators as ops
from ..weights._jit import pair_laplacian_kernel
from . import _jit

WALL_VELOCITY = ("no_slip", "zero")
WALL_FRICTION = ("laminar", "log_law")


def acceleration(geom, u, nu, weight, c_lap, rows, out, kind=None, walls=None,
                 wall_velocity: str = "zero", d_min: float = 0.0, lap_kind: int = 0,
                 lap_coef: float | None = None, wall_friction: str = "laminar",
                 nu_molecular: float | None = None):
    """Write ``nu <lap u>`` into ``out`` for ``rows``. ``walls`` (``PlaneWalls``) and
    ``kind`` are needed for ``wall_velocity = "no_slip"``. ``nu`` is a number, or an (N,)
    array (laminar plus turbulent viscosity) for the variable-coefficient Laplacian
    ``sum_j nu_ij (u_j - u_i) K_ij`` with the harmonic mean ``nu_ij``. ``lap_kind`` and
    ``lap_coef``: the Laplacian variant and its lattice coefficient. ``wall_friction``
    (module docstring) with ``nu_molecular``, the laminar viscosity of the law of the wall
    (default ``nu``)."""
    n, d = geom.x.shape
    coef = 2.0 * d / (c_lap.lam * c_lap.n0) if lap_coef is None else float(lap_coef)
    if wall_friction not in WALL_FRICTION:
        raise ValueError(f"unknown wall_friction {wall_friction!r}; choose {WALL_FRICTION}")
    no_slip = wall_velocity == "no_slip" and walls is not None and walls.point.shape[0]
    log_law = bool(no_slip and wall_friction == "log_law")
    if nu_molecular is None:
        nu_molecular = float(np.min(nu)) if np.ndim(nu) else float(nu)
    if log_law and np.ndim(nu) == 0:
        nu = np.full(n, float(nu))
    variable = np.ndim(nu) > 0
    mu = np.asarray(nu, dtype=float) if variable else np.zeros(1)
    if no_slip:
        plane = np.empty(n, dtype=np.int64)
        depth = np.empty(n)
        _jit.wall_planes(geom.x, kind, walls.point, walls.normal, plane, depth)
        rows = np.asarray(rows, dtype=np.uint32)
        kval = geom.pair_scratch()
        pair_laplacian_kernel(rows, geom.x, geom.indptr, geom.indices, geom.period, c_lap.re,
                              weight.code, int(lap_kind), kval)
        _jit.viscous_no_slip(rows, geom.x, u, plane, depth, geom.indptr, geom.indices,
                             kval, coef, walls.point, walls.normal, float(d_min), mu,
                             variable, log_law, float(nu_molecular),
                             1.0 if variable else float(nu), out)
        return out
    ops.laplacian(geom, u, weight, c_lap, rows=rows, out=out, kind=lap_kind, coef=coef,
                  mu=mu if variable else None)
    if not variable:
        out[rows] *= nu
    return out
