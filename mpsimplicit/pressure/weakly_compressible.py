"""Weakly compressible MPS pressure (Shakibaeinia & Jin 2010, the seed thesis's variant).

Pressure is explicit, from the Tait equation of state on the predicted number density:
``p_i = (rho0 c0^2 / gamma) [ (n*_i / n0)^gamma - 1 ]`` (``gamma = 7`` for water), zero at
free-surface particles (seed Eq. 2.18). Negative values are clipped to zero, as in the
implicit variant, so the two differ only in how the positive pressure is found. The sound
speed ``c0`` should be at least 10 times the largest velocity (about 1% density variation);
the time step then obeys the acoustic limit ``dt <= cfl l0 / c0``.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import operators as ops
from ..boundaries import copy_dummy_pressure
from ..parameters import ConfigError, Parameter as P
from ..particles import DUMMY
from .density import PredictedDensity
from .implicit.solver import SolveResult


def tait(n_star, n0: float, rho: float, c0: float, gamma: float) -> np.ndarray:
    """Tait pressure (N,) [Pa] from the number density ratio ``n*/n0``."""
    return (rho * c0**2 / gamma) * ((n_star / n0) ** gamma - 1.0)


@dataclass(frozen=True)
class WeaklyCompressible:
    """WC-MPS (module docstring): the Tait exponent, the weight of the number density's
    neighbour smoothing, and the sound speed (or its factor on the case's velocity
    scale)."""

    NAME = "weakly_compressible"

    eos_gamma: float = 7.0
    density_smoothing: float = 0.0
    sound_speed: float = 0.0
    sound_speed_factor: float = 10.0

    PARAMETERS = (
        P("eos_gamma", "float", 7.0, "-", "Tait exponent gamma (weakly_compressible)", 0.0,
          low_open=True, group="pressure"),
        P("density_smoothing", "float", 0.0, "-",
          "weakly compressible: weight a of the neighbour average in n* before the "
          "equation of state, (1-a) n* + a n_bar (Koshizuka & Oka 1996, seed Sec. 7.2.3); "
          "0: off. a = 1 removes the short-wave restoring force (the still tank blew up); "
          "0.3 measured", 0.0, 1.0, high_open=True, group="pressure"),
        P("sound_speed", "float", 0.0, "m/s",
          "numerical sound speed c0 (weakly_compressible; 0: sound_speed_factor x the "
          "case's velocity scale)", 0.0, group="pressure"),
        P("sound_speed_factor", "float", 10.0, "-",
          "c0 as a multiple of the case's velocity scale when sound_speed = 0", 1.0,
          group="pressure"),
    )
    SUMMARY = "Tait equation of state, WC-MPS"

    def c0(self, model) -> float:
        """``c0`` [m/s]: ``sound_speed`` if given (> 0), else ``sound_speed_factor`` times
        the case's velocity scale (e.g. ``sqrt(2 g H)`` for a dam break)."""
        return (self.sound_speed if self.sound_speed > 0
                else self.sound_speed_factor * (model.velocity_scale or 0.0))

    def check(self, model):
        scale = model.velocity_scale
        if self.sound_speed <= 0 and not scale:
            raise ConfigError("sound_speed = 0 asks for c0 from the case's velocity "
                              "scale, and this model has none: give sound_speed > 0 [m/s]")
        c0 = self.c0(model)
        if scale and c0 < scale:
            raise ConfigError(f"sound_speed = {c0:g} m/s is below the estimated maximum "
                              f"velocity {scale:.3g} m/s: need c0 >= that (10x is usual; "
                              f"sound_speed_factor >= 1)")
        surface_pressure = model.options.surface.surface_pressure
        if surface_pressure != "zero":
            raise ConfigError(f"surface_pressure = {surface_pressure!r} sets "
                              "the PPE's Dirichlet values and needs pressure = 'implicit'; "
                              "the weakly compressible model takes its surface pressure "
                              "from the equation of state")

    def make_solver(self, model):
        return None

    def time_step_limit(self, model) -> float:
        """The acoustic limit ``cfl l0 / c0``."""
        c0 = self.c0(model)
        return model.time_options.cfl * model.l0 / c0 if c0 else np.inf

    def prepare(self, ctx):
        ctx.n_old = None

    def predicted_density(self, ctx) -> PredictedDensity:
        m = ctx.model
        n_star, count = ops.density_and_count(m.geometry(), m.weight, m.c_density.re)
        return PredictedDensity(n_star, count)

    def solve(self, ctx, density, dirichlet):
        """Tait pressure for fluid and wall particles, zero on the surface, clipped at
        zero, dummies copied from their wall particle. With ``density_smoothing = a > 0``
        the number density is first blended with its neighbour average (Koshizuka & Oka
        1996, seed Sec. 7.2.3): ``(1 - a) n* + a n_bar``. Returns ``(SolveResult, 0)``."""
        m = ctx.model
        with m.phase("equation_of_state"):
            s = m.state
            a = self.density_smoothing
            n_star = density.n_star
            if a > 0:
                n_bar = ops.neighbor_average(m.geometry(), n_star, m.weight,
                                             m.c_density.re, use=s.kind != DUMMY)
                n_star = (1.0 - a) * n_star + a * n_bar
            p = tait(n_star, m.c_density.n0, m.rho, self.c0(m), self.eos_gamma)
            p[dirichlet.mask | (s.kind == DUMMY)] = 0.0
            s.p[:] = np.maximum(p, 0.0)
            dirichlet.hold(s.p)
            copy_dummy_pressure(s)
        return SolveResult(0, 0.0, True, 0.0, 0.0), 0
