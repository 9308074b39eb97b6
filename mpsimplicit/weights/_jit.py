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
