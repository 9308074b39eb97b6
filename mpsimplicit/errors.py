"""Exceptions a run can stop with."""


class BlowUpError(RuntimeError):
    """The run became invalid (NaN, particles outside the domain, a failed pressure solve)."""
