"""Compiled assembly of the PPE matrix straight into CSR arrays.

Row ``r`` belongs to particle ``rows[r]`` (an unknown: fluid or wall, not on the surface);
``code[j]`` is the unknown index of particle ``j``, or marks it as a surface particle or
one outside the PPE (dummies take no part). With ``a_ij = coef * K_ij`` (``K`` the Laplacian kernel,
the weight by default) the row reads
``(shift + sum_{j in ppe} a_ij) p_i - sum_{j unknown} a_ij p_j``: the assembled matrix is
``-lap`` (plus an optional compressibility shift), symmetric positive definite when every
cluster touches a Dirichlet (surface) particle.
"""
import numpy as np
from numba import njit, prange



#: ``code[j]`` of a particle that is no unknown: a surface (Dirichlet) particle, which adds
#: to the diagonal only, or one outside the PPE (a dummy), which is skipped
DIRICHLET = np.uint32(0xFFFFFFFE)
OUTSIDE = np.uint32(0xFFFFFFFF)


@njit(cache=True, parallel=True)
def count_rows(rows, indptr, indices, code, kval, row_nnz, coef, floor, kept_nnz):
    """Entries of each row of the matrix (the diagonal and the unknown neighbours within
    the Laplacian's radius): the lengths :func:`fill_rows` then writes, counted without a
    branch. Counting first lets the fill write the packed CSR arrays straight away: 40k
    dam break, one process, interleaved, the same matrix: 7.9 ms for a fill into row
    slots sized by the neighbour rows plus the copy that packed them, 5.6 ms for this
    count (0.9 ms) and the fill.

    ``kept_nnz[r]`` gets the entries of row ``r`` that the AMG hierarchy's truncation at
    ``floor`` keeps (:func:`~._amg.truncate_count`'s count of the filled row: the
    diagonal and the off-diagonal entries ``coef K >= floor``, the fill's own product),
    so the renewal need not count them in a pass of its own. ``floor = inf``: no
    truncation asked (every row gets 1)."""
    for r in prange(rows.size):
        i = rows[r]
        c = 1
        kept = 1
        for q in range(np.uint64(indptr[i]), np.uint64(indptr[i + 1])):
            u = code[indices[q]]
            k = kval[q]
            unknown = u < DIRICHLET
            # the fill's own test, ``not k < 0`` (a NaN counts as the fill stores it)
            c += 1 if unknown & (not k < 0.0) else 0
            kept += 1 if unknown & (coef * k >= floor) else 0
        row_nnz[r] = c
        kept_nnz[r] = kept


@njit(cache=True, parallel=True)
def fill_rows(rows, indptr, indices, code, kval, coef, shift, row_start, a_indices, a_data,
              diagonal):
    """One pass over the neighbour pairs: row ``r`` (particle ``rows[r]``) is written from
    ``row_start[r]`` on (the CSR row pointers, from :func:`count_rows`'s lengths), in
    column order, and its diagonal goes to ``diagonal[r]``. ``code[j]`` is
    the unknown index of particle ``j``, or :data:`DIRICHLET` / :data:`OUTSIDE`.

    Every index here is unsigned (``rows``, ``code``, the write position), so no load or
    store pays Numba's negative-index test: 40k dam break, 1.7M nonzeros, one process,
    interleaved, against signed ``rows``, ``unk`` and position and a separate ``in_ppe``
    load: 11.5 / 8.7 -> 9.4 / 7.0 ms.

    ``kval[q]``: the Laplacian kernel of stored pair ``q``, -1 beyond ``re``
    (:func:`~mpsimplicit.weights._jit.pair_laplacian_kernel`, a vectorised pass)."""
    one = np.uint64(1)
    for r in prange(rows.size):
        i = rows[r]
        pos = np.uint64(row_start[r])
        diag_pos = pos
        placed = False
        diag = shift
        lo = indptr[i]
        hi = indptr[i + 1]
        for q in range(lo, hi):
            j = indices[q]
            u = code[j]
            if u == OUTSIDE:
                continue
            k = kval[q]
            if k < 0.0:                  # beyond re
                continue
            a = coef * k
            diag += a
            if u != DIRICHLET:
                if not placed and j > i:
                    diag_pos = pos
                    placed = True
                    pos += one
                a_indices[pos] = u
                a_data[pos] = -a
                pos += one
        if not placed:
            diag_pos = pos
            pos += one
        a_indices[diag_pos] = r
        a_data[diag_pos] = diag
        diagonal[r] = diag


@njit(cache=True, parallel=True)
def scale_pairs_by_density(rows, indptr, indices, ratio, kval):
    """``kval[q] *= (1 / ratio_i + 1 / ratio_j) / 2`` for the stored pairs of ``rows``
    within the Laplacian's radius (``kval >= 0``), ``ratio = rho / rho_0``: the pair
    coefficient of ``div((rho_0 / rho) grad p)`` with the pair's mean mobility ``1 / rho``,
    the pairing that the correction ``-(dt / rho_i) grad p`` gives the divergence, and
    symmetric (a variable-density PPE, ``physics/multiphase.py``)."""
    for r in prange(rows.size):
        i = rows[r]
        mi = 1.0 / ratio[i]
        for q in range(indptr[i], indptr[i + 1]):
            k = kval[q]
            if k >= 0.0:
                kval[q] = k * (0.5 * (mi + 1.0 / ratio[indices[q]]))


@njit(cache=True, parallel=True)
def dirichlet_rhs(rows, indptr, indices, kval, coef, known, out):
    """``out[r] = coef sum_j K_ij known_j`` over the pairs of row ``rows[r]`` within
    ``re``: the right-hand side's share of Dirichlet particles with a known pressure
    (``A_UU p_U = b_U - A_UD p_D``, ``A_UD = -coef K``); ``known`` is zero at every
    particle but those. ``kval`` as in :func:`fill_rows`."""
    for r in prange(rows.size):
        i = rows[r]
        acc = 0.0
        for q in range(indptr[i], indptr[i + 1]):
            k = kval[q]
            if k >= 0.0:
                acc += k * known[indices[q]]
        out[r] = coef * acc


