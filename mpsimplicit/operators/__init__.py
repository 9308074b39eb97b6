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
from ..neighbors._jit import ROW_CHUNK
from . import _jit


@dataclass(frozen=True)
class Geometry:
    """What every operator call needs besides the field: positions, neighbours, periods."""

    x: np.ndarray
    indptr: np.ndarray
    indices: np.ndarray
    period: np.ndarray
    neighbors: object = None     # the NeighborList, when the geometry came from one

    @classmethod
    def of(cls, x, neighbors):
        return cls(x, neighbors.indptr, neighbors.indices, neighbors.period, neighbors)

    def pair_scratch(self) -> np.ndarray:
        """One float64 per stored pair, for kernels that stage a value per pair: the
        neighbour list's reused array when this geometry holds its current list
        (overwritten by the next call), else a new one (a geometry kept past a rebuild
        must not get a scratch sized for another list)."""
        if self.neighbors is not None and self.neighbors.indices is self.indices:
            return self.neighbors.pair_scratch()
        return np.empty(self.indices.size)

    def row_scratch(self) -> np.ndarray:
        """A scratch row per chunk of particles, for kernels that stage a row's squared
        distances (:func:`~mpsimplicit.neighbors._jit.row_dist2`): the neighbour list's
        reused array when this geometry holds its current list, else a new one."""
        if self.neighbors is not None and self.neighbors.indices is self.indices:
            return self.neighbors.row_scratch()
        n = self.indptr.size - 1
        longest = int(np.diff(self.indptr).max()) if n else 0
        return np.empty((max(1, -(-n // ROW_CHUNK)), max(1, longest)))


def _rows(rows, n):
    """The rows a kernel computes, unsigned: Numba indexes with a signed integer through a
    negative-index test, which the row's loads would pay (``neighbors/cell_list.py``)."""
    if rows is None:
        return np.arange(n, dtype=np.uint32)
    rows = np.asarray(rows)
    if rows.size and rows.min() < 0:
        raise ValueError("row indices must be non-negative")
    return rows.astype(np.uint32, copy=False)


def number_density(g: Geometry, weight: WeightFunction, re: float, rows=None) -> np.ndarray:
    """``n_i = sum_j w(r_ij, re)`` (N,)."""
    out = np.zeros(g.x.shape[0])
    _jit.number_density(_rows(rows, out.size), g.x, g.indptr, g.indices, g.period, re,
                        weight.code, out, g.row_scratch())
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
                           weight.code, n_out, c_out, g.row_scratch())
    return n_out, c_out


def density_count_and_divergence(g: Geometry, u, weight: WeightFunction, re: float,
                                 c: LatticeConstants, with_divergence=None):
    """:func:`density_and_count` within ``re`` and :func:`divergence` of ``u`` (N, d) with
    ``c`` (its radius and ``n0``) in one pass over the pairs, the same bits as the two
    calls: ``(n, count, div)``. ``with_divergence`` (N,) bool: the particles whose
    divergence is wanted (default all); the others' entries stay zero."""
    n, d = g.x.shape
    n_out = np.zeros(n)
    c_out = np.zeros(n, dtype=np.int64)
    div = np.zeros(n)
    want = (np.ones(n, dtype=np.bool_) if with_divergence is None
            else np.asarray(with_divergence, dtype=np.bool_))
    if want.shape != (n,):
        raise ValueError(f"with_divergence has shape {want.shape}; expected ({n},)")
    _jit.density_count_divergence(_rows(None, n), g.x, np.asarray(u, float), g.indptr,
                                  g.indices, g.period, re, c.re, weight.code, d / c.n0, want,
                                  n_out, c_out, div, g.row_scratch())
    return n_out, c_out, div


#: Gradient variants: name -> reference. ``minimum=True`` asks for the repulsive pressure
#: form (Koshizuka & Oka's ``phi_hat_i = min(phi_i, min_j phi_j)``).
GRADIENTS = {
    "koshizuka": "Koshizuka & Oka (1996), Nucl. Sci. Eng. 123:421-434: "
                 "(d/n0) sum (phi_j - phi_hat_i) r_ij w_ij / r^2",
    "symmetric": "momentum-conserving pair form after Khayyer & Gotoh (2008), Coast. Eng. "
                 "J. 50:179-207: (d/n0) sum (phi_i + phi_j) r_ij w_ij / r^2 (no phi_hat: "
                 "the printed CMPS form with (phi_hat_i + phi_hat_j) subtracted cancels the "
                 "gradient of a linear field, docs/operators.md)",
    "corrected": "seed Eq. 6.15, after Bonet & Lok (1999), Comput. Methods Appl. Mech. Eng. "
                 "180:97-115: L_i (d/n0) sum (phi_j - phi_hat_i) r_ij w_ij / r^2, "
                 "L_i = [(d/n0) sum w_ij r_ij (x) r_ij / r^2]^-1, exact for linear fields",
}
#: below this determinant of the corrected gradient's moment matrix (1 on the ideal
#: lattice) the neighbourhood is too one-sided (free surface, spray): ``L_i = I`` there
MIN_MOMENT_DET = 0.3


def gradient(g: Geometry, phi, weight: WeightFunction, c: LatticeConstants, rows=None,
             minimum: bool = False, out=None, variant: str = "koshizuka") -> np.ndarray:
    """MPS gradient of the scalar ``phi`` (N,) -> (N, d), variant from :data:`GRADIENTS`."""
    n, d = g.x.shape
    out = np.zeros((n, d)) if out is None else out
    rows = _rows(rows, n)
    phi = np.asarray(phi, float)
    if variant == "koshizuka":
        _jit.gradient(rows, g.x, phi, g.indptr, g.indices, g.period, c.re, weight.code,
                      d / c.n0, bool(minimum), out, g.row_scratch())
    elif variant == "corrected":
        _jit.gradient_corrected(rows, g.x, phi, g.indptr, g.indices, g.period, c.re,
                                weight.code, d / c.n0, bool(minimum), MIN_MOMENT_DET, out,
                                g.row_scratch())
    elif variant == "symmetric":
        _jit.gradient_symmetric(rows, g.x, phi, g.indptr, g.indices, g.period, c.re,
                                weight.code, d / c.n0, out, g.row_scratch())
    else:
        raise ValueError(f"unknown gradient {variant!r}; choose one of {sorted(GRADIENTS)}")
    return out


def strain_rate(g: Geometry, u, weight: WeightFunction, c: LatticeConstants, rows=None,
                wall_mirror=None):
    """``|S| = sqrt(2 S:S)`` (N,) from the corrected gradient of ``u`` (N, d).

    ``wall_mirror``: ``(plane, depth, walls, d_min)`` to give wall and dummy particles the
    no-slip extension of the fluid particle's velocity (``plane``, ``depth`` from
    ``physics._jit.wall_planes``, ``walls`` the ``PlaneWalls``); None: their own."""
    return _strain_kernel(g, u, weight, c, rows, wall_mirror, np.zeros(g.x.shape[0]))


def velocity_gradient(g: Geometry, u, weight: WeightFunction, c: LatticeConstants,
                      rows=None, wall_mirror=None):
    """The corrected gradient of every component of ``u`` (N, d): (N, d, d),
    ``[i, c, k] = d u_c / d x_k`` (zero outside ``rows``), exact for linear fields where the
    moment matrix's determinant is at least ``MIN_MOMENT_DET`` (else the plain MPS
    gradient). ``wall_mirror`` as in :func:`strain_rate`, whose kernel this is."""
    n, d = g.x.shape
    return _strain_kernel(g, u, weight, c, rows, wall_mirror, np.zeros((n, d, d)))


def _strain_kernel(g, u, weight, c, rows, wall_mirror, out):
    """Run ``_jit.strain_rate`` into ``out``: (N,) for ``|S|``, (N, d, d) for the
    gradient."""
    n, d = g.x.shape
    if wall_mirror is None:
        # a 2-D plane array compiles the kernel without the extension
        plane, depth, point, normal, d_min = (np.zeros((1, 1), np.int64), np.zeros(1),
                                              np.zeros((1, d)), np.zeros((1, d)), 0.0)
        wall_u = np.zeros((1, d))
    else:
        plane, depth, walls, d_min = wall_mirror
        point, normal, wall_u = walls.point, walls.normal, walls.velocity
    _jit.strain_rate(_rows(rows, n), g.x, np.asarray(u, float), g.indptr, g.indices,
                     g.period, c.re, weight.code, d / c.n0, MIN_MOMENT_DET, out,
                     g.row_scratch(), plane, depth, point, normal, float(d_min), wall_u)
    return out


def divergence(g: Geometry, u, weight: WeightFunction, c: LatticeConstants, rows=None):
    """MPS divergence of the vector field ``u`` (N, d) -> (N,)."""
    n, d = g.x.shape
    out = np.zeros(n)
    _jit.divergence(_rows(rows, n), g.x, np.asarray(u, float), g.indptr, g.indices, g.period,
                    c.re, weight.code, d / c.n0, out)
    return out


def neighbor_average(g: Geometry, f, weight: WeightFunction, re: float, use=None, rows=None):
    """``sum_j f_j w_ij / sum_j w_ij`` over the neighbours ``j != i`` (with ``use[j]`` when
    given) within ``re`` (N,); rows without such neighbours keep ``f_i``."""
    n = g.x.shape[0]
    f = np.asarray(f, float)
    out = f.copy()
    use = np.ones(n, dtype=bool) if use is None else np.asarray(use, dtype=bool)
    _jit.neighbor_average(_rows(rows, n), g.x, f, use, g.indptr, g.indices, g.period, re,
                          weight.code, out, g.row_scratch())
    return out


def density_rate(g: Geometry, u, weight: WeightFunction, re: float, rows=None):
    """``Dn/Dt = sum_j w'(r_ij) (r_ij . (u_j - u_i)) / r_ij`` (N,) (Khayyer & Gotoh 2009)."""
    n = g.x.shape[0]
    out = np.zeros(n)
    _jit.density_rate(_rows(rows, n), g.x, np.asarray(u, float), g.indptr, g.indices,
                      g.period, re, weight.code, out, g.row_scratch())
    return out


def laplacian(g: Geometry, f, weight: WeightFunction, c: LatticeConstants, rows=None,
              out=None, kind: int = 0, coef: float | None = None, mu=None) -> np.ndarray:
    """MPS Laplacian of ``f``: (N,) -> (N,) or (N, m) -> (N, m).

    ``kind``: kernel code of a variant in :data:`mpsimplicit.weights.LAPLACIANS` (0: the
    weight, Koshizuka et al. 1995), with its lattice coefficient ``coef`` (default
    ``2d/(lambda n0)``, right for kind 0 only). ``mu`` (N,): variable coefficient, the pair
    term is weighted by the harmonic mean ``2 mu_i mu_j / (mu_i + mu_j)``.
    """
    f = np.asarray(f, dtype=float)
    n, d = g.x.shape
    f2 = f.reshape(n, -1)
    res = np.zeros_like(f2) if out is None else out.reshape(n, -1)
    if coef is None:
        if kind != 0:
            raise ValueError("a Laplacian variant needs its lattice coefficient "
                             "(weights.laplacian_coefficient)")
        coef = 2.0 * d / (c.lam * c.n0)
    variable = mu is not None
    mu = np.asarray(mu, float) if variable else np.zeros(1)
    _jit.laplacian(_rows(rows, n), g.x, np.ascontiguousarray(f2), mu, variable, g.indptr,
                   g.indices, g.period, c.re, weight.code, int(kind), float(coef), res)
    return res.reshape(f.shape)


__all__ = ["Geometry", "GRADIENTS", "number_density", "neighbor_count", "density_and_count",
           "density_count_and_divergence",
           "gradient", "strain_rate", "velocity_gradient", "divergence", "density_rate",
           "neighbor_average",
           "laplacian"]
