"""Assemble the pressure Poisson matrix ``A = -lap`` from the neighbour CSR.

Sign convention: the PPE ``lap p = -S`` is multiplied by -1, so ``A p = b`` with ``A``
symmetric positive definite and ``b = S`` (positive where particles are compressed).
Surface particles are Dirichlet ``p = 0``: their columns vanish and they keep no row. Dummy
particles are not unknowns and do not appear. The optional Ikeda et al. (2001)
compressibility adds ``rho alpha / dt^2`` to the diagonal.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from ...particles import DUMMY
from ...workspace import Workspace
from ...weights._jit import pair_laplacian_kernel
from . import _jit


@dataclass
class PPESystem:
    """The assembled system: ``A`` (CSR), the particles of its rows, and the unknown map."""

    A: sp.csr_matrix
    rows: np.ndarray       # (M,) particle index of each unknown
    unknown: np.ndarray    # (N,) unknown index of each particle, -1 if none
    #: optional AMG-only matrix on the same rows, a function returning it (built lazily),
    #: or a :class:`~.truncation.Truncation` of ``A``
    hierarchy_matrix: object = None
    #: (M,) diagonal of ``A``, as the assembly computed it
    diagonal: np.ndarray | None = None
    #: (M,) entries of each row that the truncation at ``amg_floor`` keeps (the
    #: assembly's count, for :class:`~.truncation.Truncation`); None without a floor
    kept_nnz: np.ndarray | None = None
    #: (M,) the right-hand side's share of Dirichlet particles with a known, non-zero
    #: pressure (``assemble(dirichlet_values=...)``), to add to ``b``; None without
    dirichlet_rhs: np.ndarray | None = None


def assemble(x, neighbors, kind, surface, weight, c, shift: float = 0.0, kind_lap: int = 0,
             coef: float | None = None, workspace: Workspace | None = None,
             amg_floor: float | None = None, density_ratio=None,
             dirichlet_values=None) -> PPESystem:
    """Build the PPE matrix for the non-surface fluid and wall particles.

    Parameters
    ----------
    x : (N, d) positions; neighbors : NeighborList valid for ``x``; kind : (N,) int8;
    surface : (N,) bool free-surface (Dirichlet) flags; weight, c : weight function and the
    Laplacian's lattice constants; shift : extra diagonal (compressibility), 1/m^2;
    kind_lap, coef : Laplacian kernel variant (``weights.LAPLACIANS``) and its lattice
    coefficient (default: the weight kernel, ``2d/(lambda n0)``); workspace : where the
    large arrays come from (:mod:`mpsimplicit.workspace`). The matrix then lives in the
    workspace's arrays and is overwritten by the next assembly with the same workspace;
    without one, every array is new. amg_floor : with it, the rows' lengths under the
    AMG hierarchy's truncation at this floor are counted too (``PPESystem.kept_nnz``).
    density_ratio : (N,) ``rho_i / rho_0`` of two fluids (``physics/multiphase.py``): the
    matrix is then ``-div((rho_0 / rho) grad)``, each pair's entry times the pair's mean
    of ``rho_0 / rho`` (symmetric still); None: one density. dirichlet_values : (N,)
    known pressures of Dirichlet (``surface``) particles, zero elsewhere (an inflow
    buffer's): their share of the right-hand side is returned as
    ``PPESystem.dirichlet_rhs``; None: every Dirichlet particle holds ``p = 0``.
    """
    ws = Workspace() if workspace is None else workspace
    in_ppe = kind != DUMMY
    rows = np.flatnonzero(in_ppe & ~surface).astype(np.int64)
    m = rows.size
    if m >= int(_jit.DIRICHLET):
        raise ValueError(f"{m} PPE unknowns exceed the assembly's 32-bit unknown codes")
    unknown = np.full(kind.size, -1, dtype=np.int64)
    unknown[rows] = np.arange(m)
    # what each particle is to the kernel, unsigned (no wrap-around test on the load)
    code = ws.get("code", kind.size, np.uint32)
    code[:] = _jit.OUTSIDE
    code[in_ppe] = _jit.DIRICHLET
    code[rows] = np.arange(m, dtype=np.uint32)
    if coef is None:
        coef = 2.0 * x.shape[1] / (c.lam * c.n0)
    rows32 = rows.astype(np.uint32)
    kval = neighbors.pair_scratch()
    pair_laplacian_kernel(rows32, x, neighbors.indptr, neighbors.indices, neighbors.period,
                          c.re, weight.code, int(kind_lap), kval)
    if density_ratio is not None:
        _jit.scale_pairs_by_density(rows32, neighbors.indptr, neighbors.indices,
                                    np.asarray(density_ratio, dtype=np.float64), kval)
    start, index, a_indices, a_data, diagonal, kept_nnz = _fill(
        rows32, neighbors, code, kval, float(coef), float(shift), amg_floor, ws)
    rhs = None
    if dirichlet_values is not None:
        known = np.where(surface & in_ppe, np.asarray(dirichlet_values, dtype=np.float64),
                         0.0)
        rhs = np.empty(m)
        _jit.dirichlet_rhs(rows32, neighbors.indptr, neighbors.indices, kval, float(coef),
                           known, rhs)
    a_indptr = start.astype(index)
    A = sp.csr_matrix((a_data, a_indices, a_indptr), shape=(m, m), copy=False)
    A.has_sorted_indices = True
    return PPESystem(A, rows, unknown, diagonal=diagonal,
                     kept_nnz=None if amg_floor is None else kept_nnz, dirichlet_rhs=rhs)


def _fill(rows32, neighbors, code, kval, coef, shift, amg_floor, ws):
    """The rows' lengths first, then one pass over the pairs into the packed CSR arrays:
    ``(row_start, index dtype, indices, data, diagonal, kept_nnz)``."""
    m = rows32.size
    row_nnz = ws.get("row_nnz", m, np.int64)
    kept_nnz = ws.get("kept_nnz", m, np.int64)
    floor = np.inf if amg_floor is None else float(amg_floor)
    _jit.count_rows(rows32, neighbors.indptr, neighbors.indices, code, kval, row_nnz, coef,
                    floor, kept_nnz)
    start = ws.get("row_start", m + 1, np.int64)
    start[0] = 0
    np.cumsum(row_nnz, out=start[1:])
    nnz = int(start[-1])
    # 32-bit matrix indices unless the entries overflow them
    index = np.int32 if nnz < 2**31 else np.int64
    a_indices = ws.get("indices", nnz, index)
    a_data = ws.get("data", nnz, np.float64)
    diagonal = np.empty(m)
    _jit.fill_rows(rows32, neighbors.indptr, neighbors.indices, code, kval, coef, shift,
                   start, a_indices, a_data, diagonal)
    return start, index, a_indices, a_data, diagonal, kept_nnz
