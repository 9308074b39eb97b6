"""Neighbour search (cell list) and the CSR neighbour format used everywhere."""
from .cell_list import NeighborList

__all__ = ["NeighborList"]
