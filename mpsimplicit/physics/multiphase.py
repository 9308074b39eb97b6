"""Two immiscible fluids by particle fractions (``multiphase = "particle_fraction"``).

The particle-fraction MPS of Shakibaeinia & Jin (2012), "MPS mesh-free particle method for
multiphase flows", Comput. Methods Appl. Mech. Eng. 229-232:13-26, the seed's Chapter 6
(PF-MPS). Every fluid particle belongs to one fluid (``ParticleState.phase``: 0 the first,
``rho`` and ``nu``; 1 the second, ``rho_2`` and ``nu_2``). The fluid properties a particle
carries are those of its neighbourhood:

- the fraction of the first fluid ``C_i = sum_j W_ij [phase_j = 0] / sum_j W_ij`` over the
  fluid particles within ``re_interface`` (the particle itself included, with
  ``W = (1 - r/re)^3``, a weight finite at ``r = 0``); wall particles take the fraction of
  the fluid next to them;
- ``rho_i = C_i rho_1 + (1 - C_i) rho_2`` and ``mu_i = C_i mu_1 + (1 - C_i) mu_2``.

How they enter the step (``time_integration/semi_implicit.py``):

- viscosity: ``(1 / rho_i) [sum_j mu_ij (u_j - u_i) K_ij + (grad u)^T . grad mu]``: the
  variable-coefficient Laplacian with the harmonic pair mean ``mu_ij``, which keeps the
  shear stress continuous across a viscosity jump, and the part of ``div(2 mu D)`` it
  leaves out where ``mu`` varies (:func:`transposed_stress`, in the interface band only);
- pressure: the PPE becomes ``div((rho_0 / rho) grad p) = (rho_0 / dt) div u*`` (the
  source as in one fluid, with ``rho_0 = rho``), each pair's matrix entry taken with the
  pair's mean mobility ``(rho_0 / rho_i + rho_0 / rho_j) / 2``, so the matrix stays
  symmetric positive definite; the correction is ``u = u* - (dt / rho_i) grad p``, whose
  divergence pairs the two particles' mobilities the same way (with the pair's mean
  density in the matrix instead, a light particle next to heavy ones was corrected up to
  the density ratio times what the PPE assumed, and density ratios of 100 and 1000 blew
  up);
- surface tension (``physics/surface_tension.py``), the continuum surface force on the
  smooth fraction ``C``.

The fraction is smooth over about ``re_interface``: that is the interface's thickness in
density, viscosity and surface force. The particles keep their phase: the interface is
Lagrangian, no fraction is advected.
"""
from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from .. import operators as ops
from ..parameters import ConfigError, Parameter as P
from ..particles import FLUID
from ..weights import lattice_constants
from . import _jit, surface_tension
from .interface import Coupling, Field, PhysicsModel
from .porous import NoPorousZones
from .rheology import Newtonian

#: the largest density ratio of the validation (the bubbles); larger ones run and warn
DENSITY_RATIO_TESTED = 10.0


@dataclass
class Properties:
    """Per particle (N,): the first fluid's fraction ``C``, the density ``rho`` [kg/m^3]
    and the dynamic viscosity ``mu`` [Pa s]."""

    fraction: np.ndarray
    rho: np.ndarray
    mu: np.ndarray


def properties(geom, state, rho, mu, re: float, out: Properties | None = None):
    """``C``, ``rho`` and ``mu`` of every particle at the positions of ``geom``, for the
    two fluids' densities ``rho`` (2,) and viscosities ``mu`` (2,) and the fraction's
    radius ``re`` [m]; into ``out``'s arrays when given."""
    n = state.n
    c = np.empty(n) if out is None else out.fraction
    _jit.phase_fraction(np.arange(n, dtype=np.uint32), geom.x, state.phase, state.kind,
                        geom.indptr, geom.indices, geom.period, re, c)
    if out is None:
        return Properties(c, rho[1] + c * (rho[0] - rho[1]), mu[1] + c * (mu[0] - mu[1]))
    out.rho[:] = rho[1] + c * (rho[0] - rho[1])
    out.mu[:] = mu[1] + c * (mu[0] - mu[1])
    return out


