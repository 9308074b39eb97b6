"""Rheology of the fluid, chosen by name (``rheology``).

- ``"newtonian"`` (default): the constant kinematic viscosity ``nu``.
- ``"herschel_bulkley"``: a viscoplastic fluid, ``tau = tau_y + k gdot^n`` once it yields,
  at rest below ``tau_y`` (Herschel & Bulkley 1926, Kolloid-Z. 39:291-300), with the
  regularisation of Papanastasiou (1987), J. Rheol. 31:385-404, that makes the apparent
  viscosity finite and continuous:

      mu_app = k gdot^(n-1) + tau_y (1 - exp(-m gdot)) / gdot,    gdot = sqrt(2 E:E),

  ``E = (grad u + grad u^T)/2`` from the corrected MPS gradient (the strain rate SPS-LES
  uses), capped at ``viscosity_max``. The yield stress is ``tau_y = c + max(p, 0) tan(phi)``
  (``yield_stress`` the cohesion; a ``friction_angle`` above 0 gives the Mohr-Coulomb
  yield of granular beds, as in the mobile-bed MPS of Shakibaeinia & Jin 2011, Adv. Water
  Resour. 34:794-807). The seed thesis models its sediment phase with this Herschel-Bulkley
  viscosity (seed Sec. 7.2.1, after Sahu et al. 2007). ``n = 1`` is a Bingham
  fluid, ``tau_y = 0`` a power-law one, both with ``n = 1`` and ``tau_y = 0`` a Newtonian
  fluid of viscosity ``k``.

The apparent viscosity ``mu_app / rho`` enters the variable-coefficient Laplacian
``sum_j nu_ij (u_j - u_i) K_ij`` (harmonic pair mean), plus ``nu_t`` with SPS-LES. That is
the viscous force ``div(2 nu E)`` where ``grad nu . grad u^T`` vanishes, as in a
unidirectional flow; elsewhere this term is left out (as in the seed). Across a wall plane
the fluid particle's own viscosity acts.

The viscous term is implicit by default (``viscous_integration = "auto"``): with an
explicit one the time step obeys ``dt <= visc_number l0^2 rho / viscosity_max``, and a
stiffer cap costs steps in proportion. The pressure of the yield criterion is the last
step's.

A rheology is a :class:`~.interface.PhysicsModel` that also provides ``viscosity(ctx)``,
the kinematic viscosity of the step and the molecular viscosity of the law of the wall,
and ``viscosity_bound(model)``, the largest viscosity any particle can take (the viscous
limit of an explicit step); registered in ``physics/registry.py`` (``RHEOLOGY``).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .. import operators as ops
from ..parameters import ConfigError, Parameter as P
from . import _jit
from .interface import Field, PhysicsModel


class Rheology(PhysicsModel):
    """The family's interface (module docstring)."""

    #: whether ``viscous_integration = "auto"`` takes the implicit viscous step
    IMPLICIT_VISCOSITY = False

    def viscosity(self, ctx):
        """``(nu, nu_molecular)``: the kinematic viscosity, a number or (N,) [m^2/s], and
        the molecular one of the law of the wall (None: the smallest of ``nu``)."""
        raise NotImplementedError

    def viscosity_bound(self, model) -> float:
        raise NotImplementedError


@dataclass(frozen=True)
class Newtonian(Rheology):
    """A Newtonian fluid of kinematic viscosity ``nu``."""

    NAME = "newtonian"

    SUMMARY = "viscosity nu"

    def viscosity(self, ctx):
        nu = ctx.model.nu
        return nu, nu

    def viscosity_bound(self, model) -> float:
        return model.nu


