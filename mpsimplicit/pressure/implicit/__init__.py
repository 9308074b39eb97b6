"""Implicit (semi-implicit MPS) pressure: source term, assembly, AMG-CG, the projection."""
from .assembly import PPESystem, assemble
from .projection import ImplicitPressure
from .solver import AMGCG, SolveResult
from .truncation import Truncation, truncated
from .source import SOURCES, SourceInputs

__all__ = ["assemble", "truncated", "Truncation", "PPESystem", "AMGCG", "SolveResult",
           "SOURCES", "SourceInputs", "ImplicitPressure"]
