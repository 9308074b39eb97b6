"""Weakly compressible MPS pressure (Shakibaeinia & Jin 2010, the seed thesis's variant).

Pressure is explicit, from the Tait equation of state on the predicted number density:
``p_i = (rho0 c0^2 / gamma) [ (n*_i / n0)^gamma - 1 ]`` (``gamma = 7`` for water), zero at
free-surface particles (seed Eq. 2.18). Negative values are clipped to zero, as in the
implicit variant, so the two differ only in how the positive pressure is found. The sound
speed ``c0`` should be at least 10 times the largest velocity (about 1% density variation);
the time step then obeys the acoustic limit ``dt <= cfl l0 / c0``.
"""
from __future__ import annotations

import numpy as np


def tait(n_star, n0: float, rho: float, c0: float, gamma: float) -> np.ndarray:
    """Tait pressure (N,) [Pa] from the number density ratio ``n*/n0``."""
    return (rho * c0**2 / gamma) * ((n_star / n0) ** gamma - 1.0)


def sound_speed(config: dict, velocity_scale: float) -> float:
    """``c0`` [m/s]: ``sound_speed`` if given (> 0), else ``sound_speed_factor`` times the
    case's velocity scale (e.g. ``sqrt(2 g H)`` for a dam break)."""
    return (config["sound_speed"] if config["sound_speed"] > 0
            else config["sound_speed_factor"] * velocity_scale)
