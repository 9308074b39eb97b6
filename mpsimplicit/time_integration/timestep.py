"""Time-step limits: ``dt = min(cfl l0/|u|max, visc_number l0^2/nu, dt_max)``, plus the
acoustic limit ``cfl l0 / c0`` for the weakly compressible model, or a fixed dt."""
from __future__ import annotations

import numpy as np

from . import _jit


def limits(u_fluid: np.ndarray, l0: float, nu: float, cfl: float, visc_number: float,
           dt_max: float, sound_speed: float | None = None, umax: float | None = None) -> dict:
    """Each limit [s] by name (``inf`` where it does not apply). ``umax``: the largest
    fluid speed when the caller has it (``u_fluid`` is then not read)."""
    if umax is None:
        umax = float(np.sqrt((u_fluid**2).sum(axis=1).max())) if u_fluid.size else 0.0
    return {
        "cfl": cfl * l0 / umax if umax > 0 else np.inf,
        "viscous": visc_number * l0**2 / nu if nu > 0 else np.inf,
        "dt_max": dt_max,
        "acoustic": cfl * l0 / sound_speed if sound_speed else np.inf,
    }


def stable_dt(u_fluid, l0, nu, cfl, visc_number, dt_max, fixed: float = 0.0,
              sound_speed: float | None = None, umax: float | None = None) -> float:
    """The step to take: ``fixed`` if positive, else the smallest limit."""
    if fixed > 0:
        return fixed
    return min(limits(u_fluid, l0, nu, cfl, visc_number, dt_max, sound_speed,
                      umax).values())


def max_speed(u: np.ndarray, rows: np.ndarray) -> float:
    """``max |u_i|`` over ``rows`` (0 for none), compiled: the same value as NumPy's
    ``sqrt(max(sum(u[rows]**2, axis=1)))`` without its gathered copy and temporaries
    (about 1 ms a step at 43k particles)."""
    return float(np.sqrt(_jit.max_speed2(rows, u))) if rows.size else 0.0
