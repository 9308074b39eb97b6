"""Sub-particle-scale (SPS) eddy viscosity: the Smagorinsky-type LES closure of Gotoh,
Shibahara & Sakai (2001), Coast. Eng. J. 43:271-293 (seed Sec. 2.3.6).

``nu_t = (Cs l0)^2 |S|``, ``|S| = sqrt(2 S_ij S_ij)``, ``S = (grad u + grad u^T)/2``, with
the filter width ``l0`` and ``Cs = 0.15`` (``smagorinsky``). The velocity gradient is the
corrected MPS gradient (exact for linear fields; ``L_i = I`` in truncated neighbourhoods
at the free surface). ``nu + nu_t`` enters the variable-coefficient Laplacian with the
harmonic pair mean, and ``nu_t`` is written to every output frame.

Limitation: in 2D with a filter width of ``l0`` the closure's length scale is far below
the mixing length of a wall-bounded flow (``kappa y``), so it cannot carry the turbulent
stress of an open channel; ``physics/mixing_length.py`` can.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import operators as ops
from ..parameters import Parameter as P
from .turbulence import NU_T, Closure


@dataclass(frozen=True)
class SPS(Closure):
    """SPS-LES (module docstring); ``smagorinsky``: ``Cs``."""

    NAME = "sps"

    smagorinsky: float = 0.15

    PARAMETERS = (
        P("smagorinsky", "float", 0.15, "-",
          "SPS model constant Cs in nu_t = (Cs l0)^2 S, S = sqrt(2 S_ij S_ij)", 0.0,
          group="fluid"),
    )
    SUMMARY = "SPS-LES, Gotoh et al. 2001"

    def fields(self, model):
        return (NU_T,)

    def prepare(self, ctx):
        m = ctx.model
        nu_t = ctx.state.fields["nu_t"]
        nu_t[:] = 0.0
        # the rheology's strain rate (with the no-slip wall extension) when it computed
        # one this step, else the plain one: the filter does not see the walls
        sps_viscosity(ctx.geometry(), ctx.state.u, m.weight, m.c_gradient, m.l0,
                      self.smagorinsky, ctx.fluid, nu_t, strain=ctx.strain)

    def eddy_viscosity(self, ctx):
        return ctx.state.fields["nu_t"]


def sps_viscosity(geom, u, weight, c_grad, l0: float, cs: float, rows, out, strain=None):
    """Write ``nu_t = (cs l0)^2 |S|`` [m^2/s] into ``out`` for ``rows`` (others untouched).
    ``strain``: ``|S|`` (N,) when the caller has it for these rows already."""
    rows = np.asarray(rows, dtype=np.int64)
    s = ops.strain_rate(geom, u, weight, c_grad, rows=rows) if strain is None else strain
    out[rows] = (cs * l0) ** 2 * s[rows]
    return out
