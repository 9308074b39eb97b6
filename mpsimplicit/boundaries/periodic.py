"""Periodic axes: positions wrap into ``[lo, lo + L)``; the neighbour search uses
minimum-image distances so pairs are seen across the seam."""
from __future__ import annotations

import numpy as np


def wrap(x, period, lo):
    """Wrap positions in place on every axis with ``period > 0``."""
    for k in np.flatnonzero(period > 0):
        x[:, k] = lo[k] + np.mod(x[:, k] - lo[k], period[k])
