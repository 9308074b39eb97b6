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
from ..parameters import ConfigError
from ..particles import FLUID
from . import _jit

#: the largest density ratio of the validation (the bubbles); larger ones run and warn
DENSITY_RATIO_TESTED = 10.0


@dataclass
class Properties:
    """Per particle (N,): the first fluid's fraction ``C``, the density ``rho`` [kg/m^3]
    and the dynamic viscosity ``mu`` [Pa s]."""

    fraction: np.ndarray
    rho: np.ndarray
    mu: np.ndarray


class TwoFluids:
    """The two fluids: densities ``rho`` (2,), kinematic viscosities ``nu`` (2,), surface
    tension ``sigma`` [N/m] and the fraction's radius ``re`` [m]."""

    def __init__(self, rho, nu, sigma: float, re: float, capillary_cfl: float = 0.1):
        self.capillary_cfl = float(capillary_cfl)
        self.rho = np.asarray(rho, dtype=float)
        self.nu = np.asarray(nu, dtype=float)
        self.mu = self.rho * self.nu
        self.sigma = float(sigma)
        self.re = float(re)

    @classmethod
    def from_config(cls, cfg: dict) -> "TwoFluids | None":
        if cfg["multiphase"] == "none":
            if cfg["surface_tension"] > 0:
                raise ConfigError("surface_tension > 0 needs two fluids: set multiphase = "
                                  "'particle_fraction' (surface tension acts between them)")
            return None
        clash = [(k, v) for k, v, off in (("pressure", cfg["pressure"], "implicit"),
                                          ("rheology", cfg["rheology"], "newtonian"),
                                          ("porous", cfg["porous"], "none"),
                                          ("viscous_integration",
                                           cfg["viscous_integration"], "auto"))
                 if v != off and not (k == "viscous_integration" and v == "explicit")]
        if clash:
            k, v = clash[0]
            raise ConfigError(f"multiphase = 'particle_fraction' with {k} = {v!r} is not "
                              f"built: two fluids run with the implicit pressure, a "
                              f"Newtonian rheology, no porous zones and the explicit "
                              f"viscous term")
        ratio = max(cfg["rho"], cfg["rho_2"]) / min(cfg["rho"], cfg["rho_2"])
        if ratio > DENSITY_RATIO_TESTED:
            warnings.warn(f"two fluids with a density ratio of {ratio:.3g}: this model is "
                          f"validated up to {DENSITY_RATIO_TESTED:g} (the rising bubble and "
                          f"the static bubble); Hysing et al.'s ratio-1000 case runs, with "
                          f"no reference to compare it with (docs/validation-findings.md, "
                          f"item 7)", RuntimeWarning, stacklevel=3)
        return cls((cfg["rho"], cfg["rho_2"]), (cfg["nu"], cfg["nu_2"]),
                   cfg["surface_tension"], cfg["re_interface"] * cfg["l0"],
                   cfg["capillary_cfl"])

    def properties(self, geom, state) -> Properties:
        """``C``, ``rho`` and ``mu`` of every particle, at the positions of ``geom``."""
        n = state.n
        c = np.empty(n)
        _jit.phase_fraction(np.arange(n, dtype=np.uint32), geom.x, state.phase, state.kind,
                            geom.indptr, geom.indices, geom.period, self.re, c)
        rho = self.rho[1] + c * (self.rho[0] - self.rho[1])
        mu = self.mu[1] + c * (self.mu[0] - self.mu[1])
        return Properties(c, rho, mu)

    def check_phases(self, state):
        """Refuse a state whose fluid particles are all of one fluid, or which gives a
        non-fluid particle a phase."""
        fluid = state.kind == FLUID
        bad = state.phase[~fluid] != 0
        if bad.any():
            raise ConfigError(f"{int(bad.sum())} wall or dummy particles have phase 1: "
                              f"only fluid particles belong to a fluid")
        if not np.isin(state.phase[fluid], (0, 1)).all():
            raise ConfigError("particle phases must be 0 (the first fluid) or 1 (the second)")

    def time_step_limit(self, l0: float) -> float:
        """``capillary_cfl`` times Brackbill et al. (1992)'s capillary limit ``sqrt(rho_mean
        l0^3 / (2 pi sigma))`` (inf without surface tension)."""
        if self.sigma <= 0:
            return np.inf
        return float(self.capillary_cfl
                     * np.sqrt(self.rho.mean() * l0 ** 3 / (2.0 * np.pi * self.sigma)))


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
