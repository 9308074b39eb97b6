"""The number density of the predicted positions, as the pressure stage reads it."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass
class PredictedDensity:
    """At the predicted positions: the number density ``n_star`` (N,), the neighbour count
    within its radius ``count`` (N,) and, when the PPE source needs it and it came in the
    same pass, the divergence of ``u*`` ``div_u`` (N,) (else None)."""

    n_star: np.ndarray
    count: np.ndarray
    div_u: np.ndarray | None = None
