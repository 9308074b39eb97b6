"""Compiled assembly of the PPE matrix straight into CSR arrays.

Row ``r`` belongs to particle ``rows[r]`` (an unknown: fluid or wall, not on the surface);
``unk[j]`` is the unknown index of particle ``j`` or -1. ``in_ppe[j]`` marks fluid and wall
particles (dummies take no part). With ``a_ij = coef * K_ij`` (``K`` the Laplacian kernel,
the weight by default) the row reads
``(shift + sum_{j in ppe} a_ij) p_i - sum_{j unknown} a_ij p_j``: the assembled matrix is
``-lap`` (plus an optional compressibility shift), symmetric positive definite when every
cluster touches a Dirichlet (surface) particle.
"""
import numpy as np
from numba import njit, prange

from ...neighbors._jit import dist2
from ...weights._jit import laplacian_kernel


@njit(cache=True, parallel=True)
def fill_rows(rows, x, indptr, indices, unk, in_ppe, period, re, wkind, lkind, coef, shift,
              slot, a_indices, a_data, row_nnz):
    """One pass over the neighbour pairs: row ``r`` is written from ``slot[r]`` on (room for
    all its neighbours plus the diagonal), in column order, and its length goes to
    ``row_nnz[r]``; :func:`compact` then closes the gaps."""
    re2 = re * re
    for r in prange(rows.size):
        i = rows[r]
        pos = slot[r]
        diag_pos = -1
        diag = shift
        for q in range(indptr[i], indptr[i + 1]):
            j = indices[q]
            if not in_ppe[j]:
                continue
            r2 = dist2(x, i, j, period)
            if r2 >= re2:
                continue
            a = coef * laplacian_kernel(np.sqrt(r2), re, wkind, lkind)
            diag += a
            if unk[j] >= 0:
                if diag_pos < 0 and j > i:
                    diag_pos = pos
                    pos += 1
                a_indices[pos] = unk[j]
                a_data[pos] = -a
                pos += 1
        if diag_pos < 0:
            diag_pos = pos
            pos += 1
        a_indices[diag_pos] = r
        a_data[diag_pos] = diag
        row_nnz[r] = pos - slot[r]


@njit(cache=True, parallel=True)
def compact(slot, src_indices, src_data, indptr, indices, data):
    """Copy each row from its slot into the packed CSR arrays (``indptr`` from the row
    lengths)."""
    for r in prange(indptr.size - 1):
        a = slot[r]
        b = indptr[r]
        for q in range(indptr[r + 1] - b):
            indices[b + q] = src_indices[a + q]
            data[b + q] = src_data[a + q]

