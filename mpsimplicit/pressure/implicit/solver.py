"""Conjugate gradients preconditioned by smoothed-aggregation AMG (pyamg).

Stopping rule (SciPy's): ``||b - A x|| <= max(rtol * ||b||, atol)``. Every solve returns a
:class:`SolveResult`; non-convergence is flagged in it and counted by the caller, never
silent.

Hierarchy policy ``"rebuild"``: a new hierarchy for each solve. The free-surface set (and so
the matrix size) changes from step to step, so an old hierarchy rarely fits; measured reuse
after a surface change cost 50+ iterations.

The hierarchy may be built from another SPD matrix than the one solved (``hierarchy_matrix``):
a compact-radius Laplacian on the same unknowns is spectrally close to the wide-radius PPE
and several times sparser, so its hierarchy is cheaper to build and to apply while CG still
solves the PPE itself to the requested tolerance (measured, 36k unknowns, 46 nonzeros a row:
setup 97 ms instead of 191 ms, 17 iterations instead of 16, solve 142 ms instead of 327 ms).
"""
from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
import pyamg
import scipy.sparse.linalg as spla


@dataclass
class SolveResult:
    """Outcome of one linear solve."""

    iterations: int
    residual: float        # ||b - A x|| / ||b|| (0 when b = 0)
    converged: bool
    setup_time: float      # s, AMG hierarchy construction
    solve_time: float      # s, CG iterations


class AMGCG:
    """PCG with a pyamg smoothed-aggregation V-cycle (symmetric Gauss-Seidel smoothing)."""

    policies = ("rebuild",)
    SEED = 20260101

    def __init__(self, rtol: float = 1e-8, atol: float = 0.0, maxiter: int = 500,
                 policy: str = "rebuild"):
        if policy not in self.policies:
            raise ValueError(f"unknown AMG policy {policy!r}; choose {self.policies}")
        self.rtol, self.atol, self.maxiter, self.policy = rtol, atol, int(maxiter), policy

    def solve(self, A, b, x0=None, hierarchy_matrix=None):
        """Solve ``A x = b``; returns ``(x, SolveResult)``. The AMG hierarchy is built from
        ``hierarchy_matrix`` (same shape, SPD) when given, else from ``A``."""
        nb = float(np.linalg.norm(b))
        if A.shape[0] == 0 or nb == 0.0:
            return np.zeros(A.shape[0]), SolveResult(0, 0.0, True, 0.0, 0.0)
        t0 = time.perf_counter()
        H = A if hierarchy_matrix is None else hierarchy_matrix
        # pyamg estimates spectral radii from a random start vector drawn from NumPy's global
        # generator; a fixed seed makes every solve reproducible (runs repeat bit for bit in
        # any process, so a restart equals the uninterrupted run), and the caller's generator
        # state is put back untouched
        rng_state = np.random.get_state()
        np.random.seed(self.SEED)
        try:
            ml = pyamg.smoothed_aggregation_solver(H, symmetry="hermitian", max_coarse=500,
                                                  coarse_solver="splu",
                                                  improve_candidates=None)
        finally:
            np.random.set_state(rng_state)
        M = ml.aspreconditioner(cycle="V")
        t1 = time.perf_counter()
        it = [0]

        def count(_):
            it[0] += 1

        x, info = spla.cg(A, b, x0=x0, rtol=self.rtol, atol=self.atol, maxiter=self.maxiter,
                          M=M, callback=count)
        t2 = time.perf_counter()
        res = float(np.linalg.norm(b - A @ x)) / nb
        converged = info == 0
        return x, SolveResult(it[0], res, converged, t1 - t0, t2 - t1)
