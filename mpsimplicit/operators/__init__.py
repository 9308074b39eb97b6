"""MPS operators: number density, gradient, divergence and Laplacian (Koshizuka & Oka 1996).

Each operator is written once, as a compiled gather loop in ``_jit.py``; these wrappers
check shapes, allocate the output and pass the lattice normalisation. ``rows`` selects the
particles to evaluate (default: all); entries of other particles are left at zero.

Formulas (``r_ij = x_j - x_i``, ``w_ij = w(|r_ij|, re)``):

- number density ``n_i = sum_j w_ij``
- gradient ``(d/n0) sum_j (phi_j - phi_hat_i) r_ij w_ij / |r_ij|^2``, ``phi_hat_i = phi_i``
  (plain) or ``min(phi_i, min_j phi_j)`` (``minimum=True``, Koshizuka & Oka's pressure form)
- divergence ``(d/n0) sum_j (u_j - u_i) . r_ij w_ij / |r_ij|^2``
- Laplacian ``(2d/(lambda n0)) sum_j (phi_j - phi_i) w_ij``
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..weights import LatticeConstants, WeightFunction
from . import _jit


@dataclass(frozen=True)
class Geometry:
    """What every operator call needs besides the field: positions, neighbours, periods."""

    x: np.ndarray
    indptr: np.ndarray
    indices: np.ndarray
    period: np.ndarray

    @classmethod
    def of(cls, x, neighbors):
        return cls(x, neighbors.indptr, neighbors.indices, neighbors.period)


def _rows(rows, n):
    return np.arange(n, dtype=np.int64) if rows is None else np.asarray(rows, dtype=np.int64)


def number_density(g: Geometry, weight: WeightFunction, re: float, rows=None) -> np.ndarray:
    """``n_i = sum_j w(r_ij, re)`` (N,)."""
    out = np.zeros(g.x.shape[0])
    _jit.number_density(_rows(rows, out.size), g.x, g.indptr, g.indices, g.period, re,
                        weight.code, out)
    return out


def neighbor_count(g: Geometry, re: float, rows=None) -> np.ndarray:
    """Number of neighbours within ``re`` (N,) int64."""
    out = np.zeros(g.x.shape[0], dtype=np.int64)
    _jit.neighbor_count(_rows(rows, out.size), g.x, g.indptr, g.indices, g.period, re, out)
    return out


def density_and_count(g: Geometry, weight: WeightFunction, re: float, rows=None):
    """Number density and neighbour count within ``re``, in one pass: ``(n, count)``."""
    n_out = np.zeros(g.x.shape[0])
    c_out = np.zeros(g.x.shape[0], dtype=np.int64)
    _jit.density_and_count(_rows(rows, n_out.size), g.x, g.indptr, g.indices, g.period, re,
                           weight.code, n_out, c_out)
    return n_out, c_out


def gradient(g: Geometry, phi, weight: WeightFunction, c: LatticeConstants, rows=None,
             minimum: bool = False, out=None) -> np.ndarray:
    """MPS gradient of the scalar ``phi`` (N,) -> (N, d)."""
    n, d = g.x.shape
    out = np.zeros((n, d)) if out is None else out
    _jit.gradient(_rows(rows, n), g.x, np.asarray(phi, float), g.indptr, g.indices, g.period,
                  c.re, weight.code, d / c.n0, bool(minimum), out)
    return out


def divergence(g: Geometry, u, weight: WeightFunction, c: LatticeConstants, rows=None):
    """MPS divergence of the vector field ``u`` (N, d) -> (N,)."""
    n, d = g.x.shape
    out = np.zeros(n)
    _jit.divergence(_rows(rows, n), g.x, np.asarray(u, float), g.indptr, g.indices, g.period,
                    c.re, weight.code, d / c.n0, out)
    return out


def laplacian(g: Geometry, f, weight: WeightFunction, c: LatticeConstants, rows=None,
              out=None) -> np.ndarray:
    """MPS Laplacian of ``f``: (N,) -> (N,) or (N, m) -> (N, m)."""
    f = np.asarray(f, dtype=float)
    n, d = g.x.shape
    f2 = f.reshape(n, -1)
    res = np.zeros_like(f2) if out is None else out.reshape(n, -1)
    _jit.laplacian(_rows(rows, n), g.x, np.ascontiguousarray(f2), g.indptr, g.indices,
                   g.period, c.re, weight.code, 2.0 * d / (c.lam * c.n0), res)
    return res.reshape(f.shape)


__all__ = ["Geometry", "number_density", "neighbor_count", "density_and_count", "gradient",
           "divergence", "laplacian"]