@dataclass(frozen=True)
class HerschelBulkley(Rheology):
    """A regularised Herschel-Bulkley fluid (module docstring); its parameters are the
    consistency ``k`` [Pa s^n], the index ``n``, the cohesion ``tau_y`` [Pa], the friction
    angle [deg], Papanastasiou's ``m`` [s] and the cap of the apparent viscosity [Pa s]."""

    NAME = "herschel_bulkley"

    hb_consistency: float = 1.0e-3
    hb_index: float = 1.0
    yield_stress: float = 0.0
    friction_angle: float = 0.0
    papanastasiou_m: float = 1000.0
    viscosity_max: float = 0.0

    PARAMETERS = (
        P("hb_consistency", "float", 1.0e-3, "Pa s^n",
          "herschel_bulkley: consistency k in tau = tau_y + k gdot^n", 0.0, low_open=True,
          group="fluid"),
        P("hb_index", "float", 1.0, "-",
          "herschel_bulkley: flow index n (1 Bingham, < 1 shear thinning)", 0.0,
          low_open=True, group="fluid"),
        P("yield_stress", "float", 0.0, "Pa",
          "herschel_bulkley: yield stress tau_y (the cohesion c with a friction angle)", 0.0,
          group="fluid"),
        P("friction_angle", "float", 0.0, "deg",
          "herschel_bulkley: Mohr-Coulomb friction angle, tau_y = c + max(p, 0) tan(angle)",
          0.0, 90.0, high_open=True, group="fluid"),
        P("papanastasiou_m", "float", 1000.0, "s",
          "herschel_bulkley: regularisation m of Papanastasiou (1987), mu = ... + tau_y "
          "(1 - exp(-m gdot)) / gdot", 0.0, low_open=True, group="fluid"),
        P("viscosity_max", "float", 0.0, "Pa s",
          "herschel_bulkley: cap of the apparent viscosity (required); with an explicit "
          "viscous term it limits dt <= visc_number l0^2 rho / viscosity_max", 0.0,
          group="fluid"),
    )
    SUMMARY = "viscoplastic, Papanastasiou-regularised; physics/rheology.py"
    IMPLICIT_VISCOSITY = True

    def check(self, model):
        if self.viscosity_max <= 0:
            raise ConfigError("rheology = 'herschel_bulkley' needs viscosity_max > 0 "
                              "[Pa s], the cap of the apparent viscosity where the fluid "
                              "is nearly rigid: e.g. 10-1000 times the apparent "
                              "viscosity of the sheared fluid (a larger cap costs CG "
                              "iterations of the implicit viscous step; with "
                              "viscous_integration = 'explicit', dt <= visc_number l0^2 "
                              "rho / viscosity_max)")
        if model.boundaries.holds_particles:
            raise ConfigError("an inflow or level outlet with a non-Newtonian rheology is "
                              "not built (the buffer's apparent viscosity is not defined): "
                              "use rheology = 'newtonian', or periodic ends")

    def fields(self, model):
        cap = self.viscosity_max / model.rho
        # wall and dummy particles keep the cap (a wall plane's pairs take the fluid
        # particle's own viscosity); fluid rows are renewed at every step's start
        return (Field("nu_app", cap, "m^2/s",
                      "apparent viscosity of the non-Newtonian rheology, mu_app / rho"),)

    def prepare(self, ctx):
        m = ctx.model
        fluid = ctx.fluid
        ctx.strain = ops.strain_rate(ctx.geometry(), ctx.state.u, m.weight, m.c_gradient,
                                     rows=fluid, wall_mirror=ctx.wall_mirror())
        apparent_viscosity(ctx.strain, ctx.state.p, fluid, ctx.state.fields["nu_app"],
                           rho=m.rho, consistency=self.hb_consistency, index=self.hb_index,
                           yield_stress=self.yield_stress,
                           friction_angle=self.friction_angle,
                           regularisation=self.papanastasiou_m,
                           viscosity_max=self.viscosity_max)

    def viscosity(self, ctx):
        return ctx.state.fields["nu_app"], None

    def viscosity_bound(self, model) -> float:
        return self.viscosity_max / model.rho


