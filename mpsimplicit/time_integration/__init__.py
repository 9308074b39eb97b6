"""Time integration: the semi-implicit step and the time-step limits."""
from .semi_implicit import StepInfo, step
from .timestep import limits, stable_dt

__all__ = ["step", "StepInfo", "stable_dt", "limits"]
