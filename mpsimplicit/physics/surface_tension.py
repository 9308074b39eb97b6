"""Surface tension between two fluids: the continuum surface force (CSF) of Brackbill,
Kothe & Zemach (1992), "A continuum method for modeling surface tension", J. Comput.
Phys. 100:335-354, on the particle fractions of ``physics/multiphase.py``.

The force per volume is Brackbill et al.'s density-scaled one, ``sigma kappa grad C rho /
rho_mean`` with ``rho_mean = (rho_1 + rho_2) / 2``, so per unit mass ``a_i = (sigma /
rho_mean) kappa_i grad C_i``. Across the interface it integrates to the same jump
``sigma kappa`` as the plain ``sigma kappa grad C`` (``rho`` is linear in ``C``), and it
moves the force towards the heavy side: the plain force over ``rho_i`` accelerates the
light side's band particles by up to ``rho_1 / rho_2`` times more. Measured on the static
bubble (``validation/laplace.py``, density ratio 10, R/l0 = 6.25 / 12.5 / 25): the jump
is 0.97 / 1.02 / 1.02 of ``sigma / R`` with it, 1.06 / 1.07 / 1.07 with the plain force
over ``rho_i`` (docs/validation-findings.md, item 7). ``C`` is the first fluid's fraction
(smooth over ``re_interface``). ``grad C`` is the corrected MPS gradient (exact for linear
fields). In
the interface band (``|grad C| re >= BAND``) the unit normal ``n = grad C / |grad C|``
points into the first fluid, and the curvature is ``kappa = -div n``, the MPS divergence
normalised by the weights of the band's own particles
(``physics._jit.normal_divergence``): positive where the first fluid is convex (a drop),
so the force pushes the interface towards its centre of curvature and the pressure
inside a drop of radius ``R`` exceeds the outside's by ``sigma / R`` (2D).

The seed's curvature from the number density (Nomura et al. 2001) is not used: a
particle of the first fluid's outer row sits half a spacing inside a flat interface, so
its fraction of a disc of radius ``re`` is ``1/2 + l0 / (pi re)``, not ``1/2``, and the
lens relation reads that as a curvature of ``-3 / re`` even where the interface is flat
(``docs/method.md``, "Two fluids").
"""
from __future__ import annotations

import numpy as np

from .. import operators as ops
from . import _jit

#: particles with ``|grad C| re_interface`` at least this are the interface band
BAND = 0.1


def curvature(geom, fraction, weight, c_int, rows):
    """``(kappa, grad C, band)``: the curvature (N,) [1/m], zero off the band; ``grad C``
    (N, d) [1/m] for ``rows`` (zero elsewhere); the band (N,) bool. ``c_int``: the lattice
    constants of ``re_interface``."""
    n = geom.x.shape[0]
    grad = ops.gradient(geom, fraction, weight, c_int, rows=rows, variant="corrected")
    mag = np.sqrt(np.einsum("ij,ij->i", grad, grad))
    band = mag * c_int.re >= BAND
    normal = np.zeros_like(grad)
    normal[band] = grad[band] / mag[band, None]
    kappa = np.empty(n)
    _jit.normal_divergence(np.asarray(rows, dtype=np.uint32), geom.x, normal, band,
                           geom.indptr, geom.indices, geom.period, c_int.re, weight.code,
                           kappa)
    kappa[~band] = 0.0
    return kappa, grad, band


def acceleration(geom, fraction, rho_mean: float, sigma: float, weight, c_int, rows, out):
    """Add ``(sigma / rho_mean) kappa_i grad C_i`` to ``out`` (N, d) for ``rows``
    (Brackbill et al.'s density-scaled force; module docstring); returns the curvature
    (N,)."""
    kappa, grad, _ = curvature(geom, fraction, weight, c_int, rows)
    out[rows] += (sigma * kappa[rows] / rho_mean)[:, None] * grad[rows]
    return kappa
