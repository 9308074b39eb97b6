"""Conjugate gradients preconditioned by smoothed-aggregation AMG (pyamg).

Stopping rule (SciPy's): ``||b - A x|| <= max(rtol * ||b||, atol)``. Every solve returns a
:class:`SolveResult`; non-convergence is flagged in it and counted by the caller, never
silent.

The hierarchy is built from ``hierarchy_matrix`` when one is given: a compact-radius
Laplacian on the same unknowns is spectrally close to the wide-radius PPE and several times
sparser, so its hierarchy is cheaper to build and to apply while CG still solves the PPE
itself to the requested tolerance (measured at 36k unknowns: setup 97 ms instead of 191 ms,
17 iterations instead of 16, solve 142 ms instead of 327 ms).

Hierarchy policies
------------------
``"rebuild"``: a new hierarchy for every solve.

``"reuse"`` (default): a hierarchy stays in use over the following steps. Its rows are
keyed by particle id, so it still applies after the particles were reordered, some left
(outflow) or the free surface moved: the preconditioner is ``S^T M S + D_u^{-1}``, with
``S`` picking the rows the hierarchy knows, ``M`` its V-cycle, and Jacobi (``D_u`` the
diagonal of ``A``) for unknowns it does not know. That operator is symmetric positive
definite, so CG still converges to the same tolerance; only the iteration count grows as
the particles move away from the configuration the hierarchy was built on. The rebuild
rule is deterministic (a run repeats bit for bit, and a restart equals the uninterrupted
run): rebuild when

- there is no hierarchy, the caller gave no particle ids, or the last solve failed;
- fewer than ``min_coverage`` of the unknowns are known to the hierarchy;
- the extra iterations summed over the solves since the last rebuild, counted against the
  first solve after it, exceed ``rebuild_iterations`` (a rent-or-buy rule: the extra work
  paid by a stale hierarchy never exceeds about one setup, which costs about that many
  iterations). With the compiled CG an iteration is cheaper and a setup costs more of
  them: about 35 on the peer dam break (12k particles: setup 35 ms, iteration 1 ms), 15-20
  at 40k (setup 30-40 ms, iteration 2 ms). Default 30; measured on the peer dam break to
  0.7 s in one window: thresholds 10 / 20 / 30 took 86.1 / 86.3 / 79.9 s, with 264 / 194 /
  151 builds and AMG setup plus CG 26.5 / 25.7 / 23.7 ms a step (10 was the default
  before the CG was compiled);
- the hierarchy is ``max_age`` solves old.

Measured (dam break, 7.6k unknowns, 40 steps on one hierarchy): 15 iterations fresh, 16
after 4 steps, 18 after 12, 22 after 21, 28 after 40.
"""
from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
import scipy.linalg
import scipy.sparse as sp
from pyamg.aggregation import fit_candidates, standard_aggregation
from pyamg.strength import symmetric_strength_of_connection

from . import _pcg


@dataclass
class SolveResult:
    """Outcome of one linear solve."""

    iterations: int
    residual: float        # ||b - A x|| / ||b|| (0 when b = 0)
    converged: bool
    setup_time: float      # s, AMG hierarchy construction (0 when reused)
    solve_time: float      # s, CG iterations
    rebuilt: bool = False  # a new hierarchy was built for this solve


#: start of the Lanczos spectral-radius estimate's own generator (every build repeats)
SEED = 20260101


@dataclass
class Level:
    """One level of the hierarchy: its matrix, and (except on the coarsest) the
    prolongation from the next coarser level and the restriction ``R = P^T``."""
    A: sp.csr_matrix
    P: sp.csr_matrix | None = None
    R: sp.csr_matrix | None = None


def jacobi_spectral_radius(A: sp.csr_matrix, d: np.ndarray, steps: int = 15,
                           seed: int = SEED) -> float:
    """Largest eigenvalue of ``D^-1 A`` (``D = diag(d)``, ``A`` symmetric positive
    definite), as the largest Ritz value of ``steps`` Lanczos steps on the similar,
    symmetric ``D^-1/2 A D^-1/2`` from a fixed pseudo-random start (its own generator:
    NumPy's global state is not touched, and every build repeats bit for bit). A Ritz
    value is a lower bound; on a 190 x 190 lattice matrix of the compact radius (2.1 l0
    weights) it was 0.9% under pyamg's restarted Arnoldi estimate (tolerance 0.01)."""
    s = 1.0 / np.sqrt(d)
    n = A.shape[0]
    v = np.random.default_rng(seed).random(n) - 0.5
    v /= np.linalg.norm(v)
    v_old = np.zeros(n)
    alpha, beta = [], []
    b = 0.0
    for _ in range(min(steps, n)):
        w = s * (A @ (s * v)) - b * v_old
        a = float(w @ v)
        w -= a * v
        alpha.append(a)
        b = float(np.linalg.norm(w))
        if b <= 1e-14 * abs(a):
            break
        beta.append(b)
        v_old, v = v, w / b
    k = len(alpha)
    off = np.array(beta[:k - 1])
    T = np.diag(alpha) + np.diag(off, 1) + np.diag(off, -1)
    return float(np.linalg.eigvalsh(T)[-1])


