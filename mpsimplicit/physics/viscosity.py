"""Laminar viscosity: ``a = nu <lap u>`` with the Koshizuka Laplacian (Koshizuka & Oka 1996).

Wall and dummy particles carry the wall velocity (zero for fixed walls), which gives the
no-slip condition.
"""
from __future__ import annotations

from .. import operators as ops


def acceleration(geom, u, nu: float, weight, c_lap, rows, out):
    """Write ``nu <lap u>`` into ``out`` for ``rows``."""
    ops.laplacian(geom, u, weight, c_lap, rows=rows, out=out)
    out[rows] *= nu
    return out
