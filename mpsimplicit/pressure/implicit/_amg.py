"""Compiled loops of the AMG hierarchy's construction: the truncation of the PPE, the
renewal of the finest level (its prolongation carried over to new rows), the diagonals."""
import numpy as np
from numba import njit, prange


@njit(cache=True, parallel=True)
def truncate_count(indptr, indices, data, floor, row_nnz):
    """Entries of each row that :func:`truncate_fill` keeps: the diagonal and the
    off-diagonal entries of magnitude at least ``floor`` (counted without a branch)."""
    for r in prange(row_nnz.size):
        c = 0
        ru = np.uint32(r)
        for k in range(np.uint64(indptr[r]), np.uint64(indptr[r + 1])):
            keep = np.uint32(indices[k]) == ru or -data[k] >= floor
            c += 1 if keep else 0
        row_nnz[r] = c


@njit(cache=True, parallel=True)
def truncate_fill(indptr, indices, data, floor, out_ptr, out_idx, out_val, upper, diag):
    """The symmetric matrix ``(indptr, indices, data)`` (rows sorted, diagonal present,
    off-diagonal entries negative) without its off-diagonal entries of magnitude below
    ``floor``, each dropped entry added to the diagonal: the filtered matrix with the
    dropped couplings lumped, which keeps every row sum. For the PPE matrix, whose
    off-diagonal entries are ``-coef K(r)`` with ``K`` decreasing, that is the same
    Laplacian on the pairs within the radius where ``coef K = floor``. ``out_ptr`` (from
    :func:`truncate_count`) gives the rows' places; ``upper[r]`` gets the first entry past
    the diagonal and ``diag[r]`` the diagonal, as the V-cycle keeps them."""
    for r in prange(out_ptr.size - 1):
        pos = out_ptr[r]
        diag_pos = pos
        dropped = 0.0
        ru = np.uint32(r)
        for k in range(np.uint64(indptr[r]), np.uint64(indptr[r + 1])):
            j = np.uint32(indices[k])
            v = data[k]
            if j == ru:
                diag_pos = pos
            elif -v < floor:
                dropped += v
                continue
            out_idx[pos] = j
            out_val[pos] = v
            pos += 1
        d = out_val[diag_pos] + dropped
        out_val[diag_pos] = d
        diag[r] = d
        upper[r] = diag_pos + 1


@njit(cache=True, parallel=True)
def _take_rows(ptr, idx, val, rows, out_ptr, out_idx, out_val):
    """Row ``k`` of the output is row ``rows[k]`` of the input (empty where negative);
    ``out_ptr`` from the lengths (a prefix sum), then the rows in parallel."""
    n = rows.size
    out_ptr[0] = 0
    for k in range(n):
        s = rows[k]
        out_ptr[k + 1] = out_ptr[k] + (ptr[s + 1] - ptr[s] if s >= 0 else 0)
    for k in prange(n):
        s = rows[k]
        if s < 0:
            continue
        b = out_ptr[k]
        a = ptr[s]
        for q in range(ptr[s + 1] - a):
            out_idx[b + q] = idx[a + q]
            out_val[b + q] = val[a + q]


@njit(cache=True, parallel=True)
def _relabel_columns(ptr, idx, val, new_of, out_ptr, out_idx, out_val):
    """The matrix with column ``j`` renamed ``new_of[j]``, the columns with
    ``new_of[j] < 0`` dropped (row order kept)."""
    n = ptr.size - 1
    out_ptr[0] = 0
    for i in range(n):
        c = 0
        for q in range(ptr[i], ptr[i + 1]):
            if new_of[idx[q]] >= 0:
                c += 1
        out_ptr[i + 1] = out_ptr[i] + c
    for i in prange(n):
        b = out_ptr[i]
        for q in range(ptr[i], ptr[i + 1]):
            j = new_of[idx[q]]
            if j >= 0:
                out_idx[b] = j
                out_val[b] = val[q]
                b += 1


@njit(cache=True)
def rekey_prolongation(p_old, r_old, slot, p_new, r_new):
    """The finest level's prolongation and restriction carried over to new fine rows:
    row ``k`` of the new prolongation is row ``slot[k]`` of the old one (empty where
    ``slot[k] < 0``), and the new restriction is the old one with its columns renamed
    likewise (the transpose of the new prolongation, each row in the old column order).
    ``p_*`` / ``r_*``: ``(ptr, idx, val)`` CSR arrays, the new ones sized to hold the old
    entries. Returns the number of entries of each."""
    ptr, idx, val = p_old
    _take_rows(ptr, idx, val, slot, p_new[0], p_new[1], p_new[2])
    new_of = np.full(ptr.size - 1, -1, dtype=np.int64)
    for k in range(slot.size):
        if slot[k] >= 0:
            new_of[slot[k]] = k
    rptr, ridx, rval = r_old
    _relabel_columns(rptr, ridx, rval, new_of, r_new[0], r_new[1], r_new[2])
    return p_new[0][slot.size]


@njit(cache=True, parallel=True)
def diagonal_split(ptr, idx, val, upper, diag):
    """Per row of a canonical CSR matrix (sorted, no duplicates): ``upper[i]``, the first
    entry right of the diagonal, and ``diag[i]``, the diagonal (0 where absent)."""
    for i in prange(diag.size):
        d = 0.0
        u = ptr[i + 1]
        for k in range(ptr[i], ptr[i + 1]):
            j = idx[k]
            if j == i:
                d = val[k]
            if j > i:
                u = k
                break
        upper[i] = u
        diag[i] = d


@njit(cache=True, parallel=True)
def inverse_diagonal(ptr, idx, val, out):
    """``out[i] = 1 / a_ii`` (SciPy's ``diagonal()`` took 3.3 ms a step at 36k rows)."""
    for i in prange(out.size):
        d = 0.0
        for k in range(ptr[i], ptr[i + 1]):
            if idx[k] == i:
                d = val[k]
        out[i] = 1.0 / d


