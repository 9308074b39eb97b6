"""Boundary conditions: walls with dummy layers, periodic axes, free outflow."""
from .outflow import Outflow
from .periodic import wrap
from .walls import PlaneWalls, copy_dummy_pressure

__all__ = ["Outflow", "wrap", "PlaneWalls", "copy_dummy_pressure"]
