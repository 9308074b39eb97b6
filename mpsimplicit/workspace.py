"""Arrays kept from one step to the next, so that the hot path does not allocate.

A freshly allocated large array is not free: the operating system hands it out as
untouched pages, and the first write to each page faults and zeroes it. The PPE arrays and
the neighbour list at 40k particles are about 60 MB a step; allocated anew every step, the
assembly's packing pass alone took 9.9 ms in place of 1.5 ms with its arrays reused
(cProfile of the 40k dam break). A :class:`Workspace` hands out views of arrays that it
keeps and grows (with headroom) only when a request is larger than what it holds.

The caller owns the lifetime: a view handed out under a name is overwritten by the next
request under that name, so it must not be kept past that point.
"""
from __future__ import annotations

import numpy as np

#: extra room when an array grows, so that a slowly growing request does not reallocate
HEADROOM = 1.25


class Workspace:
    """Named, reused arrays (see the module docstring)."""

    def __init__(self):
        self._arrays: dict[str, np.ndarray] = {}

    def get(self, name: str, size: int, dtype) -> np.ndarray:
        """A 1-D view of ``size`` elements of ``dtype`` (contents undefined)."""
        dtype = np.dtype(dtype)
        a = self._arrays.get(name)
        if a is None or a.dtype != dtype or a.size < size:
            a = np.empty(int(HEADROOM * size) + 64, dtype=dtype)
            self._arrays[name] = a
        return a[:size]

    @property
    def nbytes(self) -> int:
        """Memory held [bytes]."""
        return sum(a.nbytes for a in self._arrays.values())
