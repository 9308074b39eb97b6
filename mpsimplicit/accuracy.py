"""Consistency of the operator variants on regular and jittered lattices.

MPS gradients and Laplacians are not consistent on irregular particles at a fixed
``re/l0``: this module measures by how much. Each variant is applied to a quadratic and a
sinusoidal field on a 2D lattice of spacing 1 (the ideal lattice, or every point moved by a
uniform random offset of up to ``jitter`` in each direction, fixed seed), and compared with
the exact derivative at the interior points (at least ``re + 1`` from the edge). The
number is the relative RMS error ``sqrt(sum |err|^2 / sum |exact|^2)``. The Laplacians
are also measured in the viscous term's gradient-corrected form (``+gc``: each pair less
its first-order term, Fatehi & Manzari 2011).

    python -m mpsimplicit.accuracy          # the Markdown table of docs/operators.md
"""
from __future__ import annotations

import numpy as np

from .neighbors import NeighborList
from .operators import Geometry, gradient, laplacian
from .physics.viscosity import acceleration
from .weights import LAPLACIANS, get_weight, lattice_constants, laplacian_coefficient

GRADIENT_VARIANTS = ("koshizuka", "corrected", "symmetric")
LAPLACIAN_VARIANTS = tuple(LAPLACIANS)
#: the viscous term's gradient-corrected form of each Laplacian kernel
#: (``physics/viscosity.py``, ``viscous_operator = "gradient_corrected"``), named
#: ``<kernel>+gc``; the PPE takes the plain kernels only (it needs the symmetric matrix)
CORRECTED_VARIANTS = tuple(f"{v}+gc" for v in LAPLACIANS)
RADII = (2.1, 3.0, 4.0, 6.0)
JITTERS = (0.0, 0.2)
SIZE = 40            # lattice points per side
K = 2 * np.pi / 16   # sinusoid wavenumber: 16 spacings per wavelength


def fields(x):
    """``(name, phi, grad, lap)`` of the test fields at points ``x`` (N, 2)."""
    X, Y = x[:, 0], x[:, 1]
    c = SIZE / 2
    quad = (X - c) ** 2 + 0.5 * (X - c) * (Y - c) + 2 * (Y - c) ** 2
    gq = np.stack([2 * (X - c) + 0.5 * (Y - c), 0.5 * (X - c) + 4 * (Y - c)], axis=1)
    lq = np.full(len(x), 6.0)
    sn = np.sin(K * X) * np.cos(K * Y)
    gs = np.stack([K * np.cos(K * X) * np.cos(K * Y), -K * np.sin(K * X) * np.sin(K * Y)],
                  axis=1)
    ls = -2 * K**2 * sn
    return [("quadratic", quad, gq, lq), ("sinusoidal", sn, gs, ls)]


def cloud(jitter: float, seed: int = 7):
    ax = np.arange(SIZE, dtype=float)
    g = np.meshgrid(ax, ax, indexing="ij")
    x = np.stack([a.ravel() for a in g], axis=1)
    if jitter:
        x = x + np.random.default_rng(seed).uniform(-jitter, jitter, x.shape)
    return x


def _rel(err, exact):
    return float(np.sqrt(np.sum(err**2) / np.sum(exact**2)))


def measure(weight_name: str = "koshizuka") -> list[dict]:
    """Rows ``{operator, variant, field, jitter, re, error}``."""
    w = get_weight(weight_name)
    rows = []
    for jitter in JITTERS:
        x = cloud(jitter)
        for re in RADII:
            nl = NeighborList(re, 0.0, np.zeros(2))
            nl.build(x)
            g = Geometry.of(x, nl)
            c = lattice_constants(w, re, 1.0, 2)
            margin = re + 1.0
            inner = np.flatnonzero(np.all((x > margin - 0.5) & (x < SIZE - 0.5 - margin),
                                          axis=1))
            for fname, phi, grad_exact, lap_exact in fields(x):
                for v in GRADIENT_VARIANTS:
                    gr = gradient(g, phi, w, c, variant=v)
                    rows.append(dict(operator="gradient", variant=v, field=fname,
                                     jitter=jitter, re=re,
                                     error=_rel(gr[inner] - grad_exact[inner],
                                                grad_exact[inner])))
                for v in LAPLACIAN_VARIANTS + CORRECTED_VARIANTS:
                    kind = LAPLACIANS[v.removesuffix("+gc")][0]
                    coef, _ = laplacian_coefficient(w, re, 1.0, 2, kind)
                    if v.endswith("+gc"):
                        vec = np.stack([phi, np.zeros_like(phi)], axis=1)
                        lp = np.zeros_like(vec)
                        acceleration(g, vec, 1.0, w, c, inner, lp, lap_kind=kind,
                                     lap_coef=coef, operator="gradient_corrected")
                        lp = lp[:, 0]
                    else:
                        lp = laplacian(g, phi, w, c, kind=kind, coef=coef)
                    rows.append(dict(operator="laplacian", variant=v, field=fname,
                                     jitter=jitter, re=re,
                                     error=_rel(lp[inner] - lap_exact[inner],
                                                lap_exact[inner])))
    return rows


def markdown(rows) -> str:
    out = []
    for op in ("gradient", "laplacian"):
        out += [f"**{op.capitalize()}**, relative RMS error at interior points "
                f"(Koshizuka weight; jitter in units of l0):", "",
                "| variant | field | jitter | " + " | ".join(f"re = {r:g} l0" for r in RADII)
                + " |", "|---|---|---|" + "---|" * len(RADII)]
        variants = (GRADIENT_VARIANTS if op == "gradient"
                    else LAPLACIAN_VARIANTS + CORRECTED_VARIANTS)
        for v in variants:
            for fname in ("quadratic", "sinusoidal"):
                for jitter in JITTERS:
                    vals = [next(r["error"] for r in rows if r["operator"] == op
                                 and r["variant"] == v and r["field"] == fname
                                 and r["jitter"] == jitter and r["re"] == re) for re in RADII]
                    out.append(f"| {v} | {fname} | {jitter:g} | "
                               + " | ".join(f"{e:.2e}" for e in vals) + " |")
        out.append("")
    return "\n".join(out)


if __name__ == "__main__":
    print(markdown(measure()))
