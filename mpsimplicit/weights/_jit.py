"""Compiled weight functions ``w(r, re)``; ``kind`` is the integer id from the registry."""
from numba import njit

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
