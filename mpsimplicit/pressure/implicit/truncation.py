"""The compact-radius matrix of the AMG hierarchy: the PPE without its small entries.

A compact-radius Laplacian on the same unknowns is spectrally close to the wide-radius
PPE and several times sparser, so its hierarchy is cheaper to build and to apply while
CG still solves the PPE itself to the requested tolerance (measured at 36k unknowns:
setup 97 ms instead of 191 ms, 17 iterations instead of 16, solve 142 ms instead of 327
ms). :func:`truncated` makes it from the PPE's own entries; a :class:`Truncation` asks the
solver for it, so that the ``refresh`` policy renews the hierarchy from it without a
matrix object.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp

from . import _amg

@dataclass(frozen=True)
class Truncation:
    """A ``hierarchy_matrix`` for :meth:`AMGCG.solve`: the hierarchy is built from ``A``
    itself without its off-diagonal entries of magnitude below ``floor`` (:func:`truncated`),
    and renewed from it at every solve (policy ``"refresh"``) without a matrix object.
    ``kept_nnz``: the truncated rows' lengths if the caller counted them (the assembly
    does, in its own count pass), which saves the truncation's count pass."""
    floor: float
    kept_nnz: np.ndarray | None = field(default=None, compare=False)

def _sorted(A):
    """``A`` as CSR with sorted rows (itself when it is so: the assembly's matrices are)."""
    A = A if sp.isspmatrix_csr(A) else sp.csr_matrix(A)
    return A if A.has_sorted_indices else A.sorted_indices()

def _truncate(A, floor, row_nnz, place, upper, diag, kept_nnz=None):
    """:func:`truncated`'s two passes (:func:`._amg.truncate_count`, then
    :func:`._amg.truncate_fill`) into the arrays ``place(nnz)`` returns, ``(ptr, idx,
    val)`` with ``ptr`` 64-bit; ``upper`` and ``diag`` get each row's first entry past the
    diagonal and its diagonal. ``kept_nnz``: the rows' lengths, when the caller has them
    (:class:`Truncation`), in place of the count pass. Returns ``(ptr, idx, val)``."""
    A = _sorted(A)
    if kept_nnz is None:
        _amg.truncate_count(A.indptr, A.indices, A.data, float(floor), row_nnz)
    elif kept_nnz.size != A.shape[0]:
        raise ValueError(f"kept_nnz has {kept_nnz.size} row lengths for a matrix of "
                         f"{A.shape[0]} rows")
    else:
        row_nnz = kept_nnz
    ptr, idx, val = place(int(row_nnz.sum()))
    ptr[0] = 0
    np.cumsum(row_nnz, out=ptr[1:])
    _amg.truncate_fill(A.indptr, A.indices, A.data, float(floor), ptr, idx, val, upper, diag)
    return ptr, idx, val

def truncated(A: sp.csr_matrix, floor: float, kept_nnz=None) -> sp.csr_matrix:
    """``A`` (symmetric, off-diagonal entries negative) without its
    off-diagonal entries of magnitude below ``floor``, each dropped entry added to the
    diagonal (:func:`._amg.truncate_fill`), in new arrays. For the PPE matrix, whose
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
