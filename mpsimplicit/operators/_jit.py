"""Compiled MPS operators as gather loops over the CSR neighbour list.

Each kernel computes values for the particles listed in ``rows`` only and writes to their
own entries, so ``prange`` has no races. Neighbours beyond the operator radius ``re`` get
weight zero. ``coef`` carries the lattice normalisation (``d/n0`` or ``2d/(lambda n0)``).
"""
import numpy as np
from numba import njit, prange

from ..neighbors._jit import disp, dist2
from ..weights._jit import R_GUARD, weight


@njit(cache=True, parallel=True)
def number_density(rows, x, indptr, indices, period, re, wkind, out):
    re2 = re * re
    for r in prange(rows.size):
        i = rows[r]
        s = 0.0
        for q in range(indptr[i], indptr[i + 1]):
            r2 = dist2(x, i, indices[q], period)
            if r2 < re2:
                s += weight(np.sqrt(r2), re, wkind)
        out[i] = s


@njit(cache=True, parallel=True)
def neighbor_count(rows, x, indptr, indices, period, re, out):
    re2 = re * re
    for r in prange(rows.size):
        i = rows[r]
        c = 0
        for q in range(indptr[i], indptr[i + 1]):
            if dist2(x, i, indices[q], period) < re2:
                c += 1
        out[i] = c


@njit(cache=True, parallel=True)
def density_and_count(rows, x, indptr, indices, period, re, wkind, n_out, c_out):
    """Number density and neighbour count within ``re`` in one pass."""
    re2 = re * re
    for r in prange(rows.size):
        i = rows[r]
        s = 0.0
        c = 0
        for q in range(indptr[i], indptr[i + 1]):
            r2 = dist2(x, i, indices[q], period)
            if r2 < re2:
                s += weight(np.sqrt(r2), re, wkind)
                c += 1
        n_out[i] = s
        c_out[i] = c


@njit(cache=True, parallel=True)
def gradient(rows, x, phi, indptr, indices, period, re, wkind, coef, use_min, out):
    """``(d/n0) sum_j (phi_j - phi_hat_i) r_ij w_ij / r^2``; ``phi_hat_i = phi_i`` or, with
    ``use_min``, ``min(phi_i, min_j phi_j)`` over neighbours within ``re``.

    One pass over the pairs: with ``e_ij = r_ij w_ij / r^2`` the sum is
    ``sum_j (phi_j - phi_i) e_ij + (phi_i - phi_hat_i) sum_j e_ij``, and the minimum is
    found on the way."""
    d = x.shape[1]
    re2 = re * re
    rmin2 = (R_GUARD * re) ** 2
    for r in prange(rows.size):
        i = rows[r]
        ref = phi[i]
        for k in range(d):
            out[i, k] = 0.0
        e0 = 0.0
        e1 = 0.0
        e2 = 0.0
        for q in range(indptr[i], indptr[i + 1]):
            j = indices[q]
            r2 = dist2(x, i, j, period)
            if r2 >= re2:
                continue
            if phi[j] < ref:
                ref = phi[j]
            f = weight(np.sqrt(r2), re, wkind) / max(r2, rmin2)
            dphi = phi[j] - phi[i]
            for k in range(d):
                e = f * disp(x, i, j, k, period)
                out[i, k] += dphi * e
                if k == 0:
                    e0 += e
                elif k == 1:
                    e1 += e
                else:
                    e2 += e
        if use_min:
            shift = phi[i] - ref
            out[i, 0] += shift * e0
            if d > 1:
                out[i, 1] += shift * e1
            if d > 2:
                out[i, 2] += shift * e2
        for k in range(d):
            out[i, k] *= coef


@njit(cache=True, parallel=True)
def divergence(rows, x, u, indptr, indices, period, re, wkind, coef, out):
    """``(d/n0) sum_j (u_j - u_i) . r_ij w_ij / r^2``."""
    d = x.shape[1]
    re2 = re * re
    rmin2 = (R_GUARD * re) ** 2
    for r in prange(rows.size):
        i = rows[r]
        s = 0.0
        for q in range(indptr[i], indptr[i + 1]):
            j = indices[q]
            r2 = dist2(x, i, j, period)
            if r2 >= re2:
                continue
            dot = 0.0
            for k in range(d):
                dot += (u[j, k] - u[i, k]) * disp(x, i, j, k, period)
            s += dot * weight(np.sqrt(r2), re, wkind) / max(r2, rmin2)
        out[i] = coef * s


@njit(cache=True, parallel=True)
def laplacian(rows, x, f, indptr, indices, period, re, wkind, coef, out):
    """``(2d/(lambda n0)) sum_j (f_j - f_i) w_ij`` for each column of ``f`` (N, m)."""
    m = f.shape[1]
    re2 = re * re
    for r in prange(rows.size):
        i = rows[r]
        for c in range(m):
            out[i, c] = 0.0
        for q in range(indptr[i], indptr[i + 1]):
            j = indices[q]
            r2 = dist2(x, i, j, period)
            if r2 >= re2:
                continue
            w = weight(np.sqrt(r2), re, wkind)
            for c in range(m):
                out[i, c] += (f[j, c] - f[i, c]) * w
        for c in range(m):
            out[i, c] *= coef
