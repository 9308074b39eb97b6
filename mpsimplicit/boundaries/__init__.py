"""Boundary conditions: walls with dummy layers, periodic axes, free outflow, recycling
inflow."""
from .inflow import Inflow
from .outflow import Outflow
from .periodic import wrap
from .walls import PlaneWalls, copy_dummy_pressure

__all__ = ["Inflow", "Outflow", "wrap", "PlaneWalls", "copy_dummy_pressure"]
