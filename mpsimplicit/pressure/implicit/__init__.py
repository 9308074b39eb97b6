"""Implicit (semi-implicit MPS) pressure: free surface, source term, assembly, AMG-CG."""
from .assembly import PPESystem, assemble
from .free_surface import detect as detect_free_surface, hydrostatic_surface_values
from .solver import AMGCG, SolveResult, Truncation, truncated
from .source import SOURCES, SourceInputs

__all__ = ["assemble", "truncated", "Truncation", "PPESystem", "detect_free_surface", "hydrostatic_surface_values", "AMGCG", "SolveResult", "SOURCES",
           "SourceInputs"]
