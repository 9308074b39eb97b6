"""The PPE's linear solver: conjugate gradients preconditioned by smoothed-aggregation AMG.

Stopping rule (SciPy's, ``linalg/cg.py``): ``||b - A x|| <= max(rtol * ||b||, atol)``.
Every solve returns a :class:`SolveResult`; non-convergence is flagged in it and counted
by the caller, never silent. The hierarchy (``hierarchy.py``) is built from the
compact-radius matrix the caller names (``truncation.py``), kept over steps and rebuilt
by the rule of ``policy.py``; its rows are keyed by particle id, so a kept hierarchy
applies to the next steps' unknowns.
"""
from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from ...linalg import _kernels, cg
from ...linalg.cg import unsigned
from . import _amg
from .hierarchy import CyclePreconditioner, Hierarchy
from .policy import POLICIES, RebuildRule
from .truncation import Truncation, truncated


@dataclass
class SolveResult:
    """Outcome of one linear solve."""

    iterations: int
    residual: float        # ||b - A x|| / ||b|| (0 when b = 0)
    converged: bool
    setup_time: float      # s, AMG hierarchy: built, renewed or mapped to these rows
    solve_time: float      # s, CG iterations
    rebuilt: bool = False  # a new hierarchy was built for this solve


class AMGCG:
    """PCG with a smoothed-aggregation AMG preconditioner and a hierarchy policy
    (``policy.py``: ``refresh``, ``reuse`` or ``rebuild``)."""

    policies = POLICIES

    def __init__(self, rtol: float = 1e-8, atol: float = 0.0, maxiter: int = 500,
                 policy: str = "refresh", rebuild_iterations: int = 30, max_age: int = 100,
                 min_coverage: float = 0.99):
        self.rule = RebuildRule(policy, int(rebuild_iterations), int(max_age),
                                float(min_coverage))
        self.rtol, self.atol, self.maxiter, self.policy = rtol, atol, int(maxiter), policy
        self.rebuilds = 0
        self.reset()

    def reset(self):
        """Drop the hierarchy; the next solve builds a new one."""
        self.hierarchy = None
        self.hierarchy_matrix = None   # what it was built from (kept for checkpoints)
        self.ids = None                # particle id of each hierarchy row
        self._slot = None              # id -> hierarchy row, -1 if unknown
        self.rule.age = self.rule.reference_iterations = self.rule.extra_iterations = 0
        self.rule.failed = False

    # -- hierarchy bookkeeping -------------------------------------------------------------
    def _build(self, H, ids):
        self.hierarchy = Hierarchy(H)
        self.hierarchy_matrix = H
        self.ids = None if ids is None else np.asarray(ids, dtype=np.int64).copy()
        if self.ids is not None and self.ids.size:
            self._slot = np.full(int(self.ids.max()) + 1, -1, dtype=np.int64)
            self._slot[self.ids] = np.arange(self.ids.size)
        else:
            self._slot = None
        self.rule.built()
        self.rebuilds += 1

    def _slots(self, ids):
        """Hierarchy row of each unknown (-1 where unknown to it)."""
        slot = np.full(ids.size, -1, dtype=np.int64)
        known = ids < self._slot.size
        slot[known] = self._slot[ids[known]]
        return slot

    def _needs_rebuild(self, ids, n, slot=None):
        """``slot``: :meth:`_slots` of ``ids`` when the caller has it."""
        keyed = ids is not None and self._slot is not None

        def known():
            return np.count_nonzero((self._slots(ids) if slot is None else slot) >= 0)

        return self.rule.due(self.hierarchy is not None, keyed, known, n)

    def _map(self, A, ids, slot=None, diagonal=None):
        """``(known, target, dinv)`` for the compiled preconditioner: the unknowns the
        hierarchy knows, their hierarchy rows, and ``1 / diag(A)`` for the Jacobi part.
        All empty when the hierarchy's rows are ``A``'s rows (it applies directly).
        ``slot`` (:meth:`_slots` of ``ids``) and ``diagonal`` (of ``A``) save recomputing
        them when the caller has them."""
        if ids is None or (self.ids.size == ids.size and np.array_equal(self.ids, ids)):
            return self.hierarchy._none
        if slot is None:
            slot = self._slots(np.asarray(ids, dtype=np.int64))
        known = np.flatnonzero(slot >= 0)
        if diagonal is None:
            A = sp.csr_matrix(A)
            dinv = np.empty(A.shape[0])
            _amg.inverse_diagonal(*unsigned(A), A.data, dinv)
        else:
            dinv = 1.0 / np.asarray(diagonal, dtype=float)
        return known, slot[known], dinv

    def _current(self, A, ids, hierarchy_matrix=None, slot=None, diagonal=None):
        """The hierarchy and the ``(known, target, dinv)`` map to apply it to ``A`` (rows:
        the particles ``ids``): under ``"refresh"`` the kept hierarchy with its finest
        level renewed from ``hierarchy_matrix`` (default ``A``), which then needs no map
        (renewed even when the unknowns are the ones it was built on: their matrix has
        changed); otherwise the kept hierarchy through :meth:`_map`."""
        hier = self.hierarchy
        if self.policy != "refresh" or ids is None:
            return hier, self._map(A, ids, slot, diagonal)
        slot = self._slots(np.asarray(ids, dtype=np.int64)) if slot is None else slot
        if isinstance(hierarchy_matrix, Truncation):
            hier = hier.refreshed(slot, A=A, floor=hierarchy_matrix.floor,
                                  kept_nnz=hierarchy_matrix.kept_nnz)
        else:
            H = hierarchy_matrix() if callable(hierarchy_matrix) else hierarchy_matrix
            hier = hier.refreshed(slot, H=A if H is None else H)
        return hier, hier._none

    def preconditioner(self, A, ids, hierarchy_matrix=None):
        """The preconditioner for ``A`` whose rows are the particles ``ids``, as a function
        ``r -> z`` (``hierarchy_matrix``: as in :meth:`solve`)."""
        hier, (known, target, dinv) = self._current(A, np.asarray(ids, dtype=np.int64),
                                                    hierarchy_matrix)
        hb, hz = np.zeros(hier.size), np.zeros(hier.size)

        def apply(r):
            z = np.zeros(A.shape[0])
            _kernels.precondition(hier.packed, known, target, dinv, hb, hz,
                                  np.ascontiguousarray(r, float), z)
            return z

        return apply

    # -- checkpoints -----------------------------------------------------------------------
    def state(self) -> dict:
        """What a restart needs to continue with the same hierarchy (bit for bit)."""
        if self.hierarchy is None or self.ids is None:
            return {}
        H = self.hierarchy_matrix
        return {"amg_data": H.data, "amg_indices": H.indices, "amg_indptr": H.indptr,
                "amg_ids": self.ids, "amg_counters": self.rule.counters()}

    def restore(self, saved: dict):
        self.reset()
        if "amg_data" not in saved:
            return
        n = saved["amg_indptr"].size - 1
        H = sp.csr_matrix((saved["amg_data"], saved["amg_indices"], saved["amg_indptr"]),
                          shape=(n, n))
        rebuilds = self.rebuilds
        self._build(H, saved["amg_ids"])
        self.rebuilds = rebuilds
        self.rule.restore(saved["amg_counters"])

    # -- the solve -------------------------------------------------------------------------
    def _hierarchy_for(self, A, ids, hierarchy_matrix, diagonal):
        """The hierarchy and its map for this solve, built anew when the rule says so;
        returns ``(hierarchy, mapping, rebuilt)``."""
        slot = (self._slots(ids) if ids is not None and self._slot is not None
                and self.hierarchy is not None else None)
        if not self._needs_rebuild(ids, A.shape[0], slot):
            return (*self._current(A, ids, hierarchy_matrix, slot, diagonal), False)
        if isinstance(hierarchy_matrix, Truncation):
            H = truncated(A, hierarchy_matrix.floor, hierarchy_matrix.kept_nnz)
        else:
            H = hierarchy_matrix() if callable(hierarchy_matrix) else hierarchy_matrix
            # a copy: A may live in a workspace that the next assembly overwrites
            H = A.copy() if H is None else H
        self._build(H, ids)
        return self.hierarchy, self.hierarchy._none, True     # built on these rows

    def solve(self, A, b, x0=None, hierarchy_matrix=None, ids=None, diagonal=None):
        """Solve ``A x = b``; returns ``(x, SolveResult)``.

        ``hierarchy_matrix``: the SPD matrix (same rows as ``A``) to build a hierarchy from,
        or a function returning it (called only when a rebuild is due); default ``A``.
        ``ids``: a stable label (the particle id) of each row, which lets the hierarchy be
        reused over later solves; without it every solve builds its own.
        ``diagonal``: ``A``'s diagonal if the caller has it (the assembly does).
        """
        b = np.ascontiguousarray(b, dtype=float)
        nb = float(_kernels.norm(b))
        if A.shape[0] == 0 or nb == 0.0:
            return np.zeros(A.shape[0]), SolveResult(0, 0.0, True, 0.0, 0.0)
        t0 = time.perf_counter()
        ids = None if ids is None else np.asarray(ids, dtype=np.int64)
        hier, mapping, rebuilt = self._hierarchy_for(A, ids, hierarchy_matrix, diagonal)
        t1 = time.perf_counter()
        x, out = cg(A, b, x0, rtol=self.rtol, atol=self.atol, maxiter=self.maxiter,
                    M=CyclePreconditioner(hier, mapping))
        t2 = time.perf_counter()
        A = sp.csr_matrix(A)
        res = float(_kernels.residual_norm(*unsigned(A), np.ascontiguousarray(A.data, float),
                                           x, b, np.empty(b.size))) / nb
        self.rule.record(out.iterations, out.converged)
        return x, SolveResult(out.iterations, res, out.converged, t1 - t0, t2 - t1, rebuilt)
