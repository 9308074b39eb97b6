"""Turbulence closures, chosen by name (``turbulence``).

- ``"none"``: laminar.
- ``"sps"``: sub-particle-scale eddy viscosity, the Smagorinsky-type LES closure of Gotoh,
  Shibahara & Sakai (2001), Coast. Eng. J. 43:271-293 (seed Sec. 2.3.6):
  ``nu_t = (Cs l0)^2 |S|``, ``|S| = sqrt(2 S_ij S_ij)``, ``S = (grad u + grad u^T)/2``, with
  the filter width ``l0`` and ``Cs = 0.15`` (``smagorinsky``). The velocity gradient is the
  corrected MPS gradient (exact for linear fields; ``L_i = I`` in truncated neighbourhoods
  at the free surface). ``nu + nu_t`` enters the variable-coefficient Laplacian with the
  harmonic pair mean, and ``nu_t`` is written to every output frame.
"""
from __future__ import annotations

import numpy as np

from .. import operators as ops

TURBULENCE = ("none", "sps")


def sps_viscosity(geom, u, weight, c_grad, l0: float, cs: float, rows, out, strain=None):
    """Write ``nu_t = (cs l0)^2 |S|`` [m^2/s] into ``out`` for ``rows`` (others untouched).
    ``strain``: ``|S|`` (N,) when the caller has it for these rows already."""
    rows = np.asarray(rows, dtype=np.int64)
    s = ops.strain_rate(geom, u, weight, c_grad, rows=rows) if strain is None else strain
    out[rows] = (cs * l0) ** 2 * s[rows]
    return out
