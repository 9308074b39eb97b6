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
finds free-surface particles inside a zone; the model warns the first time.
"""
from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from ..parameters import ConfigError, Parameter as P
from ..particles import FLUID
from . import _jit
from .interface import Coupling, Field, PhysicsModel
from .rheology import Newtonian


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
    permeability : (Z,) K [m^2]; forchheimer : (Z,) c_F (0: the Darcy law alone).
    """

    zones: np.ndarray
    porosity: np.ndarray
    permeability: np.ndarray
    forchheimer: np.ndarray

    @classmethod
    def from_parameters(cls, zones, porosity, permeability, zone_porosity=(),
                        zone_permeability=(), forchheimer=None) -> "PorousMedium":
        """The medium of the parameters of :class:`Darcy` (``forchheimer`` None: the
        Darcy law; 0: Ergun's coefficient)."""
        if not zones:
            raise ConfigError("a porous model needs porous_zones: boxes [[x_lo, y_lo, x_hi, "
                              "y_hi], ...] in 2D ([x_lo, y_lo, z_lo, x_hi, y_hi, z_hi] in "
                              "3D) [m]")
        boxes = []
        for z in zones:
            dim = len(z) // 2
            lo, hi = np.array(z[:dim], dtype=float), np.array(z[dim:], dtype=float)
            if np.any(hi <= lo):
                raise ConfigError(f"porous_zones entry {list(z)}: the upper corner must "
                                  f"exceed the lower one on every axis")
            boxes.append((lo, hi))
        if len({lo.size for lo, _ in boxes}) > 1:
            raise ConfigError("porous_zones mixes 2D boxes (4 numbers) and 3D ones (6)")
        nz = len(boxes)
        phi = _per_zone("porosity", porosity, zone_porosity, nz, low=0.0, high=1.0)
        perm = _per_zone("permeability", permeability, zone_permeability, nz, low=0.0)
        if np.any(perm <= 0):
            raise ConfigError("porous zones need permeability > 0 [m^2] (e.g. 5.5e-7 for "
                              "the seed's laminar porous bed; Kozeny-Carman gives K = d^2 "
                              "phi^3 / (180 (1 - phi)^2) for grains of size d)")
        c_f = np.zeros(nz)
        if forchheimer is not None:
            c_f = np.where(forchheimer > 0, forchheimer, ergun_forchheimer(phi))
        return cls(np.array(boxes), phi, perm, c_f)

    @property
    def dim(self) -> int:
        return int(self.zones.shape[2])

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

    def coefficients(self, x, u, dt: float, nu: float, out=None):
        """The step's per-particle ``(phi, D, c)``: porosity, drag rate and the pressure
        coefficient ``c = phi / (1 + dt D)`` (1 in clear fluid), ``D = nu phi / K + c_F
        phi |u| / sqrt K`` for the kinematic viscosity ``nu``, in one compiled pass
        (NumPy's masks and ``where``: 0.83 ms against 0.055 ms at 9,626 particles).
        ``out``: three (N,) arrays to write them into."""
        n = x.shape[0]
        phi, drag, c = out if out is not None else (np.empty(n), np.empty(n), np.empty(n))
        lo = np.ascontiguousarray(self.zones[:, 0])
        hi = np.ascontiguousarray(self.zones[:, 1])
        _jit.porous_coefficients(x, u, lo, hi, self.porosity,
                                 nu * self.porosity / self.permeability,
                                 self.forchheimer * self.porosity / np.sqrt(self.permeability),
                                 float(dt), phi, drag, c)
        return phi, drag, c

    def surface_inside(self, x, surface, fluid_mask) -> int:
        """How many free-surface fluid particles lie inside a zone (where this form
        moves the surface at ``phi`` times its speed; module docstring)."""
        rows = np.flatnonzero(surface & fluid_mask)
        return int(np.count_nonzero(self.inside(x[rows]))) if rows.size else 0


def _per_zone(name, value, values, nz, low, high=None):
    """``value`` for every zone, or ``values`` (one per zone, ``zone_<name>``)."""
    if not values:
        return np.full(nz, float(value))
    if len(values) != nz:
        raise ConfigError(f"zone_{name} has {len(values)} values for {nz} porous_zones: "
                          f"give one per zone, in the zones' order (or none, and {name} "
                          f"holds for all)")
    v = np.array(values, dtype=float)
    if np.any(v <= low) or (high is not None and np.any(v > high)):
        rng = f"{low:g} < value" + ("" if high is None else f" <= {high:g}")
        raise ConfigError(f"zone_{name} = {list(values)}: every value needs {rng}")
    return v


