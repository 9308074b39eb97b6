"""Free outflow: fluid particles past a section are removed and counted."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..particles import FLUID
from .interface import BoundaryCondition


@dataclass(frozen=True)
class Outflow(BoundaryCondition):
    """Remove fluid particles with ``sign * (x[axis] - position) > 0``."""

    NAME = "outflow"

    axis: int
    position: float
    sign: float = 1.0

    def leaving(self, state) -> np.ndarray:
        """Boolean (N,) of fluid particles past the section."""
        return (state.kind == FLUID) & (self.sign * (state.x[:, self.axis] - self.position) > 0)
