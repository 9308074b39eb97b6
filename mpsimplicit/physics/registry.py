"""Every physics model of the package, one line each, by family and ``NAME``.

A family's option (``turbulence``, ``rheology``, ``porous``, ``multiphase``,
``shifting``) takes the names of its registry; ``"none"`` is the family's null model.
:mod:`mpsimplicit.options` builds the parameter table and the models from these.
"""
from __future__ import annotations

from .mixing_length import MixingLength
from .multiphase import OneFluid, ParticleFraction
from .porous import Darcy, DarcyForchheimer, NoPorousZones
from .rheology import HerschelBulkley, Newtonian
from .shifting import FickianShifting, NoShifting
from .sps import SPS
from .turbulence import Laminar


def _by_name(*classes) -> dict:
    return {cls.NAME: cls for cls in classes}


TURBULENCE = _by_name(
    Laminar,                # none
    SPS,                    # Gotoh, Shibahara & Sakai (2001)
    MixingLength,           # Prandtl (1925), van Driest (1956)
)
RHEOLOGY = _by_name(
    Newtonian,              # newtonian
    HerschelBulkley,        # Herschel & Bulkley (1926), Papanastasiou (1987)
)
POROUS = _by_name(
    NoPorousZones,          # none
    Darcy,                  # Darcy's law (seed Ch. 5)
    DarcyForchheimer,       # with Forchheimer's term (Shao 2010)
)
MULTIPHASE = _by_name(
    OneFluid,               # none
    ParticleFraction,       # Shakibaeinia & Jin (2012)
)
SHIFTING = _by_name(
    NoShifting,             # none
    FickianShifting,        # Lind et al. (2012)
)

#: family -> (registry, default, case-file group, what it chooses)
FAMILIES = {
    "turbulence": (TURBULENCE, "none", "fluid", "turbulence closure"),
    "rheology": (RHEOLOGY, "newtonian", "fluid", "fluid rheology"),
    "porous": (POROUS, "none", "porous",
               "porous zones (particles carry the discharge velocity, seed Ch. 5, Shao "
               "2010, for saturated beds)"),
    "multiphase": (MULTIPHASE, "none", "multiphase", "two immiscible fluids"),
    "shifting": (SHIFTING, "none", "collisions", "particle shifting after each step"),
}
