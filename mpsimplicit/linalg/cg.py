"""The conjugate-gradient solve of the package: the PPE and the implicit viscous steps.

``cg(A, b, x0, rtol=..., atol=..., maxiter=..., M=...)`` follows SciPy's conventions: it
stops when ``||b - A x|| <= max(rtol ||b||, atol)`` (the recursively updated residual),
and it returns the solution with a :class:`CGResult`. ``b`` may hold up to three
right-hand sides as columns (a velocity's components): they are solved in step, the
matrix read once an iteration for all, each column with its own stopping test. A column
``b_c = 0`` has the solution ``x_c = 0``. The preconditioner ``M`` is :class:`Jacobi` or
an AMG cycle (``pressure/implicit/hierarchy.py``, ``CyclePreconditioner``): any object
whose ``kernel_args()`` gives the compiled loop its cycle (or None for Jacobi) and
arrays. Non-convergence is flagged in the result, never silent.
"""
from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from . import _kernels

_NO_INDEX = np.empty(0, dtype=np.int64)
_NO_VALUE = np.empty(0)


@dataclass
class CGResult:
    """Outcome of one solve: the largest iteration count over the columns, the largest
    ``||r_c|| / ||b_c||`` CG ended with, whether every column met its tolerance, and the
    time of the iterations [s]."""

    iterations: int
    residual: float
    converged: bool
    solve_time: float


class Jacobi:
    """The diagonal preconditioner ``z = r / diag(A)``."""

    def __init__(self, diagonal):
        self.diagonal = np.ascontiguousarray(diagonal, dtype=np.float64)

    def kernel_args(self):
        return None, _NO_INDEX, _NO_INDEX, _NO_VALUE, self.diagonal, _NO_VALUE, _NO_VALUE


def unsigned(A):
    """Row pointers and columns of a CSR matrix as the compiled loops take them."""
    idx = A.indices.view(np.uint32) if A.indices.dtype == np.int32 else \
        A.indices.astype(np.uint32)
    return A.indptr.astype(np.uint64), idx


def cg(A, b, x0=None, *, rtol: float = 1e-8, atol: float = 0.0, maxiter: int = 500, M=None):
    """Solve ``A x = b`` (``A`` symmetric positive definite, SciPy CSR; ``b`` (n,) or
    (n, k), k <= 3) by preconditioned conjugate gradients from ``x0`` (default 0) until
    ``||b_c - A x_c|| <= max(rtol ||b_c||, atol)`` for every column; returns ``(x,
    CGResult)``, ``x`` shaped as ``b``. ``M``: :class:`Jacobi` (default: of ``A``'s
    diagonal) or an AMG cycle (module docstring)."""
    A = sp.csr_matrix(A)
    b = np.asarray(b, dtype=float)
    rows = np.ascontiguousarray(b.reshape(b.shape[0], -1).T)        # (k, n)
    k, n = rows.shape
    if k > 3:
        raise ValueError(f"cg solves up to 3 right-hand sides at once, got {k}")
    if M is None:
        M = Jacobi(A.diagonal())
    args = M.kernel_args()
    if args[0] is not None and k > 1:
        raise ValueError("the AMG cycle preconditions one right-hand side at a time")
    x = (np.zeros((k, n)) if x0 is None
         else np.array(np.asarray(x0, dtype=float).reshape(n, k).T, order="C"))
    nb = np.array([_kernels.norm(rows[c]) for c in range(k)])
    tol = np.maximum(rtol * nb, atol)
    zero = nb == 0.0
    x[zero] = 0.0                                # b_c = 0: x_c = 0, nothing to iterate
    tol[zero] = np.inf
    ptr, idx = unsigned(A)
    r, z, p, q = (np.empty((k, n)) for _ in range(4))
    rz, res = np.zeros(k), np.zeros(k)
    active, iters = np.zeros(k, dtype=np.bool_), np.zeros(k, dtype=np.int64)
    t0 = time.perf_counter()
    it = _kernels.block_cg(ptr, idx, np.ascontiguousarray(A.data, float), rows, x, tol,
                           int(maxiter), *args, r, z, p, q, rz, active, iters, res)
    solve_time = time.perf_counter() - t0
    rel = np.where(zero, 0.0, res / np.where(zero, 1.0, nb))
    out = x.T.reshape(b.shape) if b.ndim == 2 else x[0]
    return out, CGResult(int(it), float(rel.max(initial=0.0)), not bool(active.any()),
                         solve_time)
