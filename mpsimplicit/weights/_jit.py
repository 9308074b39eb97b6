"""Compiled weight functions ``w(r, re)``; ``kind`` is the integer id from the registry."""
import numpy as np
from numba import njit, prange

from ..neighbors._jit import dist2

KOSHIZUKA = 0
CUBIC = 1

#: Koshizuka's weight is singular at r = 0; distances below R_GUARD * re are clipped to it
#: (w <= 999). Particles that close are also pushed apart by the collision model.
R_GUARD = 1.0e-3


@njit(cache=True, inline="always")
def weight(r, re, kind):
    """``w(r, re)``, zero for ``r >= re``."""
    if r >= re:
        return 0.0
    if kind == KOSHIZUKA:
        rr = max(r, R_GUARD * re)
        return re / rr - 1.0
    q = 1.0 - r / re
    return q * q * q


#: Laplacian kernels: the weight itself (Koshizuka et al. 1995) or the higher-order kernel
#: ``w'' - w'/r`` of Khayyer & Gotoh (2010)
LAP_WEIGHT = 0
LAP_HIGHER_ORDER = 1


@njit(cache=True, inline="always")
def laplacian_kernel(r, re, wkind, lkind):
    """Kernel ``K(r)`` of a Laplacian ``coef sum_j (phi_j - phi_i) K(r_ij)``, zero for
    ``r >= re``; ``lkind`` picks the variant."""
    if lkind == LAP_WEIGHT:
        return weight(r, re, wkind)
    if r >= re:
        return 0.0
    rr = max(r, R_GUARD * re)
    if wkind == KOSHIZUKA:          # w = re/r - 1: w'' - w'/r = 3 re / r^3
        return 3.0 * re / (rr * rr * rr)
    q = 1.0 - rr / re               # w = q^3: w'' - w'/r = 6 q / re^2 + 3 q^2 / (re r)
    return 6.0 * q / (re * re) + 3.0 * q * q / (re * rr)


@njit(cache=True, inline="always")
def weight_derivative(r, re, kind):
    """``dw/dr``, zero for ``r >= re``."""
    if r >= re:
        return 0.0
    rr = max(r, R_GUARD * re)
    if kind == KOSHIZUKA:
        return -re / (rr * rr)
    q = 1.0 - rr / re
    return -3.0 * q * q / re


@njit(cache=True, inline="always")
def row_laplacian_kernel(x, i, lo, hi, indices, period, re, wkind, lkind, out):
    """``out[q] = laplacian_kernel(r_iq, re)`` for the stored pairs ``q = lo .. hi-1`` of
    particle ``i`` within ``re``, and ``-1`` (never a kernel value: every kernel is
    non-negative) for those beyond it: a loop without branches or sums, which LLVM
    vectorises (gathered positions, vector square roots and divisions) when it runs in a
    pass of its own (:func:`pair_laplacian_kernel`). The values are those of the scalar
    path to the bit: :func:`dist2` in 3D or on periodic axes, and in the plain 2D case the
    same two differences, squares and sum (``dist2`` adds ``+0.0`` for the third axis,
    which changes no bit). Through ``dist2`` the 2D loop also vectorises, but with its
    run-time axis and period tests it took 3.2 against 2.4 ms at 43k particles."""
    re2 = re * re
    lo = np.uint64(lo)       # unsigned: no wrap-around test, which keeps a loop scalar
    hi = np.uint64(hi)
    if x.shape[1] == 2 and period[0] == 0.0 and period[1] == 0.0:
        xi0 = x[i, 0]
        xi1 = x[i, 1]
        for q in range(lo, hi):
            j = indices[q]
            d0 = x[j, 0] - xi0
            d1 = x[j, 1] - xi1
            r2 = d0 * d0 + d1 * d1
            k = laplacian_kernel(np.sqrt(r2), re, wkind, lkind)
            out[q] = k if r2 < re2 else -1.0
    else:
        for q in range(lo, hi):
            r2 = dist2(x, i, indices[q], period)
            k = laplacian_kernel(np.sqrt(r2), re, wkind, lkind)
            out[q] = k if r2 < re2 else -1.0


@njit(cache=True, parallel=True)
def pair_laplacian_kernel(rows, x, indptr, indices, period, re, wkind, lkind, out):
    """:func:`row_laplacian_kernel` for the rows ``rows`` (unsigned), in a pass of its own,
    for the kernels that then walk the pairs with the values ready (the viscous term and
    the PPE assembly, through the neighbour list's per-pair scratch). Inlined into those
    kernels' row loops, whose second half branches and stores per pair, the loop stayed
    scalar; alone it is vectorised.

    Measured at 43k particles (40k dam break), the same bits: the PPE fill of every row
    (stand-alone, one process, interleaved) 14.9 -> 13.4 ms median, 12.1 -> 8.8 ms best;
    in the step (three interleaved pairs, 30 steps each) the explicit phase 11.5-11.7 ->
    10.2-11.4 ms and the assembly 12.7-13.8 -> 11.7-13.3 ms."""
    for r in prange(rows.size):
        i = rows[r]
        row_laplacian_kernel(x, i, indptr[i], indptr[i + 1], indices, period, re, wkind,
                             lkind, out)