def smoothed_aggregation(A: sp.csr_matrix, max_coarse: int = 500, max_levels: int = 10,
                         seed: int = SEED) -> list[Level]:
    """Smoothed-aggregation AMG levels (Vanek, Mandel & Brezina 1996) from pyamg's parts,
    as ``pyamg.smoothed_aggregation_solver`` builds them for a symmetric matrix with its
    defaults (symmetric strength of connection with theta 0, standard aggregation, the
    constant vector as near-null space, one Jacobi step of weight ``4/3 / rho(D^-1 A)`` on
    the tentative prolongator, ``R = P^T``, Galerkin coarse matrices), but with the
    spectral radius from :func:`jacobi_spectral_radius`. pyamg's restarted Arnoldi
    estimate took 65% of its build; on that lattice matrix (36,100 rows) this build takes
    28 ms against pyamg's 75 ms, with the same aggregates and fine-level matrix."""
    A = sp.csr_matrix(A)
    B = np.ones((A.shape[0], 1))
    levels = []
    while len(levels) < max_levels - 1 and A.shape[0] > max_coarse:
        C = symmetric_strength_of_connection(A, theta=0.0)
        aggregates, _ = standard_aggregation(C)
        T, B = fit_candidates(aggregates, B)
        d = A.diagonal()
        rho = jacobi_spectral_radius(A, d, seed=seed)
        DA = A.copy()
        DA.data /= np.repeat(d, np.diff(A.indptr))
        P = sp.csr_matrix(T - (4.0 / 3.0 / rho) * (DA @ T))
        R = sp.csr_matrix(P.T)
        levels.append(Level(A, P, R))
        A = sp.csr_matrix(R @ A @ P)
    levels.append(Level(A))
    return levels