ZONE_PARAMETERS = (
    P("porous_zones", "boxes", [], "m",
      "porous zones: boxes [[x_lo, y_lo, x_hi, y_hi], ...] (3D: six numbers, lower corner "
      "then upper), fixed in space", group="porous"),
    P("porosity", "float", 0.4, "-", "porosity phi of the porous zones", 0.0, 1.0,
      low_open=True, group="porous"),
    P("permeability", "float", 0.0, "m^2",
      "permeability K of the porous zones (required with porous zones)", 0.0,
      group="porous"),
    P("zone_porosity", "vector", [], "-",
      "porosity of each porous zone, in porous_zones' order (empty: porosity for all)",
      group="porous"),
    P("zone_permeability", "vector", [], "m^2",
      "permeability of each porous zone, in porous_zones' order (empty: permeability for "
      "all)", group="porous"),
)
FORCHHEIMER = P("forchheimer", "float", 0.0, "-",
                "Forchheimer coefficient c_F of darcy_forchheimer (0: Ergun's 1.75 / "
                "sqrt(150 phi^3))", 0.0, group="porous")
#: the per-particle arrays of the step: porosity (written to output), drag rate and
#: pressure coefficient
FIELDS = (Field("porosity", 1.0, "-", "porosity at the step's start (1 in clear fluid)"),
          Field("porous_drag", 0.0, "1/s", "drag rate D of the porous zones", output=False),
          Field("porous_c", 1.0, "-", "pressure coefficient phi / (1 + dt D)",
                output=False))


class PorousZones(PhysicsModel):
    """Zones of a porous medium (module docstring); :class:`Darcy` and
    :class:`DarcyForchheimer` are its laws."""

    def medium(self) -> PorousMedium:
        raise NotImplementedError

    def check(self, model):
        pm = self.medium()
        if pm.dim != model.state.dim:
            raise ConfigError(f"porous_zones holds {pm.dim}D boxes ({2 * pm.dim} numbers "
                              f"each) and this case is {model.state.dim}D: a box needs "
                              f"{2 * model.state.dim} numbers, the lower corner then the "
                              f"upper one")
        if not isinstance(model.rheology, Newtonian):
            raise ConfigError("porous zones with rheology = 'herschel_bulkley' are not "
                              "built: the Darcy term needs one viscosity (use a newtonian "
                              "fluid, or no porous zones)")

    def fields(self, model):
        pm = self.medium()
        first, *rest = FIELDS
        return (Field(first.name, first.fill, first.unit, first.meaning,
                      initial=lambda state: pm.porosity_at(state.x)), *rest)

    def prepare(self, ctx):
        f = ctx.state.fields
        self.medium().coefficients(ctx.state.x, ctx.state.u, ctx.dt, ctx.model.nu,
                                   out=(f["porosity"], f["porous_drag"], f["porous_c"]))

    def coupling(self, ctx):
        f = ctx.state.fields
        return Coupling(body_scale=f["porosity"], drag=f["porous_drag"],
                        gradient_scale=f["porous_c"], source_scale=f["porous_c"])

    def observe_surface(self, ctx, surface):
        s = ctx.state
        if "porous_surface" in ctx.model.warned:
            return
        k = self.medium().surface_inside(s.x, surface, s.kind == FLUID)
        if k:
            ctx.model.warned.add("porous_surface")
            warnings.warn(f"{k} free-surface particles are inside a porous zone: this "
                          f"porous model carries the discharge velocity, so a free surface "
                          f"inside the medium moves at phi (the zone's porosity) times its "
                          f"true speed, and the water it holds is not corrected for the "
                          f"porosity (the model is meant for saturated, submerged beds; "
                          f"docs/method.md, 'Porous media')", RuntimeWarning, stacklevel=2)


@dataclass(frozen=True)
class NoPorousZones(PhysicsModel):
    """No porous zones: clear fluid everywhere."""

    NAME = "none"

    SUMMARY = "clear fluid"


@dataclass(frozen=True)
class Darcy(PorousZones):
    """Darcy's linear resistance (module docstring), for a pore Reynolds number below
    about 10 (seed Sec. 5.2.2)."""

    NAME = "darcy"

    porous_zones: tuple = ()
    porosity: float = 0.4
    permeability: float = 0.0
    zone_porosity: tuple = ()
    zone_permeability: tuple = ()

    PARAMETERS = ZONE_PARAMETERS
    SUMMARY = "linear resistance, pore Reynolds number below about 10"

    def __post_init__(self):
        object.__setattr__(self, "_medium", PorousMedium.from_parameters(
            self.porous_zones, self.porosity, self.permeability, self.zone_porosity,
            self.zone_permeability, self.forchheimer_coefficient()))

    def forchheimer_coefficient(self):
        return None

    def medium(self) -> PorousMedium:
        return self._medium


@dataclass(frozen=True)
class DarcyForchheimer(Darcy):
    """Darcy's law with Forchheimer's quadratic term (module docstring); ``forchheimer``
    0 takes Ergun's coefficient."""

    NAME = "darcy_forchheimer"

    forchheimer: float = 0.0

    PARAMETERS = ZONE_PARAMETERS + (FORCHHEIMER,)
    SUMMARY = "with the quadratic term"

    def forchheimer_coefficient(self):
        return self.forchheimer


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
