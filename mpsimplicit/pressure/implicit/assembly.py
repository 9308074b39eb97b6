"""Assemble the pressure Poisson matrix ``A = -lap`` from the neighbour CSR.

Sign convention: the PPE ``lap p = -S`` is multiplied by -1, so ``A p = b`` with ``A``
symmetric positive definite and ``b = S`` (positive where particles are compressed).
Surface particles are Dirichlet ``p = 0``: their columns vanish and they keep no row. Dummy
particles are not unknowns and do not appear. The optional Ikeda et al. (2001)
compressibility adds ``rho alpha / dt^2`` to the diagonal.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np
import scipy.sparse as sp

from ...particles import DUMMY
from . import _jit


@dataclass
class PPESystem:
    """The assembled system: ``A`` (CSR), the particles of its rows, and the unknown map."""

    A: sp.csr_matrix
    rows: np.ndarray       # (M,) particle index of each unknown
    unknown: np.ndarray    # (N,) unknown index of each particle, -1 if none
    #: optional AMG-only matrix on the same rows, or a function returning it (built lazily)
    hierarchy_matrix: sp.csr_matrix | Callable[[], sp.csr_matrix] | None = None


def assemble(x, neighbors, kind, surface, weight, c, shift: float = 0.0, kind_lap: int = 0,
             coef: float | None = None) -> PPESystem:
    """Build the PPE matrix for the non-surface fluid and wall particles.

    Parameters
    ----------
    x : (N, d) positions; neighbors : NeighborList valid for ``x``; kind : (N,) int8;
    surface : (N,) bool free-surface (Dirichlet) flags; weight, c : weight function and the
    Laplacian's lattice constants; shift : extra diagonal (compressibility), 1/m^2;
    kind_lap, coef : Laplacian kernel variant (``weights.LAPLACIANS``) and its lattice
    coefficient (default: the weight kernel, ``2d/(lambda n0)``).
    """
    in_ppe = kind != DUMMY
    is_unknown = in_ppe & ~surface
    rows = np.flatnonzero(is_unknown).astype(np.int64)
    unknown = np.full(kind.size, -1, dtype=np.int64)
    unknown[rows] = np.arange(rows.size)
    # one pass over the pairs into slots sized by the neighbour rows, then packed
    slot = np.zeros(rows.size + 1, dtype=np.int64)
    np.cumsum(neighbors.indptr[rows + 1] - neighbors.indptr[rows] + 1, out=slot[1:])
    s_indices = np.empty(slot[-1], dtype=np.int32)
    s_data = np.empty(slot[-1])
    row_nnz = np.empty(rows.size, dtype=np.int64)
    if coef is None:
        coef = 2.0 * x.shape[1] / (c.lam * c.n0)
    _jit.fill_rows(rows, x, neighbors.indptr, neighbors.indices, unknown, in_ppe,
                   neighbors.period, c.re, weight.code, int(kind_lap), float(coef),
                   float(shift), slot,
                   s_indices, s_data, row_nnz)
    a_indptr = np.zeros(rows.size + 1, dtype=np.int32)
    np.cumsum(row_nnz, out=a_indptr[1:])
    a_indices = np.empty(a_indptr[-1], dtype=np.int32)
    a_data = np.empty(a_indptr[-1])
    _jit.compact(slot, s_indices, s_data, a_indptr, a_indices, a_data)
    m = rows.size
    A = sp.csr_matrix((a_data, a_indices, a_indptr), shape=(m, m))
    A.has_sorted_indices = True
    return PPESystem(A, rows, unknown)
