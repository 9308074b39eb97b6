"""Sparse linear algebra the solvers share: the conjugate-gradient solve (``cg.py``) and
its compiled loops (``_kernels.py``: products, Gauss-Seidel sweeps, the AMG V-cycle)."""
from .cg import CGResult, Jacobi, cg

__all__ = ["CGResult", "Jacobi", "cg"]
