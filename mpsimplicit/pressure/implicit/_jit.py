"""Compiled assembly of the PPE matrix straight into CSR arrays.

Row ``r`` belongs to particle ``rows[r]`` (an unknown: fluid or wall, not on the surface);
``unk[j]`` is the unknown index of particle ``j`` or -1. ``in_ppe[j]`` marks fluid and wall
particles (dummies take no part). With ``a_ij = coef * w_ij`` the row reads
``(shift + sum_{j in ppe} a_ij) p_i - sum_{j unknown} a_ij p_j``: the assembled matrix is
``-lap`` (plus an optional compressibility shift), symmetric positive definite when every
cluster touches a Dirichlet (surface) particle.
"""
import numpy as np
from numba import njit, prange

from ...neighbors._jit import dist2
from ...weights._jit import weight


@njit(cache=True, parallel=True)
def count_row_entries(rows, x, indptr, indices, unk, period, re, row_nnz):
    re2 = re * re
    for r in prange(rows.size):
        i = rows[r]
        c = 1
        for q in range(indptr[i], indptr[i + 1]):
            j = indices[q]
            if unk[j] >= 0 and dist2(x, i, j, period) < re2:
                c += 1
        row_nnz[r] = c


@njit(cache=True, parallel=True)
def fill_rows(rows, x, indptr, indices, unk, in_ppe, period, re, wkind, coef, shift,
              a_indptr, a_indices, a_data):
    re2 = re * re
    for r in prange(rows.size):
        i = rows[r]
        pos = a_indptr[r]
        diag_pos = -1
        diag = shift
        for q in range(indptr[i], indptr[i + 1]):
            j = indices[q]
            if not in_ppe[j]:
                continue
            r2 = dist2(x, i, j, period)
            if r2 >= re2:
                continue
            a = coef * weight(np.sqrt(r2), re, wkind)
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
        a_indices[diag_pos] = r
        a_data[diag_pos] = diag