SURFACE_TENSION = P("surface_tension", "float", 0.0, "N/m",
                    "multiphase: surface tension coefficient sigma between the two fluids "
                    "(CSF, Brackbill et al. 1992); 0: none", 0.0, group="multiphase")


class Multiphase(PhysicsModel):
    """The family's interface: the fluid's viscosity with an eddy viscosity, its density
    and the viscous bound of the time step."""

    def viscosity(self, ctx, nu, nu_t):
        """``(nu_eff, nu_molecular)`` for the viscous term, from the rheology's ``(nu,
        nu_molecular)`` and the closure's ``nu_t`` (None)."""
        raise NotImplementedError

    def density(self, ctx):
        """The density of every particle [kg/m^3]: a number, or (N,)."""
        raise NotImplementedError

    def viscosity_bound(self, model, nu: float) -> float:
        """The largest kinematic viscosity, given the rheology's bound ``nu``."""
        raise NotImplementedError


@dataclass(frozen=True)
class OneFluid(Multiphase):
    """One fluid (``rho``, ``nu`` or a rheology)."""

    NAME = "none"

    surface_tension: float = 0.0

    PARAMETERS = (SURFACE_TENSION,)
    SUMMARY = "one fluid"

    def __post_init__(self):
        if self.surface_tension > 0:
            raise ConfigError("surface_tension > 0 needs two fluids: set multiphase = "
                              "'particle_fraction' (surface tension acts between them)")

    def check(self, model):
        if model.state.phase.any():
            raise ConfigError("the case gives particles a second fluid (phase 1), and "
                              "multiphase = 'none': set multiphase = 'particle_fraction'")

    def viscosity(self, ctx, nu, nu_t):
        nu_eff, nu_molecular = nu
        return (nu_eff if nu_t is None else nu_eff + nu_t), nu_molecular

    def density(self, ctx):
        return ctx.model.rho

    def viscosity_bound(self, model, nu: float) -> float:
        return nu


