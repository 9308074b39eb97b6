"""Conjugate gradients preconditioned by smoothed-aggregation AMG (pyamg).

Stopping rule (SciPy's): ``||b - A x|| <= max(rtol * ||b||, atol)``. Every solve returns a
:class:`SolveResult`; non-convergence is flagged in it and counted by the caller, never
silent.

The hierarchy is built from ``hierarchy_matrix`` when one is given: a compact-radius
Laplacian on the same unknowns is spectrally close to the wide-radius PPE and several times
sparser, so its hierarchy is cheaper to build and to apply while CG still solves the PPE
itself to the requested tolerance (measured at 36k unknowns: setup 97 ms instead of 191 ms,
17 iterations instead of 16, solve 142 ms instead of 327 ms). A :class:`Truncation` asks
for ``A`` itself restricted to its large entries (:func:`truncated`: for the PPE, the pairs
within a smaller radius, with the PPE's own coefficients).

Hierarchy policies
------------------
``"rebuild"``: a new hierarchy for every solve.

``"reuse"``: a hierarchy stays in use over the following steps. Its rows are
keyed by particle id, so it still applies after the particles were reordered, some left
(outflow) or the free surface moved: the preconditioner is ``S^T M S + D_u^{-1}``, with
``S`` picking the rows the hierarchy knows, ``M`` its V-cycle, and Jacobi (``D_u`` the
diagonal of ``A``) for unknowns it does not know. That operator is symmetric positive
definite, so CG still converges to the same tolerance; only the iteration count grows as
the particles move away from the configuration the hierarchy was built on.

``"refresh"`` (default): as ``"reuse"``, but at every solve the kept hierarchy's finest
level is renewed (:meth:`Hierarchy.refreshed`): the current compact-radius matrix as the
finest matrix, the prolongation's rows carried over by particle id, the coarse levels
kept. The renewed cycle is symmetric positive definite as well, and it does not go stale
at the finest level, which is where a kept hierarchy loses most: on the flume a kept
hierarchy went from 15 to 26 iterations in 30 steps, the renewed one stayed at 15-16.
A renewal from a truncation took 2.4 ms at 36k unknowns in a loop of its own (4.8 ms in a
step's profile, in a slower window: the truncation 2.8 ms of it), against 20-40 ms for a
build.

Both keeping policies rebuild by one deterministic rule (a run repeats bit for bit, and a
restart equals the uninterrupted run): rebuild when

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
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg
import scipy.sparse as sp
from pyamg.aggregation import fit_candidates, standard_aggregation
from pyamg.strength import symmetric_strength_of_connection

from ...workspace import Workspace
from . import _pcg, blas


@dataclass
class SolveResult:
    """Outcome of one linear solve."""

    iterations: int
    residual: float        # ||b - A x|| / ||b|| (0 when b = 0)
    converged: bool
    setup_time: float      # s, AMG hierarchy: built, renewed or mapped to these rows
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


#: Cholesky's inverse is taken when every pivot squared is above this fraction of the
#: largest diagonal entry (a definite coarse operator); else the pseudo-inverse
CHOLESKY_PIVOT_FLOOR = 1e-12


def coarse_inverse(coarse: np.ndarray) -> np.ndarray:
    """The inverse of the coarsest level's symmetric matrix: from its Cholesky factor
    (LAPACK ``potrf``/``potri``) when it is definite, else its pseudo-inverse (``pinvh``:
    a singular operator, a closed domain without a pressure reference). The coarsest level
    is the whole hierarchy when the PPE has at most ``MAX_COARSE`` unknowns, and the
    ``refresh`` policy renews it every step: at 453 unknowns (a dam break at L/15) the
    pseudo-inverse's eigendecomposition took 92 ms, 90% of the step, the Cholesky inverse
    6.6 ms, the two equal to 2e-15 of their largest entry."""
    a = np.asarray(coarse, dtype=float)
    if a.shape[0] == 0:
        return np.zeros((0, 0))
    c, info = scipy.linalg.lapack.dpotrf(a, lower=0)
    top = float(np.max(np.diag(a)))
    if info == 0 and top > 0 and float(np.min(np.diag(c))) ** 2 > CHOLESKY_PIVOT_FLOOR * top:
        inv, info = scipy.linalg.lapack.dpotri(c, lower=0)
        if info == 0:
            return np.ascontiguousarray(np.triu(inv) + np.triu(inv, 1).T)
    return np.ascontiguousarray(scipy.linalg.pinvh(a))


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

    def __init__(self, H: sp.csr_matrix | None = None, levels: list[Level] | None = None,
                 coarse_inv: np.ndarray | None = None):
        """The hierarchy of ``H`` (:func:`smoothed_aggregation`), or, given ``levels``,
        those levels as they are (``coarse_inv``: the coarsest matrix's inverse, when the
        caller has it)."""
        with blas.single_threaded():        # (blas.py: spinning BLAS threads)
            if levels is None:
                levels = smoothed_aggregation(H, self.MAX_COARSE, self.MAX_LEVELS)
            if coarse_inv is None:
                coarse_inv = coarse_inverse(levels[-1].A.toarray())
        fine = [_canonical(lvl.A) for lvl in levels[:-1]]
        sizes = np.array([lvl.A.shape[0] for lvl in levels], dtype=np.int64)
        # the packed arrays of :meth:`refreshed` (each renewal overwrites the last one's)
        self._workspace = Workspace()
        if len(levels) > 1:
            P0, R0 = levels[0].P, levels[0].R
            self._p0 = (P0.indptr.astype(np.int64), _u32(P0.indices), P0.data)
            self._p0_lengths = np.diff(self._p0[0])
            self._r0 = (R0.indptr.astype(np.int64), _u32(R0.indices), R0.data)
        self._assemble(levels, sizes, _pack(fine), _pack([lvl.R for lvl in levels[:-1]]),
                       _pack([lvl.P for lvl in levels[:-1]]), *_diagonal_split(fine, sizes),
                       coarse_inv)

    def _assemble(self, levels, sizes, a, r, p, upper, diag, coarse_inv):
        """Keep the packed levels (``a``, ``r``, ``p``: :func:`_pack` of the level
        matrices, restrictions and prolongations) and the work vectors."""
        self.levels, self.sizes, self.size = levels, sizes, int(sizes[0])
        self._a, self._r, self._p, self._upper, self._diag = a, r, p, upper, diag
        self.coarse_inv = coarse_inv
        v_off = np.zeros(sizes.size + 1, dtype=np.int64)
        np.cumsum(sizes, out=v_off[1:])
        self.v_off = v_off
        work = [np.zeros(int(v_off[-1])) for _ in range(3)]
        self.blocks = self.smoother_blocks(sizes)
        self.packed = (sizes, v_off, *a, upper, diag, *r, *p, coarse_inv, self.blocks, *work)
        self._none = np.empty(0, dtype=np.int64), np.empty(0, dtype=np.int64), np.empty(0)

    def refreshed(self, slot: np.ndarray, H: sp.csr_matrix | None = None,
                  A: sp.csr_matrix | None = None, floor: float = 0.0,
                  kept_nnz: np.ndarray | None = None) -> "Hierarchy":
        """This hierarchy with its finest level renewed, on the current unknowns: the
        finest matrix is ``H``, or else ``A`` truncated at ``floor`` (:func:`truncated`,
        written straight into the packed arrays); the prolongation's rows are carried over
        by particle, ``slot[k]`` the row of this hierarchy that unknown ``k`` was (-1: an
        unknown it did not know, whose row stays empty: the smoother alone reaches it).
        The coarser levels are kept as they are. The renewed hierarchy's packed arrays are
        this one's workspace: the next renewal overwrites them.

        A V-cycle whose smoother is a convergent splitting of the fine matrix, with
        ``R = P^T`` and a symmetric positive definite coarse operator, is itself
        symmetric positive definite, whether or not the coarse operator is the Galerkin
        product of the fine one: the cycle is the symmetrised smoother plus
        ``(I - M^-T A) P A_c^-1 P^T (I - A M^-1)``. So the renewed hierarchy is a valid CG
        preconditioner. What goes stale as particles move is mostly the finest level: on
        the flume (l0 = 0.005 m, a hierarchy built at step 800 and kept), 15 CG iterations
        fresh, 26 after 30 steps with the whole hierarchy kept, 15-16 over those 30 steps
        with the finest level renewed every step."""
        if self.levels is None:
            raise ValueError("renew the hierarchy that was built, not a renewed one")
        if len(self.levels) == 1:                  # the coarse level alone: a new inverse
            return Hierarchy(levels=[Level(_canonical(sp.csr_matrix(H)) if H is not None
                                           else truncated(A, floor, kept_nnz))])
        n = (H if H is not None else A).shape[0]
        a, upper, diag = self._finest(n, H, A, floor, kept_nnz)
        sizes = self.sizes.copy()
        sizes[0] = n
        ws = self._workspace
        slot = np.asarray(slot, dtype=np.int64)
        nnz = int(self._p0_lengths[slot[slot >= 0]].sum())
        p = _packed_with_first(self._p, n, nnz, ws, "p")
        r = _packed_with_first(self._r, self.levels[0].P.shape[1], nnz, ws, "r")
        _pcg.rekey_prolongation(self._p0, self._r0, slot,
                                (p[0][:n + 1].view(np.int64), p[1][:nnz], p[2][:nnz]),
                                (r[0][:int(self.sizes[1]) + 1].view(np.int64), r[1][:nnz],
                                 r[2][:nnz]))
        new = object.__new__(Hierarchy)
        new._workspace = None
        new._assemble(None, sizes, a, r, p, upper, diag, self.coarse_inv)
        return new

    def _finest(self, n, H, A, floor, kept_nnz):
        """The renewed finest level's packed matrix arrays (``H``, or ``A`` truncated at
        ``floor``) and every level's diagonals and upper bounds (the coarser levels' kept
        as they are), in the workspace: ``(a, upper, diag)``."""
        ws = self._workspace
        keep = slice(int(self.v_off[1]), None)
        upper = ws.get("upper", n + self._upper[keep].size, np.uint64)
        diag = ws.get("diag", upper.size, np.float64)
        upper[n:] = self._upper[keep]
        diag[n:] = self._diag[keep]
        if H is not None:
            H = _canonical(H if sp.isspmatrix_csr(H) else sp.csr_matrix(H))
            a = _packed_with_first(self._a, n, H.nnz, ws, "a")
            a[0][:n + 1] = H.indptr
            a[1][:H.nnz] = H.indices
            a[2][:H.nnz] = H.data
            _pcg.diagonal_split(a[0][:n + 1], a[1][:H.nnz], a[2][:H.nnz], upper[:n],
                                diag[:n])
            return a, upper, diag
        made = {}

        def place(nnz):                 # the finest level's places in the packed arrays
            made["a"] = packed = _packed_with_first(self._a, n, nnz, ws, "a")
            return packed[0][:n + 1].view(np.int64), packed[1][:nnz], packed[2][:nnz]

        _truncate(A, floor, ws.get("row_nnz", n, np.int64), place, upper[:n].view(np.int64),
                  diag[:n], kept_nnz)
        return made["a"], upper, diag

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


def _canonical(m):
    """``m`` with sorted column indices and no duplicates (what the compiled sweeps
    assume): itself when it is so, else a canonical copy."""
    if m.has_canonical_format:
        return m
    m = sp.csr_matrix(m, copy=True)
    m.sum_duplicates()
    return m


def _sorted(A):
    """``A`` as CSR with sorted rows (itself when it is so: the assembly's matrices are)."""
    A = A if sp.isspmatrix_csr(A) else sp.csr_matrix(A)
    return A if A.has_sorted_indices else A.sorted_indices()


def _u32(a):
    """Column indices as the compiled kernels take them (a view when already 32-bit)."""
    return a.view(np.uint32) if a.dtype == np.int32 else a.astype(np.uint32)


def _diagonal_split(mats, sizes):
    """Per row of every level (sorted rows): the first entry past the diagonal and the
    diagonal (0 where absent), laid out like the level vectors (the coarsest level's part
    unused)."""
    upper = np.zeros(int(sizes.sum()), dtype=np.uint64)
    diag = np.zeros(int(sizes.sum()))
    off = 0
    for m in mats:
        n = m.shape[0]
        _pcg.diagonal_split(m.indptr.astype(np.uint64), m.indices.astype(np.uint32),
                            m.data, upper[off:off + n], diag[off:off + n])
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
    ptr = np.zeros(int(po[-1]) if mats else 1, dtype=np.uint64)
    idx = np.empty(int(no[-1]), dtype=np.uint32)
    val = np.empty(int(no[-1]))
    for k, m in enumerate(mats):
        ptr[po[k]:po[k + 1]] = m.indptr
        idx[no[k]:no[k + 1]] = m.indices
        val[no[k]:no[k + 1]] = m.data
    return ptr, idx, val, po, no


def _packed_with_first(packed, rows, nnz, ws, name):
    """Arrays for :func:`_pack` output whose first matrix is replaced by one of ``rows``
    rows and ``nnz`` entries, in workspace ``ws`` under ``name``: the other matrices are
    copied (each one's row pointers count from its own first entry), the first one's
    places are left for the caller to fill. Returns ``(ptr, idx, val, po, no)``."""
    ptr, idx, val, po, no = packed
    po2 = po - po[1] + (rows + 1)
    po2[0] = 0
    no2 = no - no[1] + nnz
    no2[0] = 0
    ptr2 = ws.get(name + "_ptr", int(po2[-1]), np.uint64)
    idx2 = ws.get(name + "_idx", int(no2[-1]), np.uint32)
    val2 = ws.get(name + "_val", int(no2[-1]), np.float64)
    ptr2[rows + 1:] = ptr[int(po[1]):]
    idx2[nnz:] = idx[int(no[1]):]
    val2[nnz:] = val[int(no[1]):]
    return ptr2, idx2, val2, po2, no2


@dataclass(frozen=True)
class Truncation:
    """A ``hierarchy_matrix`` for :meth:`AMGCG.solve`: the hierarchy is built from ``A``
    itself without its off-diagonal entries of magnitude below ``floor`` (:func:`truncated`),
    and renewed from it at every solve (policy ``"refresh"``) without a matrix object.
    ``kept_nnz``: the truncated rows' lengths if the caller counted them (the assembly
    does, in its own count pass), which saves the truncation's count pass."""
    floor: float
    kept_nnz: np.ndarray | None = field(default=None, compare=False)


def _truncate(A, floor, row_nnz, place, upper, diag, kept_nnz=None):
    """:func:`truncated`'s two passes (:func:`._pcg.truncate_count`, then
    :func:`._pcg.truncate_fill`) into the arrays ``place(nnz)`` returns, ``(ptr, idx,
    val)`` with ``ptr`` 64-bit; ``upper`` and ``diag`` get each row's first entry past the
    diagonal and its diagonal. ``kept_nnz``: the rows' lengths, when the caller has them
    (:class:`Truncation`), in place of the count pass. Returns ``(ptr, idx, val)``."""
    A = _sorted(A)
    if kept_nnz is None:
        _pcg.truncate_count(A.indptr, A.indices, A.data, float(floor), row_nnz)
    elif kept_nnz.size != A.shape[0]:
        raise ValueError(f"kept_nnz has {kept_nnz.size} row lengths for a matrix of "
                         f"{A.shape[0]} rows")
    else:
        row_nnz = kept_nnz
    ptr, idx, val = place(int(row_nnz.sum()))
    ptr[0] = 0
    np.cumsum(row_nnz, out=ptr[1:])
    _pcg.truncate_fill(A.indptr, A.indices, A.data, float(floor), ptr, idx, val, upper, diag)
    return ptr, idx, val


def truncated(A: sp.csr_matrix, floor: float, kept_nnz=None) -> sp.csr_matrix:
    """``A`` (symmetric, off-diagonal entries negative) without its
    off-diagonal entries of magnitude below ``floor``, each dropped entry added to the
    diagonal (:func:`._pcg.truncate_fill`), in new arrays. For the PPE matrix, whose
    off-diagonal entries are ``-coef K(r)`` with a decreasing kernel ``K``, that is the
    same Laplacian on the pairs within the radius where ``coef K = floor``, with the
    surface particles' share of the diagonal kept whole: positive definite where every
    cluster of the kept pairs reaches a surface particle within ``A``'s radius.
    ``kept_nnz``: the rows' lengths after the truncation, if counted already."""
    n = A.shape[0]
    ptr, idx, val = _truncate(
        A, floor, np.empty(n, dtype=np.int64),
        lambda nnz: (np.empty(n + 1, dtype=np.int64), np.empty(nnz, dtype=np.uint32),
                     np.empty(nnz)),
        np.empty(n, dtype=np.int64), np.empty(n), kept_nnz)
    index = np.int32 if ptr[-1] < 2**31 else np.int64
    H = sp.csr_matrix((val, idx.astype(index), ptr.astype(index)), shape=(n, n), copy=False)
    H.has_canonical_format = True
    return H


class AMGCG:
    """PCG with a smoothed-aggregation AMG preconditioner and a hierarchy reuse policy
    (module docstring)."""

    policies = ("refresh", "reuse", "rebuild")

    def __init__(self, rtol: float = 1e-8, atol: float = 0.0, maxiter: int = 500,
                 policy: str = "refresh", rebuild_iterations: int = 30, max_age: int = 100,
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
            if isinstance(hierarchy_matrix, Truncation):
                H = truncated(A, hierarchy_matrix.floor, hierarchy_matrix.kept_nnz)
            else:
                H = hierarchy_matrix() if callable(hierarchy_matrix) else hierarchy_matrix
                # a copy: A may live in a workspace that the next assembly overwrites
                H = A.copy() if H is None else H
            self._build(H, ids)
            slot = None
        if rebuilt:                     # built on these rows: it applies directly
            hier, mapping = self.hierarchy, self.hierarchy._none
        else:
            hier, mapping = self._current(A, ids, hierarchy_matrix, slot, diagonal)
        t1 = time.perf_counter()
        x, it, converged = pcg(A, b, hier, mapping, x0, max(self.rtol * nb, self.atol),
                               self.maxiter)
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
        return x, SolveResult(it, res, converged, t1 - t0, t2 - t1, rebuilt)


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
