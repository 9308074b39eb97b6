"""Every boundary condition of the package, one line each, by its ``NAME``: the names a
checkpoint files their state under and the docs list."""
from __future__ import annotations

from .inflow import Inflow
from .moving_wall import MovingWall
from .outflow import Outflow
from .outlet import LevelOutlet
from .periodic import Periodic
from .pressure_reference import PressureReference

BOUNDARIES = {cls.NAME: cls for cls in (
    Periodic,               # periodic axes, minimum-image pairs
    Outflow,                # free outflow through a section
    Inflow,                 # recycling inflow (Shakibaeinia & Jin 2010)
    LevelOutlet,            # a tailwater level held at the end of a channel
    PressureReference,      # the level of a filled domain's pressure
    MovingWall,             # a wall group in prescribed rigid translation
)}


def name_of(condition) -> str:
    """The registry name of a condition."""
    if BOUNDARIES.get(condition.NAME) is not type(condition):
        raise ValueError(f"{type(condition).__name__} is not in boundaries/registry.py")
    return condition.NAME