@dataclass(frozen=True)
class ParticleFraction(Multiphase):
    """Two fluids by particle fractions (module docstring): the second fluid's density
    ``rho_2`` and viscosity ``nu_2``, the surface tension ``sigma`` (CSF,
    ``physics/surface_tension.py``), the capillary time-step factor and the fraction's
    radius (a multiple of ``l0``)."""

    NAME = "particle_fraction"

    rho_2: float = 1.204
    nu_2: float = 1.5e-5
    surface_tension: float = 0.0
    capillary_cfl: float = 0.1
    re_interface: float = 3.0

    PARAMETERS = (
        P("rho_2", "float", 1.204, "kg/m^3",
          "multiphase: density of the second fluid (phase 1; the case says which "
          "particles)", 0.0, low_open=True, group="multiphase"),
        P("nu_2", "float", 1.5e-5, "m^2/s",
          "multiphase: kinematic viscosity of the second fluid", 0.0, group="multiphase"),
        SURFACE_TENSION,
        P("capillary_cfl", "float", 0.1, "-",
          "multiphase with surface tension: dt <= capillary_cfl sqrt(rho_mean l0^3 / (2 pi "
          "sigma)), Brackbill et al. (1992)'s capillary limit (its stability bound is 1; "
          "at 0.1 the rising bubble's largest rise velocity is within 2% of that at half "
          "the step)", 0.0, 1.0, low_open=True, group="multiphase"),
        P("re_interface", "float", 3.0, "l0",
          "multiphase: radius of the particle fractions and of the interface's normal and "
          "curvature", 1.0, low_open=True, group="multiphase"),
    )
    SUMMARY = ("PF-MPS, Shakibaeinia & Jin 2012: density and viscosity from each "
               "particle's neighbourhood, a variable-density PPE (physics/multiphase.py)")

    def check(self, model):
        clash = [(k, v) for k, v, ok in (
            ("pressure", model.pressure.NAME, model.pressure.NAME == "implicit"),
            ("rheology", model.rheology.NAME, isinstance(model.rheology, Newtonian)),
            ("porous", model.porous.NAME, isinstance(model.porous, NoPorousZones)),
            ("viscous_integration", "implicit", not model.viscous.implicit)) if not ok]
        if clash:
            k, v = clash[0]
            raise ConfigError(f"multiphase = 'particle_fraction' with {k} = {v!r} is not "
                              f"built: two fluids run with the implicit pressure, a "
                              f"Newtonian rheology, no porous zones and the explicit "
                              f"viscous term")
        fluid = model.state.kind == FLUID
        bad = model.state.phase[~fluid] != 0
        if bad.any():
            raise ConfigError(f"{int(bad.sum())} wall or dummy particles have phase 1: "
                              f"only fluid particles belong to a fluid")
        if not np.isin(model.state.phase[fluid], (0, 1)).all():
            raise ConfigError("particle phases must be 0 (the first fluid) or 1 (the second)")
        if model.viscous.wall_velocity != "no_slip" and model.walls.slip.any():
            raise ConfigError("free-slip wall planes need wall_velocity = 'no_slip'")
        ratio = max(model.rho, self.rho_2) / min(model.rho, self.rho_2)
        if ratio > DENSITY_RATIO_TESTED:
            warnings.warn(f"two fluids with a density ratio of {ratio:.3g}: this model is "
                          f"validated up to {DENSITY_RATIO_TESTED:g} (the rising bubble and "
                          f"the static bubble); Hysing et al.'s ratio-1000 case runs, with "
                          f"no reference to compare it with", RuntimeWarning, stacklevel=4)

    def radius(self, model) -> float:
        return self.re_interface * model.l0

    def _pairs(self, model):
        """The two fluids' densities and dynamic viscosities, (2,) each."""
        rho = np.array([model.rho, self.rho_2])
        return rho, rho * np.array([model.nu, self.nu_2])

    def fields(self, model):
        rho, mu = self._pairs(model)

        def mixture(values):
            def initial(state):       # the sharp fraction, until the first step's
                c = np.where(state.phase == 1, 0.0, 1.0)
                return values[1] + c * (values[0] - values[1])
            return initial

        return (Field("phase", meaning="the fluid of each particle (0 the first, 1 the "
                      "second)"),
                Field("fraction", 1.0, "-", "fraction of the first fluid, of the last "
                      "step's start", initial=lambda state: np.where(state.phase == 1,
                                                                     0.0, 1.0)),
                Field("density", model.rho, "kg/m^3", "density of the last step's start",
                      initial=mixture(rho)),
                Field("mixture_mu", mu[0], "Pa s", "dynamic viscosity", output=False,
                      initial=mixture(mu)))

    def _properties(self, state) -> Properties:
        f = state.fields
        return Properties(f["fraction"], f["density"], f["mixture_mu"])

    def prepare(self, ctx):
        rho, mu = self._pairs(ctx.model)
        properties(ctx.geometry(), ctx.state, rho, mu, self.radius(ctx.model),
                   out=self._properties(ctx.state))

    def _mu(self, ctx, nu_t):
        p = self._properties(ctx.state)
        return p.mu if nu_t is None else p.mu + p.rho * nu_t

    def viscosity(self, ctx, nu, nu_t):
        # the kernels take nu = mu / rho_0 (harmonic mean of mu), scaled by rho_0 / rho_i
        # in add_acceleration; a turbulent nu_t adds rho_i nu_t to mu_i
        return self._mu(ctx, nu_t) / ctx.model.rho, float(min(ctx.model.nu, self.nu_2))

    def add_acceleration(self, ctx, acc):
        """``(1 / rho_i) [sum_j mu_ij (u_j - u_i) K_ij + (grad u)^T . grad mu]``: the
        viscous term in ``acc`` completed by its transposed part and divided by the
        density, then the surface force."""
        m, fluid = ctx.model, ctx.fluid
        p = self._properties(ctx.state)
        nu_t = m.turbulence.eddy_viscosity(ctx)
        transposed_stress(ctx.geometry(), ctx.state.u, self._mu(ctx, nu_t) / m.rho,
                          p.fraction, m.weight, m.c_gradient, fluid, acc)
        acc[fluid] *= (m.rho / p.rho[fluid])[:, None]
        if self.surface_tension > 0:
            c_int = lattice_constants(m.weight, self.radius(m), m.l0, ctx.state.dim)
            surface_tension.acceleration(ctx.geometry(), p.fraction,
                                         0.5 * (m.rho + self.rho_2), self.surface_tension,
                                         m.weight, c_int, fluid, acc)

    def coupling(self, ctx):
        # u = u* - (dt / rho_i) grad p (Shakibaeinia & Jin 2012), whose divergence pairs
        # the mobilities as the PPE's entries do (docs/method.md)
        rho = self._properties(ctx.state).rho
        return Coupling(gradient_scale=ctx.model.rho / rho,
                        density_ratio=rho / ctx.model.rho)

    def density(self, ctx):
        return self._properties(ctx.state).rho

    def viscosity_bound(self, model, nu: float) -> float:
        # mu / rho of a mixture lies between the two fluids' nu (monotone in C)
        return float(max(model.nu, self.nu_2))

    def time_step_limit(self, model) -> float:
        """``capillary_cfl`` times Brackbill et al. (1992)'s capillary limit ``sqrt(rho_mean
        l0^3 / (2 pi sigma))`` (inf without surface tension)."""
        if self.surface_tension <= 0:
            return np.inf
        rho_mean = 0.5 * (model.rho + self.rho_2)
        return float(self.capillary_cfl * np.sqrt(rho_mean * model.l0 ** 3
                                                  / (2.0 * np.pi * self.surface_tension)))


