"""Boundary conditions: walls with dummy layers, periodic axes, free outflow, recycling
inflow, a prescribed-level outlet."""
from .inflow import Inflow
from .outflow import Outflow
from .outlet import LevelOutlet
from .periodic import wrap
from .walls import PlaneWalls, copy_dummy_pressure

__all__ = ["Inflow", "LevelOutlet", "Outflow", "wrap", "PlaneWalls", "copy_dummy_pressure"]
