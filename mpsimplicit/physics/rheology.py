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

Limitations: the viscous term is explicit, so the time step obeys
``dt <= visc_number l0^2 rho / viscosity_max`` (``Model.time_step``): the cap is a
resolution of the unyielded region as much as a number, and a stiffer cap costs steps in
proportion. The pressure of the yield criterion is the last step's.
"""
from __future__ import annotations

import math

import numpy as np

from . import _jit

RHEOLOGY = ("newtonian", "herschel_bulkley")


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
