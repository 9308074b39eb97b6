"""The smoothed-aggregation AMG hierarchy of the PPE and its V-cycle.

:func:`smoothed_aggregation` builds the levels from pyamg's parts (Vanek, Mandel &
Brezina 1996); :class:`Hierarchy` packs them into flat arrays for the compiled V-cycle
(``linalg/_kernels.py``) and renews its finest level on new unknowns
(:meth:`Hierarchy.refreshed`, the ``refresh`` policy of ``policy.py``). A
:class:`CyclePreconditioner` hands the cycle, with the map of the unknowns it knows, to
the conjugate gradients (``linalg/cg.py``).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg
import scipy.sparse as sp
from pyamg.aggregation import fit_candidates, standard_aggregation
from pyamg.strength import symmetric_strength_of_connection

from ...linalg import _kernels
from ...workspace import Workspace
from . import _amg, blas
from .truncation import _truncate, truncated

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
    ``MAX_BLOCKS`` row blocks in parallel (:func:`.linalg._kernels.gauss_seidel_forward_blocks_from_zero`
    and its transpose); on the 40k PPE that took the V-cycle from 1.33 to 0.96 ms with the
    same 17 CG iterations.

    The cycle runs compiled (``linalg/_kernels.py``), inside the compiled CG: every level's
    matrix, restriction and prolongation are packed into flat CSR arrays with unsigned
    indices. Applied level by level through pyamg's Python-level smoothers instead, the
    coarse levels are pyamg's 1x1-block BSR, whose Gauss-Seidel kernel was measured 15x
    slower than the CSR one.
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
        _amg.rekey_prolongation(self._p0, self._r0, slot,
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
            _amg.diagonal_split(a[0][:n + 1], a[1][:H.nnz], a[2][:H.nnz], upper[:n],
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
        _kernels.precondition(self.packed, *self._none, unused, unused,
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
        _amg.diagonal_split(m.indptr.astype(np.uint64), m.indices.astype(np.uint32),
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


class CyclePreconditioner:
    """The V-cycle of ``hierarchy`` as the preconditioner of ``linalg.cg``, through
    ``mapping = (known, target, dinv)`` (``AMGCG``'s, solver.py: the unknowns the
    hierarchy knows, their rows in it, and Jacobi's ``1 / diag(A)`` for the others; all
    empty when the hierarchy's rows are the matrix's)."""

    def __init__(self, hierarchy: "Hierarchy", mapping):
        self.hierarchy, self.mapping = hierarchy, mapping

    def kernel_args(self):
        h = self.hierarchy
        known, target, dinv = self.mapping
        return (h.packed, known, target, dinv, _NO_VALUE, np.zeros(h.size),
                np.zeros(h.size))


_NO_VALUE = np.empty(0)