def transposed_stress(geom, u, mu, fraction, weight, c_grad, rows, out):
    """Add ``(grad u)^T . grad mu`` [Pa/s per m] to ``out`` (N, d) for the ``rows`` whose
    fraction lies strictly between 0 and 1 (elsewhere ``grad mu = 0``): the part of
    ``div(mu (grad u + grad u^T))`` that ``div(mu grad u)`` leaves out where the viscosity
    varies (incompressible flow), with the corrected gradient (exact for linear fields).
    Component ``i`` is ``sum_k (d u_k / d x_i) (d mu / d x_k)``."""
    rows = np.asarray(rows)
    band = rows[(fraction[rows] > 0.0) & (fraction[rows] < 1.0)]
    if not band.size:
        return out
    gmu = ops.gradient(geom, mu, weight, c_grad, rows=band, variant="corrected")
    for k in range(u.shape[1]):
        guk = ops.gradient(geom, u[:, k], weight, c_grad, rows=band, variant="corrected")
        out[band] += guk[band] * gmu[band, k][:, None]
    return out


def two_layer_poiseuille(y, force, rho, mu, H: float, h: float):
    """Steady velocity ``u(y)`` of two fluid layers between plates at rest at ``y = 0`` and
    ``y = H``, the interface at ``y = h``, the first fluid below (``rho[0]``, ``mu[0]``),
    driven by the body force ``force`` per unit mass along the plates (force per volume
    ``f_k = rho_k force``); ``u`` and the shear stress ``mu u'`` continuous at ``h``:
    ``u1 = -f1 y^2 / (2 mu1) + A1 y``, ``u2 = -f2 (y - H)^2 / (2 mu2) + A2 (y - H)``."""
    y = np.asarray(y, dtype=float)
    f1, f2 = rho[0] * force, rho[1] * force
    m1, m2 = mu
    a1 = ((f1 * h**2 / (2 * m1) + f2 * (H - h) ** 2 / (2 * m2) + f1 * h * (H - h) / m2)
          / (h + (H - h) * m1 / m2))
    a2 = (m1 * a1 - f1 * h - f2 * (H - h)) / m2
    return np.where(y <= h, -f1 * y**2 / (2 * m1) + a1 * y,
                    -f2 * (y - H) ** 2 / (2 * m2) + a2 * (y - H))