class Hierarchy:
    """A smoothed-aggregation hierarchy (:func:`smoothed_aggregation`) applied as one
    V-cycle: one forward Gauss-Seidel sweep before the coarse correction, one backward
    sweep after it (the transpose, so the cycle is a symmetric operator, as CG needs), and
    the dense inverse of the coarsest level (at most ``max_coarse`` rows). pyamg's default,
    a symmetric sweep on each side, does twice the smoothing work; on the 40k dam break's
    PPE it took the same 14 CG iterations, and the solve took 57 ms against 44 ms with the
    single sweeps.

    Levels of at least ``2 BLOCK_ROWS`` rows are swept by block Gauss-Seidel, up to
    ``MAX_BLOCKS`` row blocks in parallel (:func:`._pcg.gauss_seidel_forward_blocks_from_zero`
    and its transpose); on the 40k PPE that took the V-cycle from 1.33 to 0.96 ms with the
    same 17 CG iterations.

    The cycle runs compiled (:mod:`._pcg`), inside the compiled CG: every level's matrix,
    restriction and prolongation are packed into flat CSR arrays with unsigned indices. It
    was earlier applied level by level through pyamg's Python-level smoothers, with the
    coarse levels converted from pyamg's 1x1-block BSR (whose Gauss-Seidel kernel was
    measured 15x slower than the CSR one).
    """

    MAX_COARSE = 500
    MAX_LEVELS = 10
    BLOCK_ROWS = 4096
    MAX_BLOCKS = 8

    def __init__(self, H: sp.csr_matrix):
        levels = smoothed_aggregation(H, self.MAX_COARSE, self.MAX_LEVELS)
        self.sizes = np.array([lvl.A.shape[0] for lvl in levels], dtype=np.int64)
        self.size = int(self.sizes[0])
        fine = [sp.csr_matrix(lvl.A, copy=True) for lvl in levels[:-1]]
        for m in fine:
            m.sum_duplicates()          # canonical: sorted rows, one entry per column
        a = _pack(fine)
        upper, diag = _diagonal_split(fine, self.sizes)
        r = _pack([lvl.R for lvl in levels[:-1]])
        p = _pack([lvl.P for lvl in levels[:-1]])
        coarse = levels[-1].A.toarray()
        # symmetric by construction; the pseudo-inverse only differs from the inverse on a
        # singular coarse operator (a closed domain without a pressure reference)
        coarse_inv = np.ascontiguousarray(scipy.linalg.pinvh(coarse))
        v_off = np.zeros(self.sizes.size + 1, dtype=np.int64)
        np.cumsum(self.sizes, out=v_off[1:])
        work = [np.zeros(int(v_off[-1])) for _ in range(3)]
        self.blocks = self.smoother_blocks(self.sizes)
        self.packed = (self.sizes, v_off, *a, upper, diag, *r, *p, coarse_inv, self.blocks,
                       *work)
        self.levels = levels
        self._none = np.empty(0, dtype=np.int64), np.empty(0, dtype=np.int64), np.empty(0)

    @classmethod
    def smoother_blocks(cls, sizes) -> np.ndarray:
        """Parallel blocks of each level's Gauss-Seidel sweeps: ``size // BLOCK_ROWS``, at
        most ``MAX_BLOCKS``, 1 (the serial sweep) for the small levels. A function of the
        sizes only, never of the thread count, so a run gives the same bits on any
        number of threads."""
        return np.array([max(1, min(cls.MAX_BLOCKS, int(n) // cls.BLOCK_ROWS))
                         for n in sizes], dtype=np.int64)

    def apply(self, b: np.ndarray) -> np.ndarray:
        """One V-cycle for ``A z = b`` from ``z = 0``."""
        z = np.zeros(self.size)
        unused = np.empty(0)            # the mapped path's buffers; not needed here
        _pcg.precondition(self.packed, *self._none, unused, unused,
                          np.ascontiguousarray(b, float), z)
        return z


def _diagonal_split(mats, sizes):
    """Per row of every level (sorted rows): the first entry past the diagonal and the
    diagonal (0 where absent), laid out like the level vectors (the coarsest level's part
    unused)."""
    upper = np.zeros(int(sizes.sum()), dtype=np.uint64)
    diag = np.zeros(int(sizes.sum()))
    off = 0
    for m in mats:
        n = m.shape[0]
        rows = np.repeat(np.arange(n), np.diff(m.indptr))
        # entries at or left of the diagonal, counted per row
        upto = np.bincount(rows[m.indices <= rows], minlength=n)
        upper[off:off + n] = m.indptr[:-1] + upto
        diag[off:off + n] = m.diagonal()
        off += n
    return upper, diag


def _pack(mats):
    """CSR matrices as flat arrays ``(ptr, idx, val, ptr_offsets, nz_offsets)``: matrix
    ``l`` is ``ptr[po[l]:po[l+1]]``, ``idx[no[l]:no[l+1]]``, ``val[no[l]:no[l+1]]``."""
    po = np.zeros(len(mats) + 1, dtype=np.int64)
    no = np.zeros(len(mats) + 1, dtype=np.int64)
    for k, m in enumerate(mats):
        po[k + 1] = po[k] + m.shape[0] + 1
        no[k + 1] = no[k] + m.nnz
    if not mats:
        return (np.zeros(1, np.uint64), np.zeros(0, np.uint32), np.zeros(0), po, no)
    ptr = np.concatenate([m.indptr for m in mats]).astype(np.uint64)
    idx = np.concatenate([m.indices for m in mats]).astype(np.uint32)
    val = np.concatenate([m.data for m in mats]).astype(np.float64)
    return ptr, idx, val, po, no


class AMGCG:
    """PCG with a smoothed-aggregation AMG preconditioner and a hierarchy reuse policy
    (module docstring)."""

    policies = ("reuse", "rebuild")

    def __init__(self, rtol: float = 1e-8, atol: float = 0.0, maxiter: int = 500,
                 policy: str = "reuse", rebuild_iterations: int = 30, max_age: int = 100,
                 min_coverage: float = 0.99):
        if policy not in self.policies:
            raise ValueError(f"unknown AMG policy {policy!r}; choose {self.policies}")
        self.rtol, self.atol, self.maxiter, self.policy = rtol, atol, int(maxiter), policy
        self.rebuild_iterations, self.max_age = int(rebuild_iterations), int(max_age)
        self.min_coverage = float(min_coverage)
        self.rebuilds = 0
        self.reset()

    def reset(self):
        """Drop the hierarchy; the next solve builds a new one."""
        self.hierarchy = None
        self.hierarchy_matrix = None   # what it was built from (kept for checkpoints)
        self.ids = None                # particle id of each hierarchy row
        self._slot = None              # id -> hierarchy row, -1 if unknown
        self.age = 0
        self.reference_iterations = 0
        self.extra_iterations = 0
        self.failed = False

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
        self.age = 0
        self.extra_iterations = 0
        self.reference_iterations = -1
        self.failed = False
        self.rebuilds += 1

    def _slots(self, ids):
        """Hierarchy row of each unknown (-1 where unknown to it)."""
        slot = np.full(ids.size, -1, dtype=np.int64)
        known = ids < self._slot.size
        slot[known] = self._slot[ids[known]]
        return slot

    def _needs_rebuild(self, ids, n, slot=None):
        """``slot``: :meth:`_slots` of ``ids`` when the caller has it."""
        if self.policy == "rebuild" or self.hierarchy is None or ids is None or self.failed:
            return True
        if self._slot is None or self.age >= self.max_age:
            return True
        if self.extra_iterations > self.rebuild_iterations:
            return True
        slot = self._slots(ids) if slot is None else slot
        return bool(np.count_nonzero(slot >= 0) < self.min_coverage * n)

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
            _pcg.inverse_diagonal(*_unsigned(A), A.data, dinv)
        else:
            dinv = 1.0 / np.asarray(diagonal, dtype=float)
        return known, slot[known], dinv

    def preconditioner(self, A, ids):
        """The preconditioner for ``A`` whose rows are the particles ``ids``, as a function
        ``r -> z``."""
        hier = self.hierarchy
        known, target, dinv = self._map(A, ids)
        hb, hz = np.zeros(hier.size), np.zeros(hier.size)

        def apply(r):
            z = np.zeros(A.shape[0])
            _pcg.precondition(hier.packed, known, target, dinv, hb, hz,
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
                "amg_ids": self.ids,
                "amg_counters": np.array([self.age, self.reference_iterations,
                                          self.extra_iterations, int(self.failed)])}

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
        age, ref, extra, failed = (int(v) for v in saved["amg_counters"])
        self.age, self.reference_iterations = age, ref
        self.extra_iterations, self.failed = extra, bool(failed)

    # -- the solve -------------------------------------------------------------------------
    def solve(self, A, b, x0=None, hierarchy_matrix=None, ids=None, diagonal=None):
        """Solve ``A x = b``; returns ``(x, SolveResult)``.

        ``hierarchy_matrix``: the SPD matrix (same rows as ``A``) to build a hierarchy from,
        or a function returning it (called only when a rebuild is due); default ``A``.
        ``ids``: a stable label (the particle id) of each row, which lets the hierarchy be
        reused over later solves; without it every solve builds its own.
        ``diagonal``: ``A``'s diagonal if the caller has it (the assembly does).
        """
        b = np.ascontiguousarray(b, dtype=float)
        nb = float(_pcg.norm(b))
        if A.shape[0] == 0 or nb == 0.0:
            return np.zeros(A.shape[0]), SolveResult(0, 0.0, True, 0.0, 0.0)
        t0 = time.perf_counter()
        ids = None if ids is None else np.asarray(ids, dtype=np.int64)
        slot = (self._slots(ids) if ids is not None and self._slot is not None
                and self.hierarchy is not None else None)
        rebuilt = self._needs_rebuild(ids, A.shape[0], slot)
        if rebuilt:
            H = hierarchy_matrix() if callable(hierarchy_matrix) else hierarchy_matrix
            # a copy of A: A may live in a workspace that the next assembly overwrites
            self._build(A.copy() if H is None else H, ids)
            slot = None
        known, target, dinv = self._map(A, ids, slot, diagonal)
        t1 = time.perf_counter()
        x, it, converged = pcg(A, b, self.hierarchy, (known, target, dinv), x0,
                               max(self.rtol * nb, self.atol), self.maxiter)
        t2 = time.perf_counter()
        A = sp.csr_matrix(A)
        res = float(_pcg.residual_norm(*_unsigned(A), np.ascontiguousarray(A.data, float),
                                       x, b, np.empty(b.size))) / nb
        self.age += 1
        if self.reference_iterations < 0:
            self.reference_iterations = it
        else:
            self.extra_iterations += max(0, it - self.reference_iterations)
        self.failed = not converged
        return x, SolveResult(it, res, converged, t1 - t0 if rebuilt else 0.0, t2 - t1,
                              rebuilt)


def _unsigned(A):
    """Row pointers and columns of a CSR matrix as the compiled kernels take them."""
    idx = A.indices.view(np.uint32) if A.indices.dtype == np.int32 else \
        A.indices.astype(np.uint32)
    return A.indptr.astype(np.uint64), idx


def pcg(A, b, hierarchy, mapping, x0, tol, maxiter):
    """Preconditioned conjugate gradients, compiled (:func:`._pcg.pcg`), with the V-cycle of
    ``hierarchy`` (through ``mapping = (known, target, dinv)``, see
    :meth:`AMGCG._map`); stops when ``||r|| <= tol``. Returns ``(x, iterations,
    converged)``."""
    A = sp.csr_matrix(A)
    n = A.shape[0]
    x = np.zeros(n) if x0 is None else np.array(x0, dtype=float)
    ptr, idx = _unsigned(A)
    hb, hz = np.zeros(hierarchy.size), np.zeros(hierarchy.size)
    r, z, p, q = (np.empty(n) for _ in range(4))
    it, converged = _pcg.pcg(ptr, idx, np.ascontiguousarray(A.data, float),
                             np.ascontiguousarray(b, float), x, float(tol), int(maxiter),
                             hierarchy.packed, *mapping, hb, hz, r, z, p, q)
    return x, int(it), bool(converged)
