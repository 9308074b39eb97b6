"""MPS weight functions and the constants they induce on the ideal lattice.

A weight function is chosen by name; the registry maps the name to the compiled variant.

Notation: ``re`` is the effective radius, given in the case configuration as a multiple of
``l0``; ``n0`` and ``lambda`` are computed on the ideal lattice by :func:`lattice_constants`
(never typed in).
"""
from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from ..parameters import ConfigError

from . import _jit


@dataclass(frozen=True)
class WeightFunction:
    """A registered weight function."""

    name: str
    code: int
    formula: str
    reference: str

    def __call__(self, r, re):
        """Evaluate ``w(r, re)`` on arrays (NumPy, for setup and tests)."""
        r = np.asarray(r, dtype=float)
        out = np.zeros_like(r)
        inside = r < re
        if self.code == _jit.KOSHIZUKA:
            rr = np.maximum(r[inside], _jit.R_GUARD * re)
            out[inside] = re / rr - 1.0
        else:
            out[inside] = (1.0 - r[inside] / re) ** 3
        return out


WEIGHTS = {
    "koshizuka": WeightFunction("koshizuka", _jit.KOSHIZUKA, "w = re/r - 1",
                                "Koshizuka, Tamako & Oka (1995), Comput. Fluid Dyn. J. 4:29-46"),
    "shakibaeinia_jin": WeightFunction("shakibaeinia_jin", _jit.CUBIC, "w = (1 - r/re)^3",
                                       "Shakibaeinia & Jin (2010), Int. J. Numer. Meth. Fluids 63"),
}


def get_weight(name: str) -> WeightFunction:
    """Look up a weight function by name (error lists the valid names)."""
    try:
        return WEIGHTS[name]
    except KeyError:
        raise ConfigError(f"unknown weight function {name!r}; choose one of "
                         f"{', '.join(sorted(WEIGHTS))}") from None


@dataclass(frozen=True)
class LatticeConstants:
    """Constants of one operator radius on the ideal lattice (lengths in m).

    n0 : sum_j w(r_j) over the neighbours of an interior particle.
    lam : sum_j r_j^2 w(r_j) / n0   [m^2].
    count : number of lattice neighbours within ``re`` (for the free-surface count test).
    """

    re: float
    n0: float
    lam: float
    count: int


def ideal_lattice(dim: int, extent: int) -> np.ndarray:
    """Offsets (in units of l0) of a square/cubic lattice around the origin, origin excluded."""
    ax = np.arange(-extent, extent + 1, dtype=float)
    grid = np.meshgrid(*([ax] * dim), indexing="ij")
    pts = np.stack([g.ravel() for g in grid], axis=1)
    return pts[np.any(pts != 0, axis=1)]


@functools.lru_cache(maxsize=256)
def lattice_constants(weight: WeightFunction, re: float, l0: float, dim: int) -> LatticeConstants:
    """``n0``, ``lambda`` and the neighbour count for radius ``re`` [m] at spacing ``l0`` [m]."""
    if re <= l0:
        raise ConfigError(f"effective radius re = {re / l0:g} l0 must exceed l0 (use > 1, e.g. 2.1)")
    pts = ideal_lattice(dim, int(np.ceil(re / l0)) + 1) * l0
    r = np.linalg.norm(pts, axis=1)
    w = weight(r, re)
    n0 = float(w.sum())
    lam = float((r**2 * w).sum() / n0)
    return LatticeConstants(re=re, n0=n0, lam=lam, count=int(np.count_nonzero(r < re)))


#: Laplacian variants: name -> (kernel code, reference)
LAPLACIANS = {
    "koshizuka": (_jit.LAP_WEIGHT,
                  "Koshizuka, Tamako & Oka (1995): (2d/(lambda n0)) sum (phi_j - phi_i) w_ij"),
    "khayyer_gotoh": (_jit.LAP_HIGHER_ORDER,
                      "Khayyer & Gotoh (2010), Appl. Ocean Res. 32:124-131, higher-order "
                      "Laplacian with the kernel w'' - w'/r"),
}


def laplacian_kernel(weight: WeightFunction, r, re, lkind: int) -> np.ndarray:
    """The Laplacian kernel ``K(r)`` on arrays (NumPy, for setup and tests)."""
    r = np.asarray(r, dtype=float)
    return np.array([_jit.laplacian_kernel(float(v), float(re), weight.code, lkind)
                     for v in r.ravel()]).reshape(r.shape)


@functools.lru_cache(maxsize=256)
def laplacian_coefficient(weight: WeightFunction, re: float, l0: float, dim: int,
                          lkind: int) -> tuple[float, float]:
    """``(coef, published)``: the factor that makes ``coef sum_j (phi_j - phi_i) K_ij`` exact
    for quadratic fields on the ideal lattice, ``2d / sum_j r_j^2 K(r_j)`` (for the weight
    kernel this is ``2d/(lambda n0)``), and the ratio of the published normalisation to it
    (1 for the weight kernel; ``(1/n0) / coef`` for Khayyer & Gotoh 2010, whose printed
    ``1/n0`` is not consistent: METHOD.md)."""
    pts = ideal_lattice(dim, int(np.ceil(re / l0)) + 1) * l0
    r = np.linalg.norm(pts, axis=1)
    k = laplacian_kernel(weight, r, re, lkind)
    coef = 2.0 * dim / float((r**2 * k).sum())
    if lkind == _jit.LAP_WEIGHT:
        return coef, 1.0
    n0 = float(weight(r, re).sum())
    return coef, (1.0 / n0) / coef