def apparent_viscosity(gdot, p, rows, out, *, rho: float, consistency: float,
                       index: float, yield_stress: float, friction_angle: float,
                       regularisation: float, viscosity_max: float):
    """Write the capped Herschel-Bulkley ``mu_app / rho`` [m^2/s] into ``out`` for ``rows``
    (others untouched). ``gdot`` [1/s] and ``p`` [Pa] are (N,) arrays; ``friction_angle``
    in degrees, ``regularisation`` Papanastasiou's ``m`` [s]."""
    _jit.herschel_bulkley(np.asarray(rows, dtype=np.int64), np.asarray(gdot, float),
                          np.asarray(p, float), float(rho), float(consistency), float(index),
                          float(yield_stress), math.tan(math.radians(friction_angle)),
                          float(regularisation), float(viscosity_max), out)
    return out


def plane_poiseuille(y, force: float, rho: float, gap: float, consistency: float,
                     index: float, yield_stress: float):
    """Steady velocity ``u(y)`` [m/s] of an (unregularised) Herschel-Bulkley fluid between
    plates at ``y = 0`` and ``gap``, driven by the body force ``force`` per unit mass.

    The shear stress grows linearly from the centre, ``tau = rho F |s|`` (``s = y - gap/2``);
    the fluid is a rigid plug where ``|s| < s0 = tau_y / (rho F)``, and outside it
    ``gdot = ((rho F |s| - tau_y) / k)^(1/n)``. Integrated from the wall (no slip),

        u = n / ((n + 1) rho F k^(1/n)) [(rho F h - tau_y)^((n+1)/n) - (rho F |s| - tau_y)^((n+1)/n)]

    with ``h = gap / 2`` and ``|s|`` taken as ``s0`` inside the plug (Bird, Dai & Yarusso
    1983, Rev. Chem. Eng. 1:1-70). Zero flow when ``tau_y >= rho F h``."""
    y = np.asarray(y, dtype=float)
    g = rho * abs(force)
    h = 0.5 * gap
    s = np.minimum(np.abs(y - h), h)
    a = (index + 1.0) / index
    wall = max(g * h - yield_stress, 0.0)
    here = np.maximum(g * s - yield_stress, 0.0)
    u = index / ((index + 1.0) * g * consistency ** (1.0 / index)) * (wall**a - here**a)
    return np.sign(force) * u


def inclined_layer(y, depth: float, rho: float, g: float, angle: float, consistency: float,
                   index: float, yield_stress: float, friction_angle: float = 0.0):
    """Steady velocity ``u(y)`` [m/s] of an (unregularised) Herschel-Bulkley layer of
    ``depth`` flowing down a plane inclined at ``angle`` (degrees), ``y`` measured from the
    bed (no slip) to the free surface, with the Mohr-Coulomb yield
    ``tau_y = c + p tan(phi)`` on the hydrostatic pressure ``p = rho g cos(angle) (h - y)``.

    The shear stress is ``rho g sin(angle) (h - y)``, so the excess over the yield stress is
    ``G' (h - y) - c`` with ``G' = rho g (sin(angle) - cos(angle) tan(phi))``: a rigid plug
    from ``h - c / G'`` up to the surface, and below it the profile of
    :func:`plane_poiseuille` with ``G'`` for ``rho F`` and ``h - y`` for ``|s|``. No flow
    where ``G' h <= c`` (the friction angle at least the slope's included)."""
    y = np.asarray(y, dtype=float)
    th, ph = np.radians(angle), np.radians(friction_angle)
    gp = rho * g * (np.sin(th) - np.cos(th) * np.tan(ph))
    if gp <= 0.0:
        return np.zeros_like(y)
    a = (index + 1.0) / index
    s = np.clip(depth - y, 0.0, depth)
    base = max(gp * depth - yield_stress, 0.0)
    here = np.maximum(gp * s - yield_stress, 0.0)
    return index / ((index + 1.0) * gp * consistency ** (1.0 / index)) * (base**a - here**a)
