"""Particle shifting (``shifting = "fickian"``), in the style of Lind et al. (2012),
J. Comput. Phys. 231:1499-1523, with the MPS concentration gradient.

At the end of a step every fluid particle outside the free-surface region moves by

    dr_i = -A l0^2 grad C_i,   grad C_i = (d/n0) sum_j (r_j - r_i) w_ij / |r_j - r_i|^2,

(``A = shifting_coefficient``), capped at ``0.1 l0`` per step: particles drift from crowded
to sparse places, which keeps the distribution regular in long runs. The free-surface
region (particles with ``n < shifting_surface n0``, the free-surface particles among them)
is left alone, so the surface is not pulled in. Velocities are not re-interpolated (the
shifts are small).
"""
from __future__ import annotations

import numpy as np

from . import _jit

SHIFTING = ("none", "fickian")


def displacement(geom, weight, c, rows, n, coefficient, surface_ratio, l0, out):
    """Write the shift of ``rows`` into ``out`` (N, d); ``n`` the current number density."""
    d = geom.x.shape[1]
    fixed = n[rows] < surface_ratio * c.n0
    _jit.shift_displacement(rows, geom.x, geom.indptr, geom.indices, geom.period, c.re,
                            weight.code, coefficient * l0**2 * d / c.n0, fixed, 0.1 * l0, out,
                            geom.row_scratch())
    return out
