"""Porous media, macroscopic: Darcy-Forchheimer resistance on the discharge velocity.

Named choices (``porous``): ``none``; ``darcy`` (the linear law, for a pore Reynolds
number below about 10, seed Sec. 5.2.2); ``darcy_forchheimer`` (with the quadratic term).

The form is the one of the seed's Chapter 5, after Huang et al. (2003), Shao (2010,
Coastal Eng. 57:304-316) and the generalised model of Nithiarasu, Seetharamu &
Sundararajan (1997, Int. J. Heat Mass Transfer 40:3955-3967). Particles carry the discharge
(superficial) velocity ``u``, the pore velocity times the porosity ``phi``, and ``p`` is the
pore (intrinsic) pressure. Per unit mass, for ``phi`` uniform in a zone::

    du/dt = phi (g - grad p / rho) + nu lap u - (nu phi / K) u - (c_F phi / sqrt K) |u| u

with the permeability ``K`` and, unless given, Ergun's ``c_F = 1.75 / sqrt(150 phi^3)``.
In clear fluid ``phi = 1``, ``K = inf``: the Navier-Stokes equations. Multiplied by
``rho / phi`` this is the Brinkman-Forchheimer equation with the effective viscosity
``mu / phi``; at rest it is hydrostatic on both sides, and in the bulk of a zone a steady
flow obeys Forchheimer's law ``f = (nu / K) u + (c_F / sqrt K) u^2``. (The ``phi^2`` on
the Forchheimer term in some texts belongs to the same law written for the pore velocity.)

Discretisation:

- The resistance is integrated implicitly (backward Euler, its quadratic part lagged):
  ``u^{n+1} = (u^n + dt (phi f + nu lap u - phi grad p / rho)) / (1 + dt D)``,
  ``D = nu phi / K + c_F phi |u^n| / sqrt K``, so a stiff drag (``dt D >> 1``, the
  usual case) sets no time-step limit and the steady state does not depend on ``dt``.
  With the implicit viscous step ``dt D`` joins its matrix's diagonal.
- The projection then moves ``u`` by ``-dt c grad p / rho`` with ``c = phi / (1 + dt D)``,
  and the PPE row of a particle is the Koshizuka-Oka one for the density ``rho / c``
  (its source divided by ``c``), the incompressibility condition of that update. The
  form is exact inside a zone and first order across its boundary (``grad c`` is left
  out).
- The particle number density stays ``n0`` everywhere: ``div u = 0`` holds for the
  discharge velocity, so particles moving with ``u`` stay evenly spread.

The zones are boxes fixed in space; ``phi`` and ``K`` are the zone's at a particle's
position at the start of each step (a sharp interface). The convective term inside a
zone is ``(u . grad) u``, not ``(u . grad)(u / phi) / phi``: negligible where the
resistance dominates, as in the seed's cases.

Limitation: a free surface inside a zone moves with the discharge velocity, at ``phi``
times its true speed (the pore velocity's), and the fluid a partly filled
zone holds is counted as if it filled the pores and the matrix. The form is for saturated
(submerged) porous beds, the seed's application. :meth:`PorousMedium.surface_inside`
finds free-surface particles inside a zone; the step logs a warning the first time.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..parameters import ConfigError
from . import _jit

def ergun_forchheimer(porosity: float) -> float:
    """Ergun's Forchheimer coefficient ``c_F = 1.75 / sqrt(150 phi^3)`` (Ergun 1952, Chem.
    Eng. Prog. 48:89-94, in the ``c_F / sqrt(K)`` form of Nield & Bejan)."""
    return 1.75 / np.sqrt(150.0 * porosity**3)


@dataclass
class PorousMedium:
    """Porous zones (axis-aligned boxes), each with its porosity, permeability and
    Forchheimer coefficient (a breakwater's core and armour, a layered bed). Where zones
    overlap, the first one listed holds.

    zones : (Z, 2, d) lower and upper corners [m]; porosity : (Z,) phi in (0, 1];
    permeability : (Z,) K [m^2]; forchheimer : (Z,) c_F (0: the Darcy law alone); nu :
    kinematic viscosity [m^2/s].
    """

    zones: np.ndarray
    porosity: np.ndarray
    permeability: np.ndarray
    forchheimer: np.ndarray
    nu: float

    @classmethod
    def from_config(cls, cfg: dict, dim: int) -> "PorousMedium | None":
        model = cfg["porous"]
        if model == "none":
            return None
        zones = cfg["porous_zones"]
        if not zones:
            raise ConfigError(f"porous = {model!r} needs porous_zones: boxes [[x_lo, y_lo, "
                              f"x_hi, y_hi], ...] in 2D ([x_lo, y_lo, z_lo, x_hi, y_hi, "
                              f"z_hi] in 3D) [m]")
        boxes = []
        for z in zones:
            if len(z) != 2 * dim:
                raise ConfigError(f"porous_zones entry {z}: a {dim}D box needs {2 * dim} "
                                  f"numbers, the lower corner then the upper one")
            lo, hi = np.array(z[:dim], dtype=float), np.array(z[dim:], dtype=float)
            if np.any(hi <= lo):
                raise ConfigError(f"porous_zones entry {z}: the upper corner must exceed "
                                  f"the lower one on every axis")
            boxes.append((lo, hi))
        nz = len(boxes)
        phi = _per_zone(cfg, "porosity", nz, low=0.0, high=1.0)
        perm = _per_zone(cfg, "permeability", nz, low=0.0)
        if np.any(perm <= 0):
            raise ConfigError(f"porous = {model!r} needs permeability > 0 [m^2] (e.g. "
                              f"5.5e-7 for the seed's laminar porous bed; Kozeny-Carman "
                              f"gives K = d^2 phi^3 / (180 (1 - phi)^2) for grains of size "
                              f"d)")
        if cfg["rheology"] != "newtonian":
            raise ConfigError("porous zones with rheology = 'herschel_bulkley' are not "
                              "built: the Darcy term needs one viscosity (use a newtonian "
                              "fluid, or no porous zones)")
        c_f = np.zeros(nz)
        if model == "darcy_forchheimer":
            c_f = np.where(cfg["forchheimer"] > 0, cfg["forchheimer"],
                           ergun_forchheimer(phi))
        return cls(np.array(boxes), phi, perm, c_f, cfg["nu"])

    def _zone_of(self, x) -> np.ndarray:
        """(N,) index of the first zone holding each position, -1 outside."""
        x = np.asarray(x)
        out = np.full(x.shape[0], -1)
        for z in range(len(self.zones) - 1, -1, -1):    # the first listed wins
            lo, hi = self.zones[z]
            out[np.all((x >= lo) & (x < hi), axis=1)] = z
        return out

    def inside(self, x) -> np.ndarray:
        """(N,) True where a position lies in a zone."""
        return self._zone_of(x) >= 0

    def porosity_at(self, x) -> np.ndarray:
        """(N,) porosity at the positions: the zone's inside one, 1 outside."""
        z = self._zone_of(x)
        return np.where(z >= 0, self.porosity[np.maximum(z, 0)], 1.0)

    def coefficients(self, x, u, dt: float):
        """The step's per-particle ``(phi, D, c)``: porosity, drag rate and the pressure
        coefficient ``c = phi / (1 + dt D)`` (1 in clear fluid), ``D = nu phi / K + c_F
        phi |u| / sqrt K``, in one compiled pass (NumPy's masks and ``where``: 0.83 ms
        against 0.055 ms at 9,626 particles)."""
        n = x.shape[0]
        phi, drag, c = np.empty(n), np.empty(n), np.empty(n)
        lo = np.ascontiguousarray(self.zones[:, 0])
        hi = np.ascontiguousarray(self.zones[:, 1])
        _jit.porous_coefficients(x, u, lo, hi, self.porosity,
                                 self.nu * self.porosity / self.permeability,
                                 self.forchheimer * self.porosity / np.sqrt(self.permeability),
                                 float(dt), phi, drag, c)
        return phi, drag, c

    def surface_inside(self, x, surface, fluid_mask) -> int:
        """How many free-surface fluid particles lie inside a zone (where this form
        moves the surface at ``phi`` times its speed; module docstring)."""
        rows = np.flatnonzero(surface & fluid_mask)
        return int(np.count_nonzero(self.inside(x[rows]))) if rows.size else 0


def _per_zone(cfg, name, nz, low, high=None):
    """``cfg[name]`` for every zone, or ``cfg["zone_" + name]`` (one value per zone)."""
    values = cfg.get("zone_" + name) or []
    if not values:
        return np.full(nz, float(cfg[name]))
    if len(values) != nz:
        raise ConfigError(f"zone_{name} has {len(values)} values for {nz} porous_zones: "
                          f"give one per zone, in the zones' order (or none, and {name} "
                          f"holds for all)")
    v = np.array(values, dtype=float)
    if np.any(v <= low) or (high is not None and np.any(v > high)):
        rng = f"{low:g} < value" + ("" if high is None else f" <= {high:g}")
        raise ConfigError(f"zone_{name} = {values}: every value needs {rng}")
    return v


def _cosh_ratio(a, b):
    """``cosh(a) / cosh(b)`` for ``0 <= a <= b`` without overflow."""
    return np.exp(a - b) * (1.0 + np.exp(-2.0 * a)) / (1.0 + np.exp(-2.0 * b))


def channel_over_porous_bed(y, depth: float, bed: float, porosity: float,
                            permeability: float, force: float, nu: float):
    """Steady laminar flow over and through a porous bed (the Darcy-Brinkman problem of
    Poulikakos & Kazmierczak 1987, J. Heat Transfer 109:653-662, seed Sec. 5.4.2) in the
    form :mod:`this module <mpsimplicit.physics.porous>` solves: ``u(y)`` [m/s].

    A wall at ``y = 0``, the bed (porosity ``phi``, permeability ``K``) up to ``y = bed``,
    clear fluid above it to a free surface (or symmetry plane, ``u' = 0``) at
    ``y = depth``; driven by the force per unit mass ``force`` (``g S0``). Bed:
    ``nu u'' - (nu phi / K) u + phi f = 0`` (Brinkman with ``mu_e = mu / phi``); clear:
    ``nu u'' + f = 0``; ``u`` and ``mu u'`` continuous at the bed's top. With
    ``s = sqrt(phi / K)``, ``U_D = f K / nu`` (Darcy's velocity) and ``G = f (depth -
    bed) / nu`` (the clear layer's shear rate at the bed)::

        u = U_D (1 - cosh(s (bed - y)) / cosh(s bed)) + G sinh(s y) / (s cosh(s bed))
        u = u(bed) + f ((depth - bed)^2 - (y - depth)^2) / (2 nu)      (clear fluid)
    """
    y = np.asarray(y, dtype=float)
    h, H = float(bed), float(depth)
    s = np.sqrt(porosity / permeability) if h > 0 else 0.0
    u_d = force * permeability / nu if h > 0 else 0.0
    shear = force * (H - h) / nu

    def porous_part(yy):
        yy = np.clip(yy, 0.0, h)
        sinh_ratio = (np.exp(s * (yy - h)) * (1.0 - np.exp(-2.0 * s * yy))
                      / (1.0 + np.exp(-2.0 * s * h)))
        return u_d * (1.0 - _cosh_ratio(s * (h - yy), s * h)) + shear * sinh_ratio / s

    if h <= 0:
        return force * (H**2 - (y - H) ** 2) / (2.0 * nu)
    clear = porous_part(np.array(h)) + force * ((H - h) ** 2 - (y - H) ** 2) / (2.0 * nu)
    return np.where(y < h, porous_part(y), clear)


def forchheimer_velocity(force: float, nu: float, permeability: float, c_f: float) -> float:
    """The uniform discharge velocity of Forchheimer's law, ``f = (nu / K) u + (c_F /
    sqrt K) u^2`` (the bulk of a zone, far from walls and interfaces) [m/s]."""
    a, b = c_f / np.sqrt(permeability), nu / permeability
    if a == 0:
        return force / b
    return float((-b + np.sqrt(b * b + 4.0 * a * force)) / (2.0 * a))
