"""Turbulence closures: the family's interface and its null model.

A closure is a :class:`~.interface.PhysicsModel` that also provides
``eddy_viscosity(ctx)``: the eddy viscosity ``nu_t`` (N,) [m^2/s] it computed in
``prepare``, added to the fluid's viscosity in the viscous term (the variable-coefficient
Laplacian with the harmonic pair mean), or None. Its variants are registered in
``physics/registry.py`` (``TURBULENCE``).
"""
from __future__ import annotations

from dataclasses import dataclass

from .interface import Field, PhysicsModel

#: The eddy viscosity a closure writes to every output frame.
NU_T = Field("nu_t", 0.0, "m^2/s", "eddy viscosity of the turbulence closure")


class Closure(PhysicsModel):
    """A turbulence closure (module docstring)."""

    def eddy_viscosity(self, ctx):
        """``nu_t`` (N,) [m^2/s] of the step, or None."""
        return None


@dataclass(frozen=True)
class Laminar(Closure):
    """No turbulence closure: the molecular (or apparent) viscosity alone."""

    NAME = "none"

    SUMMARY = "laminar"
